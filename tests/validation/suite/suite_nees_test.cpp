// The suite's evaluation of a run with covariance.csv (nees.csv, metrics.json NEES and timing)
// and its tables: scenario / scene rows, the real-time factors, the Monte Carlo ANEES section.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "estimator/io/csv.h"
#include "estimator/io/tum.h"
#include "tests/validation/test_support.h"
#include "validation/metrics/covariance_csv.h"
#include "validation/suite/suite_run.h"
#include "validation/suite/suite_tables.h"

namespace omnilivo {
namespace {

using test::ScratchDir;

// A run directory: trajectory.tum = truth (every 2nd pose) moved by a yaw + translation and
// offset by 1 cm in x after the first pose, covariance.csv with 1 cm std on every position axis
// and 1 deg on every rotation axis: NEES position exactly 1 at every step, orientation 0.
void writeRunWithCovariance(const ScratchDir& dir) {
  std::filesystem::create_directories(dir.file("seq"));
  std::filesystem::create_directories(dir.file("run"));
  const Trajectory gt = test::makeRandomTrajectory(21, 200);
  ASSERT_TRUE(writeTum(dir.file("seq/groundtruth.tum"), gt).ok());
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();  // truth world -> estimator world
  A.linear() = Eigen::AngleAxisd(-0.9, Eigen::Vector3d::UnitZ()).matrix();
  A.translation() = Eigen::Vector3d(2.0, 1.0, -0.3);
  Trajectory est;
  PoseCovarianceLog cov;
  for (size_t i = 0; i < gt.size(); i += 2) {
    StampedPose p{gt[i].t_ns, A * gt[i].T_w_b};
    if (i > 0) p.T_w_b.translation().x() += 0.01;
    est.push_back(p);
    const double deg = M_PI / 180.0;
    cov.push_back(
        {p.t_ns, 1e-4 * Eigen::Matrix3d::Identity(), deg * deg * Eigen::Matrix3d::Identity()});
  }
  ASSERT_TRUE(writeTum(dir.file("run/trajectory.tum"), est).ok());
  ASSERT_TRUE(writeCovarianceCsv(dir.file("run/covariance.csv"), cov).ok());
  auto csv = CsvWriter::open(dir.file("run/frames.csv"), {"frame", "t_ns", "outcome", "total_ms"});
  ASSERT_TRUE(csv.ok());
  ASSERT_TRUE(csv->writeRow({CsvCell(0LL), CsvCell(0LL), CsvCell("updated"), CsvCell(2.0)}).ok());
  ASSERT_TRUE(csv->close().ok());
}

TEST(SuiteRunNees, WritesNeesCsvAndTimingIntoMetrics) {
  ScratchDir dir;
  writeRunWithCovariance(dir);
  SuiteRunResult r;
  r.id = {"alpha", "full", 1};
  r.run_dir = dir.file("run");
  r.sequence_dir = dir.file("seq");
  r.wall_s = 2.0;
  r.simulate_wall_s = 6.0;
  evaluateSuiteRun({}, &r);
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_TRUE(r.nees_error.empty()) << r.nees_error;
  ASSERT_EQ(r.nees.size(), 99u);  // 100 poses minus the alignment pose
  EXPECT_NEAR(r.nees_position_mean, 1.0, 1e-6);
  EXPECT_NEAR(r.nees_orientation_mean, 0.0, 1e-9);
  auto nees = readNeesCsv(dir.file("run/nees.csv"));
  ASSERT_TRUE(nees.ok()) << nees.error();
  EXPECT_EQ(nees->size(), 99u);
  ASSERT_GT(r.duration_s, 0.0);
  EXPECT_NEAR(r.rtf_run, 2.0 / r.duration_s, 1e-12);
  EXPECT_NEAR(r.rtf_chain, (8.0 + r.evaluate_wall_s) / r.duration_s, 1e-12);
  std::ifstream in(dir.file("run/metrics.json"));
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["timing"]["rtf_run"].get<double>(), r.rtf_run, 1e-12);
  EXPECT_NEAR(j["nees"]["position_mean"].get<double>(), 1.0, 1e-6);
  EXPECT_TRUE(j.contains("ate"));

  // A broken covariance.csv: the run keeps its ATE, the NEES error names the file and line.
  std::ofstream(dir.file("run/covariance.csv"), std::ios::app) << "1,oops\n";
  SuiteRunResult bad = r;
  bad.nees.clear();
  bad.nees_error.clear();
  evaluateSuiteRun({}, &bad);
  EXPECT_TRUE(bad.error.empty()) << bad.error;
  EXPECT_TRUE(bad.nees.empty());
  EXPECT_NE(bad.nees_error.find("covariance.csv"), std::string::npos) << bad.nees_error;
  EXPECT_NE(bad.nees_error.find("covariance.csv:102:"), std::string::npos) << bad.nees_error;
}

TEST(SuiteTablesNees, ScenesRtfAndMonteCarloAnees) {
  SuiteResult result;
  result.spec.name = "mc";
  result.spec.seeds = {1, 2};
  result.spec.nees = true;
  result.spec.variants = {{"lio", ""}};
  SuiteScenario a, b;
  a.name = "turning_construction";
  a.scene = "construction";
  a.variants = {"lio"};
  b.name = "turning";
  b.scene = "cupola";
  b.variants = {"lio"};
  result.spec.scenarios = {a, b};
  for (const SuiteScenario* sc : {&a, &b}) {
    for (uint64_t seed : {1, 2}) {
      SuiteRunResult r;
      r.id = {sc->name, "lio", seed};
      r.passed = true;
      r.ate_rmse_m = 0.01 * seed;
      r.duration_s = 10.0;
      r.wall_s = 5.0 * seed;  // RTF run 0.5 and 1.0
      r.simulate_wall_s = 20.0;
      r.evaluate_wall_s = 0.5;
      r.rtf_run = r.wall_s / r.duration_s;
      r.rtf_chain = (20.0 + r.wall_s + 0.5) / 10.0;
      for (int k = 1; k <= 10; ++k) {
        r.nees.push_back({k * 100'000'000LL, 2.0 * seed, 3.0});  // ANEES position 3 per step
      }
      result.runs.push_back(r);
    }
  }
  const std::string md = suiteMarkdown(result);
  EXPECT_NE(md.find("| scenario | scene | lio |"), std::string::npos) << md;
  EXPECT_NE(md.find("| turning | construction |"), std::string::npos) << md;
  EXPECT_NE(md.find("| turning | cupola |"), std::string::npos) << md;
  EXPECT_NE(md.find("Real-time factor"), std::string::npos) << md;
  EXPECT_NE(md.find("0.75 (1.00)"), std::string::npos) << md;  // RTF run mean (max)
  EXPECT_NE(md.find("2.80 (3.05)"), std::string::npos) << md;  // chain (20 + 5|10 + 0.5) / 10
  EXPECT_NE(md.find("### turning_construction / lio (2 of 2 runs, 10 steps, 4-DoF (yaw + "
                    "position) at the first estimated pose)"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| position | 3.000 | 3.000 |"), std::string::npos) << md;
  const NeesBand band = averageNeesBand(2, 3);
  char band_text[64];
  std::snprintf(band_text, sizeof(band_text), "[%.3f, %.3f]", band.lo, band.hi);
  EXPECT_NE(md.find(band_text), std::string::npos) << md;

  const nlohmann::json j = suiteJson(result);
  ASSERT_EQ(j["nees_montecarlo"].size(), 2u);
  EXPECT_EQ(j["nees_montecarlo"][0]["position"]["anees"].size(), 10u);
  EXPECT_NEAR(j["nees_montecarlo"][0]["position"]["band"][1].get<double>(), band.hi, 1e-12);
  EXPECT_EQ(j["scenarios"][0]["scene"], "construction");
  EXPECT_NEAR(j["runs"][1]["rtf_run"].get<double>(), 1.0, 1e-12);

  result.spec.nees = false;  // not a Monte Carlo suite: no NEES section
  EXPECT_EQ(suiteMarkdown(result).find("ANEES"), std::string::npos);
}

}  // namespace
}  // namespace omnilivo
