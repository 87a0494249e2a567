#pragma once
// The keys of the estimator preset YAML, listed once: each visit function walks one section of
// EstimatorConfig with a section object S that either reads the keys (estimator_config_yaml.cpp)
// or writes them (estimator_config_write.cpp), so that a written config holds every key the
// reader knows. Internal to estimator/io.
//
// S provides: child(key) (a nested section), real / integer / boolean / choice / duration /
// degrees / cameraList (one key each, with the allowed range), and for the cross-field checks
// checking() (true while reading without an error so far), has(key) and fail(key, problem).

#include <cstdint>
#include <limits>
#include <string>

#include "estimator/pipeline/estimator_config.h"

namespace omnilivo::config_keys {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Allowed values of a number: [lo, hi] with either end open.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
};
inline const Range kPositive{0.0, kInf, true, false};
inline const Range kNonNegative{0.0, kInf, false, false};
inline const Range kAny{};

constexpr double kMs = 1e6;  // ns per millisecond
constexpr double kS = 1e9;   // ns per second

template <class S>
void visitPackets(S& top, PacketBuilderConfig* c) {
  S s = top.child("packets");
  s.template choice<TriggerSource>("trigger_source", &c->trigger_source,
                                   {{"auto", TriggerSource::kAuto},
                                    {"cameras", TriggerSource::kCameras},
                                    {"lidar_scan_end", TriggerSource::kLidarScanEnd}});
  s.duration("sync_tolerance_ms", &c->sync_tolerance_ns, kNonNegative, kMs);
  s.integer("min_images_per_trigger", &c->min_images_per_trigger, kNonNegative);
  s.duration("max_point_to_trigger_ms", &c->max_point_to_trigger_ns, kPositive, kMs);
  s.duration("imu_boundary_reach_ms", &c->imu_boundary_reach_ns, kNonNegative, kMs);
  s.duration("imu_gap_threshold_ms", &c->imu_gap_threshold_ns, kPositive, kMs);
  s.duration("max_stream_lag_ms", &c->max_stream_lag_ns, kAny, kMs);
}

template <class S>
void visitImuInit(S& top, ImuInitConfig* c) {
  S s = top.child("imu_init");
  s.real("window_s", &c->window_s, kPositive);
  s.integer("min_samples", &c->min_samples, Range{2, kInf});
  s.real("max_accel_norm_std", &c->max_accel_norm_std, kPositive);
  s.real("max_gyro_norm_std", &c->max_gyro_norm_std, kPositive);
  s.real("max_gyro_mean", &c->max_gyro_mean, kPositive);
  s.real("nominal_gravity", &c->nominal_gravity, Range{1.0, 20.0});
  s.real("max_gravity_deviation", &c->max_gravity_deviation, kPositive);
  s.template choice<ImuInitFallback>("fallback", &c->fallback,
                                     {{"fail", ImuInitFallback::kFail},
                                      {"assume_level", ImuInitFallback::kAssumeLevel},
                                      {"wait_for_static", ImuInitFallback::kWaitForStatic}});
  s.real("wait_timeout_s", &c->wait_timeout_s, kPositive);
  s.boolean("assume_level_after_timeout", &c->assume_level_after_timeout);
  S p = s.child("prior");
  ImuInitPrior& q = c->prior;
  p.template choice<TiltGauge>(
      "tilt_gauge", &q.tilt_gauge,
      {{"initial_frame", TiltGauge::kInitialFrame}, {"gravity", TiltGauge::kGravity}});
  p.real("roll_pitch_std_rad", &q.roll_pitch_std_rad, kPositive);
  p.real("yaw_std_rad", &q.yaw_std_rad, kPositive);
  p.real("pos_std_m", &q.pos_std_m, kPositive);
  p.real("vel_std_m_s", &q.vel_std_m_s, kPositive);
  p.real("gyro_bias_std", &q.gyro_bias_std, kPositive);
  p.real("accel_bias_std", &q.accel_bias_std, kPositive);
  p.real("gravity_std", &q.gravity_std, kPositive);
  p.real("tau_std", &q.tau_std, kPositive);
  p.real("fallback_roll_pitch_std_rad", &q.fallback_roll_pitch_std_rad, kPositive);
}

template <class S>
void visitPropagation(S& top, PropagationConfig* c) {
  S s = top.child("propagation");
  s.duration("max_step_ms", &c->max_step_ns, kPositive, kMs);
  s.duration("gap_threshold_ms", &c->gap_threshold_ns, kPositive, kMs);
  s.real("tau_random_walk", &c->noise.tau_random_walk, kNonNegative);
  s.boolean("tau_random_walk_relative", &c->noise.tau_random_walk_relative);
}

template <class S>
void visitUndistort(S& top, UndistortConfig* c) {
  S s = top.child("undistort");
  s.duration("max_extrapolation_ms", &c->max_extrapolation_ns, kNonNegative, kMs);
}

template <class S>
void visitPreprocess(S& top, ScanPreprocessConfig* c) {
  S s = top.child("preprocess");
  s.real("downsample_voxel_m", &c->downsample_voxel_m, Range{0.0, 100.0});
  s.integer("max_points", &c->max_points, kNonNegative);
  s.integer("point_stride", &c->point_stride, Range{1, 1000});
  s.real("min_range_m", &c->min_range_m, kNonNegative);
  s.real("max_range_m", &c->max_range_m, kPositive);
  if (s.checking() && !(c->min_range_m < c->max_range_m)) {
    s.fail(s.has("max_range_m") ? "max_range_m" : "min_range_m",
           "min_range_m must be below max_range_m");
  }
}

template <class S>
void visitLidar(S& top, LidarUpdateConfig* c) {
  S s = top.child("lidar");
  s.real("sigma_range_m", &c->noise.sigma_range_m, kPositive);
  s.degrees("sigma_bearing_deg", &c->noise.sigma_bearing_rad, Range{0.0, 90.0, true, false});
  s.integer("max_iterations", &c->esikf.max_iterations, Range{1, 100});
  s.real("rot_threshold_deg", &c->esikf.rot_threshold_deg, kPositive);
  s.real("pos_threshold_mm", &c->esikf.pos_threshold_mm, kPositive);
  s.boolean("gate_with_pose_covariance", &c->gate_with_pose_covariance);
  s.integer("min_residuals", &c->min_residuals, Range{1, kInf});
  s.real("reassociate_rot_deg", &c->reassociate_rot_deg, Range{0.0, 180.0});
  s.real("reassociate_pos_m", &c->reassociate_pos_m, Range{0.0, kInf});
}

template <class S>
void visitMap(S& top, VoxelMapConfig* c) {
  S s = top.child("map");
  s.real("voxel_size_m", &c->voxel_size_m, kPositive);
  s.integer("max_levels", &c->max_levels, Range{1, 8});
  s.integer("min_points_to_fit", &c->min_points_to_fit, Range{3, kInf});
  s.real("planarity_threshold", &c->planarity_threshold, kPositive);
  s.integer("max_points_per_node", &c->max_points_per_node, Range{3, kInf});
  s.integer("refit_every", &c->refit_every, Range{1, kInf});
  s.real("prune_radius_m", &c->prune_radius_m, kPositive);
  s.real("sigma_gate", &c->sigma_gate, kPositive);
  s.real("plane_radius_factor", &c->plane_radius_factor, kPositive);
  s.boolean("model_map_error", &c->model_map_error);
  s.boolean("map_error_plane_fit", &c->map_error_plane_fit);
  s.real("map_error_max_fraction", &c->map_error_max_fraction, Range{0.0, 1.0, false, true});
  s.real("map_error_correlation", &c->map_error_correlation, Range{0.0, 1.0});
  s.boolean("map_error_whole_state", &c->map_error_whole_state);
  s.boolean("map_error_epochs", &c->map_error_epochs);
  s.real("map_error_epoch_s", &c->map_error_epoch_s, kPositive);
  s.integer("map_error_max_epochs", &c->map_error_max_epochs, Range{1, 1000});
  if (s.checking() && c->map_error_epochs && c->map_error_whole_state) {
    s.fail("map_error_epochs", "map_error_epochs and map_error_whole_state exclude each other");
  }
  if (s.checking() && c->max_points_per_node < c->min_points_to_fit) {
    s.fail(s.has("max_points_per_node") ? "max_points_per_node" : "min_points_to_fit",
           "max_points_per_node must be >= min_points_to_fit (" +
               std::to_string(c->min_points_to_fit) + ")");
  }
}

template <class S>
void visitMapCloud(S& top, MapCloudConfig* c) {
  S s = top.child("map_cloud");
  s.boolean("enabled", &c->enabled);
  s.real("voxel_m", &c->voxel_m, kNonNegative);
  s.integer("max_points", &c->max_points, kNonNegative);
}

template <class S>
void visitRobustness(S& top, RobustnessConfig* c) {
  S s = top.child("robustness");
  s.duration("max_imu_gap_ms", &c->max_imu_gap_ns, kPositive, kMs);
  s.real("gap_velocity_std_m_s", &c->gap_velocity_std_m_s, kNonNegative);
}

template <class S>
void visitVision(S& top, VisionConfig* c) {
  S s = top.child("vision");
  s.boolean("enabled", &c->enabled);
  s.cameraList("cameras", &c->cameras, &c->camera_names);
  s.integer("patch_size", &c->point.patch_size, Range{2, 32});
  s.integer("pyramid_levels", &c->point.pyramid_levels, Range{1, 6});
  c->update.patch_size = c->point.patch_size;
  c->update.levels = c->point.pyramid_levels;
  s.integer("max_observations", &c->point.max_observations, Range{2, 1000});
  s.real("min_observation_translation_m", &c->point.min_translation_m, kNonNegative);
  s.real("min_observation_rotation_deg", &c->point.min_rotation_deg, kNonNegative);
  s.real("min_observation_view_angle_deg", &c->point.min_view_angle_deg, kNonNegative);
  s.integer("grid_cell_px", &c->grid_cell_px, Range{4, 1000});
  s.real("min_shi_tomasi", &c->min_shi_tomasi, kNonNegative);
  s.integer("max_visual_points", &c->max_visual_points, Range{1, kInf});
  s.integer("retire_after_rejections", &c->retire_after_rejections, kNonNegative);
  s.integer("max_tracks_per_frame", &c->max_tracks_per_frame, kNonNegative);
  s.integer("max_iterations", &c->update.esikf.max_iterations, Range{1, 100});
  s.real("rot_threshold_deg", &c->update.esikf.rot_threshold_deg, kPositive);
  s.real("pos_threshold_mm", &c->update.esikf.pos_threshold_mm, kPositive);
  s.real("outlier_mean_sq", &c->update.outlier_mean_sq, kPositive);
  s.real("patch_shift_sigma_px", &c->update.patch_shift_sigma_px, kNonNegative);
  s.real("patch_gain_sigma", &c->update.patch_gain_sigma, kNonNegative);
  s.real("max_warp_scale", &c->update.max_warp_scale, kNonNegative);
  s.boolean("estimate_exposure", &c->update.estimate_tau);
  s.template choice<VioUpdateConfig::IntraReferenceTau>(
      "intra_reference_tau", &c->update.intra_reference_tau,
      {{"stored", VioUpdateConfig::IntraReferenceTau::kStored},
       {"state", VioUpdateConfig::IntraReferenceTau::kState}});
  s.template choice<VioUpdateConfig::CrossReferenceTau>(
      "cross_reference_tau", &c->update.cross_reference_tau,
      {{"stored", VioUpdateConfig::CrossReferenceTau::kStored},
       {"state", VioUpdateConfig::CrossReferenceTau::kState}});
  s.template choice<VioUpdateConfig::Gauge>("exposure_gauge", &c->update.gauge,
                                            {{"fixed_camera", VioUpdateConfig::Gauge::kFixedCamera},
                                             {"first_frame", VioUpdateConfig::Gauge::kFirstFrame}});
  s.real("max_patch_intensity", &c->update.max_intensity, kPositive);
  s.boolean("exposure_scale", &c->update.exposure_scale.enabled);
  s.real("exposure_scale_prior_log_std", &c->update.exposure_scale.prior_log_std, kPositive);
  s.real("exposure_scale_gain_log_std", &c->update.exposure_scale.gain_log_std, kPositive);
  s.real("exposure_scale_random_walk", &c->update.exposure_scale.random_walk, kNonNegative);
  s.boolean("adaptive_covariance", &c->covariance.enabled);
  s.real("fixed_sigma", &c->covariance.fixed_sigma, kPositive);
  s.real("sigma_min", &c->covariance.sigma_min, kPositive);
  s.real("sigma_max", &c->covariance.sigma_max, kPositive);
  s.real("e_max", &c->covariance.e_max, Range{1.0, kInf, true, false});
  s.real("lambda", &c->covariance.lambda, Range{0.0, 1.0, true, false});
  s.boolean("cross_view", &c->migration.enabled);
  s.integer("migration_max_frame_gap", &c->migration.max_frame_gap, Range{1, 1000});
  s.real("cross_view_max_angle_deg", &c->migration.max_view_angle_deg, Range{0.0, 180.0});
  s.template choice<MigrationConfig::CrossViewRows>(
      "cross_view_rows", &c->migration.cross_view_rows,
      {{"unobserved", MigrationConfig::CrossViewRows::kUnobserved},
       {"on_migration", MigrationConfig::CrossViewRows::kOnMigration}});
  s.template choice<ReferenceSelectionConfig::Rule>(
      "reference_rule", &c->reference.rule,
      {{"closest_view", ReferenceSelectionConfig::Rule::kClosestView},
       {"eq4b", ReferenceSelectionConfig::Rule::kEq4b}});
  s.template choice<ReferenceSelectionConfig::CurrentCameraRule>(
      "reference_current_camera", &c->reference.current_camera_rule,
      {{"most_recent", ReferenceSelectionConfig::CurrentCameraRule::kMostRecent},
       {"min_error", ReferenceSelectionConfig::CurrentCameraRule::kMinPhotometricError}});
  s.integer("depth_cell_px", &c->depth_cell_px, Range{1, 1000});
  s.real("occlusion_tol_abs_m", &c->occlusion_tol_abs_m, kNonNegative);
  s.real("occlusion_tol_rel", &c->occlusion_tol_rel, kNonNegative);
  s.boolean("model_map_error", &c->model_map_error);
  if (s.checking() && !validMaxWarpScale(c->update.max_warp_scale)) {
    s.fail("max_warp_scale",
           "must be 0 (off) or > 1, is " + std::to_string(c->update.max_warp_scale));
  }
  if (s.checking() && c->covariance.sigma_max < c->covariance.sigma_min) {
    s.fail(s.has("sigma_max") ? "sigma_max" : "sigma_min", "sigma_max must be >= sigma_min");
  }
  S m = s.child("colored_map");
  m.boolean("enabled", &c->colored_map.enabled);
  m.real("voxel_m", &c->colored_map.voxel_m, kPositive);
  m.integer("max_points", &c->colored_map.max_points, kNonNegative);
}

/// Every section of the preset, in file order.
template <class S>
void visitConfig(S& top, EstimatorConfig* c) {
  visitPackets(top, &c->packets);
  visitImuInit(top, &c->imu_init);
  visitPropagation(top, &c->propagation);
  visitUndistort(top, &c->undistort);
  visitPreprocess(top, &c->preprocess);
  visitLidar(top, &c->lidar);
  visitMap(top, &c->map);
  visitMapCloud(top, &c->map_cloud);
  visitRobustness(top, &c->robustness);
  visitVision(top, &c->vision);
}

}  // namespace omnilivo::config_keys
