// estimator/io/estimator_config_yaml: presets load, every key is optional, errors name file,
// line, key and value.

#include <gtest/gtest.h>

#include <string>

#include "estimator/io/estimator_config_yaml.h"

namespace omnilivo {
namespace {

const std::string kConfigDir = std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/";

TEST(EstimatorConfigYaml, PresetsLoad) {
  // default.yaml runs the cameras a calibration has; the MID360 preset is LiDAR-inertial.
  for (const char* name : {"default.yaml", "lio_mid360.yaml"}) {
    const auto c = loadEstimatorConfig(kConfigDir + name);
    ASSERT_TRUE(c.ok()) << c.error();
    EXPECT_EQ(c->vision.enabled, std::string(name) == "default.yaml") << name;
  }
  const auto mid360 = loadEstimatorConfig(kConfigDir + "lio_mid360.yaml");
  ASSERT_TRUE(mid360.ok());
  EXPECT_EQ(mid360->packets.trigger_source, TriggerSource::kLidarScanEnd);
  EXPECT_DOUBLE_EQ(mid360->preprocess.downsample_voxel_m, 0.5);
  EXPECT_DOUBLE_EQ(mid360->map.planarity_threshold, 0.01);
  EXPECT_TRUE(mid360->imu_init.assume_level_after_timeout);
}

TEST(EstimatorConfigYaml, EmptyTextGivesTheDefaults) {
  const EstimatorConfig defaults;
  for (const char* text : {"", "# only a comment\n", "{}"}) {
    const auto c = parseEstimatorConfig(text, "empty.yaml");
    ASSERT_TRUE(c.ok()) << c.error();
    EXPECT_EQ(c->preprocess.max_points, defaults.preprocess.max_points);
    EXPECT_EQ(c->robustness.max_imu_gap_ns, defaults.robustness.max_imu_gap_ns);
    EXPECT_EQ(c->lidar.esikf.max_iterations, defaults.lidar.esikf.max_iterations);
  }
}

TEST(EstimatorConfigYaml, ValuesAndUnitsAreRead) {
  const auto c = parseEstimatorConfig(
      "packets: {trigger_source: cameras, max_point_to_trigger_ms: 50.5}\n"
      "imu_init:\n  fallback: assume_level\n  prior: {vel_std_m_s: 0.2}\n"
      "lidar:\n  sigma_bearing_deg: 0.2\n  max_iterations: 7\n  gate_with_pose_covariance: false\n"
      "  reassociate_rot_deg: 0\n  reassociate_pos_m: 0.02\n"
      "robustness: {max_imu_gap_ms: 30}\n"
      "map: {voxel_size_m: 1.0, max_levels: 2, map_error_correlation: 0.25,\n"
      "      map_error_epochs: false, map_error_whole_state: true, map_error_epoch_s: 2.5,\n"
      "      map_error_max_epochs: 9}\n"
      "map_cloud: {enabled: false}\n"
      "vision: {enabled: true, exposure_scale_random_walk: 0.05, patch_gain_sigma: 0.03}\n"
      "propagation: {tau_random_walk: 0.6, tau_random_walk_relative: true}\n"
      "undistort:\n",
      "x.yaml");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_EQ(c->packets.trigger_source, TriggerSource::kCameras);
  EXPECT_EQ(c->packets.max_point_to_trigger_ns, 50'500'000);
  EXPECT_EQ(c->imu_init.fallback, ImuInitFallback::kAssumeLevel);
  EXPECT_DOUBLE_EQ(c->imu_init.prior.vel_std_m_s, 0.2);
  EXPECT_NEAR(c->lidar.noise.sigma_bearing_rad, 0.2 * 3.14159265358979 / 180.0, 1e-12);
  EXPECT_EQ(c->lidar.esikf.max_iterations, 7);
  EXPECT_FALSE(c->lidar.gate_with_pose_covariance);
  EXPECT_DOUBLE_EQ(c->lidar.reassociate_rot_deg, 0.0);
  EXPECT_DOUBLE_EQ(c->lidar.reassociate_pos_m, 0.02);
  EXPECT_EQ(c->robustness.max_imu_gap_ns, 30'000'000);
  EXPECT_DOUBLE_EQ(c->map.voxel_size_m, 1.0);
  EXPECT_EQ(c->map.max_levels, 2);
  EXPECT_DOUBLE_EQ(c->map.map_error_correlation, 0.25);
  EXPECT_TRUE(c->map.map_error_whole_state);
  EXPECT_FALSE(c->map.map_error_epochs);
  EXPECT_DOUBLE_EQ(c->map.map_error_epoch_s, 2.5);
  EXPECT_EQ(c->map.map_error_max_epochs, 9);
  EXPECT_FALSE(c->map_cloud.enabled);
  EXPECT_TRUE(c->vision.enabled);
  EXPECT_DOUBLE_EQ(c->vision.update.exposure_scale.random_walk, 0.05);
  EXPECT_DOUBLE_EQ(c->vision.update.patch_gain_sigma, 0.03);
  EXPECT_DOUBLE_EQ(c->propagation.noise.tau_random_walk, 0.6);
  EXPECT_TRUE(c->propagation.noise.tau_random_walk_relative);
}

struct BadCase {
  const char* text;
  const char* expect[3];  // substrings of the error
};

TEST(EstimatorConfigYaml, ErrorsNameFileLineKeyAndValue) {
  const BadCase cases[] = {
      {"lidar:\n  sigma_range_m: -1\n", {"bad.yaml:2", "lidar.sigma_range_m", "-1"}},
      {"lidar:\n  sigma_rnage_m: 0.1\n", {"bad.yaml:2", "lidar.sigma_rnage_m", "unknown key"}},
      {"lidarr: {}\n", {"bad.yaml:1", "lidarr", "unknown key"}},
      {"map:\n  max_levels: 2.5\n", {"bad.yaml:2", "map.max_levels", "2.5"}},
      {"map: {min_points_to_fit: 10, max_points_per_node: 5}\n",
       {"bad.yaml:1", "map.max_points_per_node", "min_points_to_fit"}},
      {"preprocess: {min_range_m: 5, max_range_m: 2}\n", {"bad.yaml", "max_range_m", "2"}},
      {"imu_init:\n  fallback: maybe\n", {"bad.yaml:2", "imu_init.fallback", "maybe"}},
      {"imu_init:\n  prior:\n    pos_std_m: .nan\n",
       {"bad.yaml:3", "imu_init.prior.pos_std_m", "finite"}},
      {"vision: {enabled: yes please}\n", {"bad.yaml:1", "vision.enabled", "yes please"}},
      {"lidar: 5\n", {"bad.yaml:1", "lidar", "mapping"}},
      {"robustness: {max_imu_gap_ms: 0}\n", {"bad.yaml", "robustness.max_imu_gap_ms", "0"}},
      {"lidar: [1, 2\n", {"bad.yaml:", "syntax", ""}},
      {"map: {voxel_size_m: 1}\nmap: {voxel_size_m: 2}\n", {"bad.yaml", "map", "twice"}},
      {"map:\n  map_error_correlation: 1.5\n", {"bad.yaml:2", "map.map_error_correlation", "1.5"}},
      {"map:\n  map_error_max_epochs: 0\n", {"bad.yaml:2", "map.map_error_max_epochs", "0"}},
      {"map:\n  map_error_epoch_s: -1\n", {"bad.yaml:2", "map.map_error_epoch_s", "-1"}},
      {"vision:\n  exposure_scale_random_walk: -0.1\n",
       {"bad.yaml:2", "vision.exposure_scale_random_walk", "-0.1"}},
      {"propagation: {tau_random_walk_relative: 2}\n",
       {"bad.yaml:1", "propagation.tau_random_walk_relative", "2"}},
      {"map: {map_error_epochs: true, map_error_whole_state: true}\n",
       {"bad.yaml:1", "map.map_error_epochs", "map_error_whole_state"}},
  };
  for (const BadCase& c : cases) {
    const auto r = parseEstimatorConfig(c.text, "bad.yaml");
    ASSERT_FALSE(r.ok()) << c.text;
    for (const char* e : c.expect) {
      EXPECT_NE(r.error().find(e), std::string::npos) << "'" << e << "' not in: " << r.error();
    }
  }
}

TEST(EstimatorConfigYaml, MissingFileIsAnError) {
  const auto r = loadEstimatorConfig("/nonexistent/preset.yaml");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("/nonexistent/preset.yaml"), std::string::npos);
}

}  // namespace
}  // namespace omnilivo
