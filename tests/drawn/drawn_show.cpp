// Printing a drawn case: summary, YAML, a copy of the YAML on disk, and the commands that rerun it.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <system_error>

#include <gtest/gtest.h>

#include "sim/scenario/scenario_yaml.h"
#include "tests/drawn/drawn_case.h"

namespace omnilivo::drawn {
namespace {

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string exposures(const DrawnCase& c) {
  std::string out;
  for (int i = 0; i < c.spec.cameras; ++i) {
    const CameraDraw& d = c.spec.camera[static_cast<size_t>(i)];
    out += (i ? "," : "") + std::string(toString(d.exposure));
    if (d.exposure == ExposureKind::kSteps || d.exposure == ExposureKind::kRamp) {
      out += " x" + fixed(kExposureFactors[static_cast<size_t>(d.factor_index)], 2);
    }
  }
  return out;
}

/// The spacing the rig has (left/front/right needs three cameras, a ring otherwise).
Spacing effectiveSpacing(const DrawnSpec& s) {
  return s.spacing == Spacing::kLeftFrontRight && s.cameras != 3 ? Spacing::kRing : s.spacing;
}

/// The running test's name, "Suite.Name", or "drawn" outside a test.
std::string testName() {
  const testing::TestInfo* info = testing::UnitTest::GetInstance()->current_test_info();
  if (info == nullptr) return "drawn";
  return std::string(info->test_suite_name()) + "." + info->name();
}

}  // namespace

std::string describe(const DrawnCase& c) {
  const DrawnSpec& s = c.spec;
  const WalkParams& w = c.scenario.trajectory.walk;
  std::ostringstream os;
  os << kBaseScenarios[static_cast<size_t>(s.base)] << ": " << s.cameras << " camera"
     << (s.cameras > 1 ? "s " : " ") << toString(effectiveSpacing(s)) << ", FoV " << s.fov_deg
     << " deg, " << toString(s.image) << (s.pitch ? ", pitched" : "") << ", exposure "
     << exposures(c) << "; walk " << fixed(w.speed_mps, 2) << " m/s, turns " << s.turn_rate_dps
     << " deg/s peak (" << fixed(w.turns.angle_deg, 1) << " deg in " << fixed(w.turns.duration_s, 1)
     << " s), shake " << s.shake_level << (s.dim_lights ? ", lights to " : "")
     << (s.dim_lights ? std::to_string(s.dim_pct) + " %" : "") << "; IMU noise x"
     << fixed(kImuNoiseScales[static_cast<size_t>(s.imu_noise)], 1) << ", range noise "
     << fixed(c.scenario.lidar.range_noise_m, 3) << " m, image noise "
     << fixed(c.run.image_noise_sigma_dn, 1) << " DN, " << c.scenario.lidar.points_per_scan
     << " points/scan; " << fixed(c.scenario.duration_ci_s, 1) << " s (standing "
     << fixed(w.static_start_s, 1) << " s), seed " << c.scenario.seed;
  for (const ScenarioFault& f : c.scenario.faults) {
    os << "; " << faultTypeName(f.type) << " camera " << f.camera << " [" << fixed(f.start_s, 1)
       << ", " << fixed(f.start_s + f.duration_s, 1) << ") s, sigma " << fixed(f.sigma_dn, 1)
       << " DN";
  }
  return os.str();
}

std::string reproduceCommands(const DrawnCase& c, const std::string& yaml_path,
                              const std::string& out_dir) {
  const std::string bin = std::string(OMNILIVO_BINARY_DIR) + "/bin/omnilivo";
  std::ostringstream os;
  os << bin << " simulate " << yaml_path << " -o " << out_dir << " --duration "
     << c.scenario.duration_s() << " --image-noise " << c.run.image_noise_sigma_dn << " -q\n"
     << bin << " run " << out_dir << "/sequence.bag --calib " << out_dir << "/calib.yaml --config "
     << presetPath(c.run) << " --vision " << (c.run.vision ? "on" : "off") << " -o " << out_dir
     << "/run -q\n"
     << bin << " evaluate " << out_dir << "/groundtruth.tum " << out_dir << "/run/trajectory.tum\n";
  return os.str();
}

std::string writeCaseYaml(const DrawnCase& c) {
  const std::string& yaml = c.yaml;
  char hash[32];
  std::snprintf(hash, sizeof(hash), "%016zx", std::hash<std::string>{}(yaml));
  const std::filesystem::path dir =
      std::filesystem::path(testing::TempDir()) / "omnilivo_drawn" / testName();
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const std::filesystem::path path = dir / ("case_" + std::string(hash) + ".yaml");
  std::ofstream out(path);
  out << yaml;
  return out.good() ? path.string() : std::string();
}

void showValue(const DrawnCase& c, std::ostream& os) {
  const std::string path = writeCaseYaml(c);
  const std::string yaml_path = path.empty() ? "case.yaml" : path;
  const std::string out_dir = path.empty() ? "OUT" : path.substr(0, path.size() - 5);
  os << "drawn case: " << describe(c) << "\n";
  os << "scenario YAML (" << (path.empty() ? "could not be written" : "written to " + path)
     << "):\n"
     << c.yaml;
  os << "rerun it (estimator preset " << c.run.preset << ", vision "
     << (c.run.vision ? "on" : "off") << "):\n"
     << reproduceCommands(c, yaml_path, out_dir);
}

}  // namespace omnilivo::drawn
