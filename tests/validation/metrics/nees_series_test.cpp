// Monte Carlo NEES machinery without the simulator: covariance.csv (written from the estimator's
// blocks, round trip, clear errors), the 4-DoF alignment at the first pose, the NEES of synthetic
// estimates with designed errors (known NEES), and the ANEES over runs with its band.

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Cholesky>

#include "estimator/core/so3.h"
#include "estimator/io/csv.h"
#include "estimator/pipeline/frame_log.h"
#include "tests/validation/test_support.h"
#include "validation/metrics/covariance_csv.h"
#include "validation/metrics/nees_series.h"

namespace omnilivo {
namespace {

using test::ScratchDir;
using test::writeText;

Eigen::Matrix3d randomSpd(std::mt19937_64& rng, double scale) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Eigen::Matrix3d A;
  for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = n01(rng);
  return scale * scale * (A * A.transpose() + 0.2 * Eigen::Matrix3d::Identity());
}

Eigen::Isometry3d yawTranslation(double yaw, const Eigen::Vector3d& t) {
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  A.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  A.translation() = t;
  return A;
}

TEST(CovarianceLog, RowTakesTheBlocksAtTheLayoutOffsets) {
  const StateLayout layout(2);
  FrameResult frame;
  frame.stats.outcome = FrameOutcome::kUpdated;
  frame.stats.t_ns = 5;
  frame.state.t_ns = 123456789;
  frame.covariance.resize(layout.dim(), layout.dim());
  for (int i = 0; i < layout.dim(); ++i) {
    for (int j = 0; j < layout.dim(); ++j) frame.covariance(i, j) = 100.0 * i + j;
  }
  const std::vector<FrameLogValue> row = covarianceLogRow(frame, layout);
  ASSERT_EQ(row.size(), covarianceLogHeader().size());
  EXPECT_EQ(std::get<int64_t>(row[0]), 123456789);
  const std::vector<std::string>& header = covarianceLogHeader();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const size_t pos_col = 1 + 3 * r + c, rot_col = 10 + 3 * r + c;
      EXPECT_EQ(header[pos_col], std::string("pos_") + "xyz"[r] + "xyz"[c]);
      EXPECT_EQ(header[rot_col], std::string("rot_") + "xyz"[r] + "xyz"[c]);
      EXPECT_EQ(std::get<double>(row[pos_col]),
                frame.covariance(layout.pos().offset + r, layout.pos().offset + c));
      EXPECT_EQ(std::get<double>(row[rot_col]),
                frame.covariance(layout.rot().offset + r, layout.rot().offset + c));
    }
  }
  frame.stats.outcome = FrameOutcome::kTooFewResiduals;  // no pose: NaN cells
  EXPECT_TRUE(std::isnan(std::get<double>(covarianceLogRow(frame, layout)[1])));
}

TEST(CovarianceCsv, RoundTripIsExact) {
  ScratchDir dir;
  std::mt19937_64 rng(3);
  PoseCovarianceLog log;
  for (int i = 0; i < 20; ++i) {
    log.push_back(
        {1'000'000'000'000LL + 100'000'000LL * i, randomSpd(rng, 0.01), randomSpd(rng, 0.002)});
  }
  log[7].P_rot(1, 1) = std::numeric_limits<double>::quiet_NaN();  // a broken frame is kept
  ASSERT_TRUE(writeCovarianceCsv(dir.file("covariance.csv"), log).ok());
  auto read = readCovarianceCsv(dir.file("covariance.csv"));
  ASSERT_TRUE(read.ok()) << read.error();
  ASSERT_EQ(read->size(), log.size());
  for (size_t i = 0; i < log.size(); ++i) {
    EXPECT_EQ((*read)[i].t_ns, log[i].t_ns);
    EXPECT_TRUE((*read)[i].P_pos == log[i].P_pos) << i;
    if (i != 7) {
      EXPECT_TRUE((*read)[i].P_rot == log[i].P_rot) << i;
    }
  }
  EXPECT_TRUE(std::isnan((*read)[7].P_rot(1, 1)));
}

// A covariance.csv in the right format with one cell replaced.
std::string covarianceText(const std::string& column, const std::string& value, int row) {
  std::string text;
  const std::vector<std::string>& header = covarianceLogHeader();
  for (size_t c = 0; c < header.size(); ++c) text += (c ? "," : "") + header[c];
  text += "\n";
  for (int r = 0; r < 3; ++r) {
    for (size_t c = 0; c < header.size(); ++c) {
      std::string cell =
          c == 0 ? std::to_string(1000 + r) : (header[c][4] == header[c][5] ? "0.01" : "0.001");
      if (header[c] == column && r == row) cell = value;
      text += (c ? "," : "") + cell;
    }
    text += "\n";
  }
  return text;
}

TEST(CovarianceCsv, BadFilesGiveErrorsNamingFileLineAndColumn) {
  ScratchDir dir;
  const std::string path = dir.file("covariance.csv");
  writeText(path, covarianceText("", "", -1));
  ASSERT_TRUE(readCovarianceCsv(path).ok()) << readCovarianceCsv(path).error();

  writeText(path, covarianceText("rot_yz", "abc", 1));
  auto e = readCovarianceCsv(path);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find(path), std::string::npos) << e.error();
  EXPECT_NE(e.error().find("rot_yz"), std::string::npos) << e.error();
  EXPECT_NE(e.error().find(path + ":3:"), std::string::npos) << e.error();

  writeText(path, covarianceText("t_ns", "999", 2));  // goes backwards
  e = readCovarianceCsv(path);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find(path + ":4:"), std::string::npos) << e.error();
  EXPECT_NE(e.error().find("does not increase"), std::string::npos) << e.error();

  writeText(path, covarianceText("pos_xy", "0.5", 0));  // pos_yx stays 0.001
  e = readCovarianceCsv(path);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find("position block"), std::string::npos) << e.error();
  EXPECT_NE(e.error().find("not symmetric"), std::string::npos) << e.error();

  writeText(path, "t_ns,pos_xx\n1,0.1\n");
  e = readCovarianceCsv(path);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find("column 'pos_xy' missing"), std::string::npos) << e.error();

  e = readCovarianceCsv(dir.file("absent.csv"));
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find("absent.csv"), std::string::npos) << e.error();
}

RC_GTEST_PROP(NeesAlignment, RecoversAKnownYawAndTranslation, ()) {
  const Eigen::Matrix3d R_est = test::genRotation();
  Eigen::Isometry3d T_est = Eigen::Isometry3d::Identity();
  T_est.linear() = R_est;
  T_est.translation() = test::genTranslation(20.0);
  const double yaw = test::genReal(-M_PI + 1e-6, M_PI - 1e-6);
  const Eigen::Vector3d t = test::genTranslation(50.0);
  const Eigen::Isometry3d A = yawTranslation(yaw, t);
  const SimilarityTransform S = alignYawPositionAtPose(A * T_est, T_est);
  RC_ASSERT((S.R - A.linear()).norm() < 1e-9);
  RC_ASSERT((S.t - t).norm() < 1e-8);
  RC_ASSERT(S.scale == 1.0);
}

RC_GTEST_PROP(NeesAlignment, PoseAlignmentRecoversAKnownRigidTransform, ()) {
  Eigen::Isometry3d T_est = Eigen::Isometry3d::Identity();
  T_est.linear() = test::genRotation();
  T_est.translation() = test::genTranslation(20.0);
  Eigen::Isometry3d A = Eigen::Isometry3d::Identity();
  A.linear() = test::genRotation();
  A.translation() = test::genTranslation(50.0);
  const SimilarityTransform S = alignPoseAtPose(A * T_est, T_est);
  RC_ASSERT((S.R - A.linear()).norm() < 1e-9);
  RC_ASSERT((S.t - A.translation()).norm() < 1e-8);
  RC_ASSERT(S.scale == 1.0);
}

TEST(NeesAlignment, KeepsTheTiltAtTheFirstPose) {
  // The truth differs from the estimate by a yaw and a 2-deg roll: only the yaw is aligned, the
  // roll stays in the orientation error (it is observable from gravity, and in the covariance).
  Eigen::Isometry3d T_est = yawTranslation(0.3, Eigen::Vector3d(1, 2, 3));
  Eigen::Isometry3d T_gt = yawTranslation(1.1, Eigen::Vector3d(-4, 0, 1)) * T_est;
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(0.035, Eigen::Vector3d::UnitX()).matrix();
  T_gt.linear() = T_gt.linear() * tilt;
  const SimilarityTransform S = alignYawPositionAtPose(T_gt, T_est);
  EXPECT_NEAR(std::atan2(S.R(1, 0), S.R(0, 0)), 1.1, 1e-3);
  EXPECT_NEAR(S.R(2, 2), 1.0, 1e-12);  // a pure z rotation
  const Eigen::Vector3d dtheta = so3::log((S.R * T_est.linear()).transpose() * T_gt.linear());
  EXPECT_NEAR(dtheta.norm(), 0.035, 1e-3);
}

// Truth in its own world; the estimator's world is A^-1 of it; each estimate after the first is
// truth ⊞ [dθ; dp] with dθ = L_rot u, dp = L_pos v, so its NEES is exactly |u|^2 and |v|^2.
struct Designed {
  Trajectory gt, est;
  PoseCovarianceLog cov;
  std::vector<double> nees_pos, nees_rot;
};

Designed makeDesigned(uint64_t seed, const Eigen::Isometry3d& A_gt_est, double t_offset_ns = 0) {
  Designed d;
  const Trajectory truth = test::makeRandomTrajectory(seed, 400);
  std::mt19937_64 rng(seed + 1);
  std::normal_distribution<double> n01(0.0, 1.0);
  // Ground truth at every sample; estimates at every 4th, between samples when offset.
  d.gt = truth;
  const Eigen::Isometry3d A_est_gt = A_gt_est.inverse();
  for (size_t i = 4; i + 4 < truth.size(); i += 4) {
    StampedPose truth_pose = truth[i];
    if (t_offset_ns != 0) {  // halfway to the next sample: the truth is interpolated there
      const int64_t t = truth[i].t_ns + static_cast<int64_t>(t_offset_ns);
      truth_pose.t_ns = t;
      truth_pose.T_w_b = *interpolatePose(truth, t, 1'000'000'000);
    }
    const Eigen::Isometry3d T_true_in_est = A_est_gt * truth_pose.T_w_b;
    PoseCovarianceSample c;
    c.t_ns = truth_pose.t_ns;
    c.P_pos = randomSpd(rng, 0.02);
    c.P_rot = randomSpd(rng, 0.005);
    Eigen::Vector3d u(n01(rng), n01(rng), n01(rng)), v(n01(rng), n01(rng), n01(rng));
    if (d.est.empty()) u.setZero(), v.setZero();  // the alignment pose: exact
    const Eigen::Vector3d dtheta = c.P_rot.llt().matrixL() * u;
    const Eigen::Vector3d dp = c.P_pos.llt().matrixL() * v;
    StampedPose e;
    e.t_ns = truth_pose.t_ns;
    e.T_w_b.linear() = T_true_in_est.linear() * so3::exp(dtheta).transpose();  // R_gt = R Exp(dθ)
    e.T_w_b.translation() = T_true_in_est.translation() - dp;                  // p_gt = p + dp
    if (!d.est.empty()) {
      d.nees_rot.push_back(u.squaredNorm());
      d.nees_pos.push_back(v.squaredNorm());
    }
    d.est.push_back(e);
    d.cov.push_back(c);
  }
  return d;
}

TEST(NeesSeries, GivesTheDesignedNeesInTheEstimatorsWorld) {
  // The estimator's world differs from the truth's by a yaw and, for the 6-DoF alignment (the
  // estimator's initial-frame gauge), a 2-deg tilt as well.
  Eigen::Isometry3d A = yawTranslation(2.4, Eigen::Vector3d(10, -3, 0.7));
  for (const NeesAlignment alignment : {NeesAlignment::kPose, NeesAlignment::kYawPosition}) {
    if (alignment == NeesAlignment::kPose) {
      A.linear() = A.linear() * Eigen::AngleAxisd(0.035, Eigen::Vector3d(1, 1, 0).normalized());
    } else {
      A = yawTranslation(2.4, Eigen::Vector3d(10, -3, 0.7));
    }
    NeesOptions options;
    options.alignment = alignment;
    SCOPED_TRACE(describe(alignment));
    for (double offset : {0.0, 7e6}) {
      const Designed d = makeDesigned(5, A, offset);
      auto series = computeNeesSeries(d.gt, d.est, d.cov, options);
      ASSERT_TRUE(series.ok()) << series.error();
      EXPECT_EQ(series->aligned_at_t_ns, d.est.front().t_ns);
      EXPECT_LT((series->S_gt_est.R - A.linear()).norm(), 1e-9);
      ASSERT_EQ(series->samples.size(), d.nees_pos.size());
      for (size_t k = 0; k < d.nees_pos.size(); ++k) {
        EXPECT_NEAR(series->samples[k].position, d.nees_pos[k], 1e-6 * (1 + d.nees_pos[k])) << k;
        EXPECT_NEAR(series->samples[k].orientation, d.nees_rot[k], 1e-5 * (1 + d.nees_rot[k])) << k;
      }
    }
  }
}

TEST(NeesSeries, ErrorsAndGapsAreReported) {
  const Designed d = makeDesigned(9, Eigen::Isometry3d::Identity());
  PoseCovarianceLog fewer = d.cov;
  fewer.erase(fewer.begin() + 5);
  auto series = computeNeesSeries(d.gt, d.est, fewer);
  ASSERT_TRUE(series.ok()) << series.error();
  EXPECT_EQ(series->without_covariance, 1u);
  EXPECT_EQ(series->samples.size(), d.est.size() - 2);

  PoseCovarianceLog shifted = d.cov;
  for (PoseCovarianceSample& c : shifted) c.t_ns += 3'000'000;  // > 1 ms, < the pose spacing
  EXPECT_FALSE(computeNeesSeries(d.gt, d.est, shifted).ok());
  EXPECT_FALSE(computeNeesSeries({}, d.est, d.cov).ok());
  Trajectory late = d.est;
  for (StampedPose& p : late) p.t_ns += 1'000'000'000'000LL;
  auto outside = computeNeesSeries(d.gt, late, d.cov);
  ASSERT_FALSE(outside.ok());
  EXPECT_NE(outside.error().find("time span"), std::string::npos) << outside.error();
}

TEST(NeesCsv, RoundTrip) {
  ScratchDir dir;
  std::vector<NeesSample> samples{{100, 2.5, 3.25}, {200, std::nan(""), 1.0}, {300, 0.5, 7.0}};
  ASSERT_TRUE(writeNeesCsv(dir.file("nees.csv"), samples).ok());
  auto read = readNeesCsv(dir.file("nees.csv"));
  ASSERT_TRUE(read.ok()) << read.error();
  ASSERT_EQ(read->size(), 3u);
  EXPECT_EQ((*read)[2].t_ns, 300);
  EXPECT_EQ((*read)[0].orientation, 3.25);
  EXPECT_TRUE(std::isnan((*read)[1].position));
}

TEST(MonteCarloNees, AveragesOverRunsAtSharedStepsWithTheChiSquareBand) {
  // 3 runs; run 2 misses the step at 0.3 s and has a NaN at 0.4 s: both steps are left out of
  // the position ANEES (orientation keeps 0.4 s).
  auto run = [](std::vector<double> pos, std::vector<double> ori, std::vector<int64_t> t_ms) {
    std::vector<NeesSample> r;
    for (size_t i = 0; i < t_ms.size(); ++i) r.push_back({t_ms[i] * 1'000'000 + 7, pos[i], ori[i]});
    return r;
  };
  const std::vector<std::vector<NeesSample>> runs{
      run({1, 2, 3, 4, 5}, {1, 1, 1, 1, 1}, {100, 200, 300, 400, 500}),
      run({3, 4, 5, 6, 7}, {2, 2, 2, 2, 2}, {100, 200, 300, 400, 500}),
      run({2, 3, std::nan(""), 8}, {3, 3, 3, 3}, {100, 200, 400, 500})};
  const MonteCarloNees mc = aggregateNees(runs);
  EXPECT_EQ(mc.runs, 3);
  ASSERT_EQ(mc.position_t_s.size(), 3u);
  EXPECT_NEAR(mc.position_t_s[2], 0.5, 1e-12);
  EXPECT_NEAR(mc.position.average_by_step[0], 2.0, 1e-12);
  EXPECT_NEAR(mc.position.average_by_step[2], 20.0 / 3.0, 1e-12);
  ASSERT_EQ(mc.orientation_t_s.size(), 4u);
  EXPECT_NEAR(mc.orientation.mean, 2.0, 1e-12);
  const NeesBand band = averageNeesBand(3, 3, 0.95);
  EXPECT_NEAR(mc.position.step_band.lo, band.lo, 1e-12);
  EXPECT_NEAR(mc.position.step_band.hi, band.hi, 1e-12);
  EXPECT_GT(band.lo, 0.5);
  EXPECT_LT(band.hi, 7.0);
}

TEST(MonteCarloNees, ConsistentSyntheticRunsLandInTheBand) {
  // 12 runs of designed estimates whose errors are drawn from their covariance: the ANEES per
  // step is chi2(36)/12, so about 95% of the steps lie in the band and the mean is near 3.
  std::vector<std::vector<NeesSample>> runs;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    Designed d = makeDesigned(100, yawTranslation(0.1 * seed, Eigen::Vector3d(seed, 0, 0)));
    // Same trajectory and stamps for every run (as seeds of one scenario); new errors per seed.
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    std::vector<NeesSample> r;
    for (size_t k = 1; k < d.est.size(); ++k) {
      const Eigen::Vector3d u(n01(rng), n01(rng), n01(rng)), v(n01(rng), n01(rng), n01(rng));
      r.push_back({d.est[k].t_ns, v.squaredNorm(), u.squaredNorm()});
    }
    runs.push_back(r);
  }
  const MonteCarloNees mc = aggregateNees(runs);
  EXPECT_EQ(mc.position.steps, 97);
  EXPECT_NEAR(mc.position.mean, 3.0, 0.3);
  EXPECT_NEAR(mc.orientation.mean, 3.0, 0.3);
  EXPECT_GT(mc.position.fraction_in_band, 0.85);
  EXPECT_GT(mc.orientation.fraction_in_band, 0.85);
}

}  // namespace
}  // namespace omnilivo
