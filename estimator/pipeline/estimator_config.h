#pragma once
// The estimator's configuration: one plain struct with defaults, composed of the module configs,
// handed to Estimator's constructor. The defaults are estimator/config/default.yaml's values (a
// test compares every key), so a run without a preset runs that preset. estimator/io/
// estimator_config_yaml.h fills it from a preset and checks ranges, and writes it back.
// The IMU noise densities and the extrinsics come from the rig calibration, not from here.

#include <cstdint>
#include <string>
#include <vector>

#include "estimator/core/esikf.h"
#include "estimator/core/imu_init.h"
#include "estimator/core/imu_propagation.h"
#include "estimator/core/imu_undistort.h"
#include "estimator/lidar/map/map_cloud.h"
#include "estimator/lidar/map/voxel_map_config.h"
#include "estimator/lidar/update/lidar_update.h"
#include "estimator/lidar/update/scan_preprocess.h"
#include "estimator/packets/packet_builder.h"
#include "estimator/vision/map/colored_map.h"
#include "estimator/vision/map/migration.h"
#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/adaptive_covariance.h"
#include "estimator/vision/update/vio_update.h"

namespace omnilivo {

/// Bad-input handling of the pipeline (ARCHITECTURE.md, "Errors").
struct RobustnessConfig {
  // A packet whose IMU leaves a hole longer than this (between samples, or between the state
  // and the first sample / the last sample and the packet time) is skipped: the state is carried
  // across it by holding the IMU reading and the velocity covariance is inflated.
  int64_t max_imu_gap_ns = 50'000'000;
  double gap_velocity_std_m_s = 1.0;  // added (in quadrature) to the velocity std after a gap
};

/// The photometric update as the estimator runs it by default (and default.yaml, livo_sim.yaml
/// say): the paper's exposure model. Every tau is estimated, the first frame's references fix
/// the scale, Eq. (9)'s tau_ref and Eq. (10)'s reference tau are the stored exposures (times the
/// camera's map scale, exposure_scale.h), and a patch with a sample at or above 190 (clipped)
/// gives no rows, nor does one whose reference warp stretches or shrinks it by more than 1.4
/// (photometric_residual.h, max_warp_scale). VioUpdateConfig's own defaults
/// (kFixedCamera, kState, no warp-scale gate) stay for its unit tests.
inline VioUpdateConfig defaultEstimatorVioUpdate() {
  VioUpdateConfig c;
  c.max_warp_scale = 1.4;
  c.gauge = VioUpdateConfig::Gauge::kFirstFrame;
  c.intra_reference_tau = VioUpdateConfig::IntraReferenceTau::kStored;
  c.cross_reference_tau = VioUpdateConfig::CrossReferenceTau::kStored;
  c.exposure_scale.enabled = true;
  c.max_intensity = 190.0;
  return c;
}

/// IMU propagation as the estimator runs it by default: with the paper's exposure model each
/// tau follows a random walk of log tau of 0.6 / sqrt(s) (exposure steps, auto-exposure, the
/// lights: all change tau by factors, so a dimming to a quarter needs 4x the absolute step).
inline PropagationConfig defaultEstimatorPropagation() {
  PropagationConfig c;
  c.noise.tau_random_walk = 0.6;
  c.noise.tau_random_walk_relative = true;
  return c;
}

/// The IMU initialisation as the estimator runs it by default: a 0.5 s static window, and the
/// world is the levelled first body frame (its tilt uncertainty lives in g_w, correlated with
/// b_a), which with the tracked map error below keeps the filter closest to consistent.
inline ImuInitConfig defaultEstimatorImuInit() {
  ImuInitConfig c;
  c.window_s = 0.5;
  c.prior.tilt_gauge = TiltGauge::kInitialFrame;
  return c;
}

/// Scan preparation by default: returns beyond 100 m dropped (the rigs' useful range).
inline ScanPreprocessConfig defaultEstimatorPreprocess() {
  ScanPreprocessConfig c;
  c.max_range_m = 100.0;
  return c;
}

/// The voxel map by default: the map's error tracked per map epoch (lidar/update/map_epochs.h),
/// with the initial-frame gauge above.
inline VoxelMapConfig defaultEstimatorMap() {
  VoxelMapConfig c;
  c.map_error_epochs = true;
  return c;
}

/// The exported map by default: one point per 0.1 m cell.
inline MapCloudConfig defaultEstimatorMapCloud() {
  MapCloudConfig c;
  c.voxel_m = 0.1;
  return c;
}

/// The multi-camera vision update (paper Alg. 1 lines 3-16, vio_module.h). Every switch the paper
/// ablates is here: vision on/off, adaptive covariance (covariance.enabled), Cross-View migration
/// (migration.enabled: off = only intra-camera references), the cameras used.
struct VisionConfig {
  // On: the update runs with the rig's cameras (a rig without cameras runs LIO only; `omnilivo
  // run` records that as off in its config.yaml).
  bool enabled = true;
  std::vector<int> cameras;               // rig camera indices used; empty = all
  std::vector<std::string> camera_names;  // or by CameraCalib::name (resolved at construction)
  VisualPointConfig point;                // patch_size, pyramid_levels, observation rules
  VioUpdateConfig update = defaultEstimatorVioUpdate();  // ESIKF, gates, exposure model
  AdaptiveCovarianceConfig covariance;  // Eq. (19-20); enabled = false: fixed_sigma
  MigrationConfig migration;            // Eq. (4); enabled = false: no Cross-View rows
  ReferenceSelectionConfig reference;   // Eq. (4b)
  int grid_cell_px = 40;                // new-point grid and one tracked point per cell
  double min_shi_tomasi = 5.0;          // (intensity / px)^2: weaker corners never become points
  int new_point_tries_per_cell = 3;     // best-scored scan points tried for a plane per cell
  // Visual map bound (besides voxel pruning); a full map evicts its least recently tracked points.
  int max_visual_points = 6000;
  // A visual point rejected by this many VIO updates in a row (not an inlier at the posterior:
  // outlier, warp out of range, reference outside) is removed, freeing its cell (0: never).
  int retire_after_rejections = 5;
  int max_tracks_per_frame = 0;  // tracked points per frame, spread evenly (0: no cap)
  // Occlusion / depth discontinuity: a point is skipped when the scan has a return nearer than
  // z - (abs + rel z) within one depth cell around its pixel.
  int depth_cell_px = 8;
  double occlusion_tol_abs_m = 0.3;
  double occlusion_tol_rel = 0.05;
  ColoredMapConfig colored_map;
  // The map's own error (lidar/update/map_error.h) in the VIO update as in the LiDAR update: the
  // visual points sit on the LiDAR map and their reference patches were taken at poses registered
  // to it, so the photometric rows give the pose relative to the same map. The LiDAR update's Σ_m
  // is held out of the prior during the VIO update and added back after it (needs
  // map.model_map_error; off: the VIO update may shrink the pose covariance below the map's error).
  bool model_map_error = true;
  // Not a preset key: a test's observer. Fills VisionFrameStats::tracks (no effect on the run).
  bool record_tracks = false;
};

struct EstimatorConfig {
  // Packet building (Eq. 1-3) in front of the estimator (estimator_runner.h); num_cameras and
  // the trigger source are set from the rig and vision.enabled (LIO only: LiDAR scan ends).
  PacketBuilderConfig packets;
  ImuInitConfig imu_init = defaultEstimatorImuInit();
  // Noise densities are overwritten from the rig's ImuCalib (tau_random_walk is not).
  PropagationConfig propagation = defaultEstimatorPropagation();
  UndistortConfig undistort;
  ScanPreprocessConfig preprocess = defaultEstimatorPreprocess();
  LidarUpdateConfig lidar;
  VoxelMapConfig map = defaultEstimatorMap();
  MapCloudConfig map_cloud = defaultEstimatorMapCloud();
  RobustnessConfig robustness;
  VisionConfig vision;
};

}  // namespace omnilivo
