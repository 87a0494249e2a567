#pragma once
// Estimator preset YAML -> omnilivo::EstimatorConfig (estimator/pipeline/estimator_config.h). Every
// key is optional (a missing key keeps the default, an empty file gives the defaults); unknown
// keys, wrong types, NaN/inf and out-of-range values are errors naming the file, the line, the key
// path and the value. Nothing throws. Presets: estimator/config/default.yaml, lio_*.yaml.
//
// Schema (durations in milliseconds or seconds as the key says; defaults in the struct):
//   packets:    trigger_source (auto | cameras | lidar_scan_end), sync_tolerance_ms,
//               min_images_per_trigger, max_point_to_trigger_ms, imu_boundary_reach_ms,
//               imu_gap_threshold_ms, max_stream_lag_ms (<= 0 disables)
//   imu_init:   window_s, min_samples, max_accel_norm_std, max_gyro_norm_std, max_gyro_mean,
//               nominal_gravity, max_gravity_deviation,
//               fallback (fail | assume_level | wait_for_static), wait_timeout_s,
//               assume_level_after_timeout,
//               prior: {tilt_gauge (initial_frame | gravity), roll_pitch_std_rad,
//                       yaw_std_rad, pos_std_m, vel_std_m_s, gyro_bias_std,
//                       accel_bias_std, gravity_std, tau_std, fallback_roll_pitch_std_rad}
//   propagation: max_step_ms, gap_threshold_ms, tau_random_walk, tau_random_walk_relative
//   undistort:  max_extrapolation_ms
//   preprocess: downsample_voxel_m, max_points, point_stride, min_range_m, max_range_m
//   lidar:      sigma_range_m, sigma_bearing_deg, max_iterations, rot_threshold_deg,
//               pos_threshold_mm, gate_with_pose_covariance, min_residuals,
//               reassociate_rot_deg, reassociate_pos_m
//   map:        voxel_size_m, max_levels, min_points_to_fit, planarity_threshold,
//               max_points_per_node, refit_every, prune_radius_m, sigma_gate,
//               plane_radius_factor, model_map_error, map_error_plane_fit,
//               map_error_max_fraction, map_error_correlation, map_error_whole_state,
//               map_error_epochs, map_error_epoch_s, map_error_max_epochs
//   map_cloud:  enabled, voxel_m, max_points
//   robustness: max_imu_gap_ms, gap_velocity_std_m_s
//   vision:     enabled, cameras (list of rig indices and/or camera names; default all),
//               patch_size, pyramid_levels, max_observations, min_observation_translation_m,
//               min_observation_rotation_deg, min_observation_view_angle_deg, grid_cell_px,
//               min_shi_tomasi, max_visual_points, retire_after_rejections, max_iterations,
//               rot_threshold_deg,
//               pos_threshold_mm, outlier_mean_sq, patch_shift_sigma_px, patch_gain_sigma,
//               estimate_exposure,
//               intra_reference_tau (stored | state), cross_reference_tau (stored | state),
//               exposure_gauge (fixed_camera | first_frame), exposure_scale (bool),
//               exposure_scale_prior_log_std, exposure_scale_gain_log_std,
//               exposure_scale_random_walk, max_patch_intensity, adaptive_covariance
//               (false: fixed_sigma), fixed_sigma, sigma_min, sigma_max, e_max, lambda,
//               cross_view (false: intra-camera references only), migration_max_frame_gap,
//               cross_view_max_angle_deg,
//               depth_cell_px, occlusion_tol_abs_m, occlusion_tol_rel, model_map_error,
//               colored_map: {enabled, voxel_m, max_points}
// Booleans are true / false.

#include <string>

#include "estimator/core/status.h"
#include "estimator/pipeline/estimator_config.h"

namespace omnilivo {

/// Reads a preset file on top of `base` (the built-in defaults unless given).
Result<EstimatorConfig> loadEstimatorConfig(const std::string& path,
                                            const EstimatorConfig& base = {});

/// Same, from YAML text; `source_name` stands for the file name in error messages.
Result<EstimatorConfig> parseEstimatorConfig(const std::string& yaml_text,
                                             const std::string& source_name,
                                             const EstimatorConfig& base = {});

/// The configuration as preset YAML with every key the reader knows (numbers in their shortest
/// exact form), so that reading it back gives the same configuration.
std::string estimatorConfigToYaml(const EstimatorConfig& config);

/// estimatorConfigToYaml to `path`; the error names the path.
Status writeEstimatorConfig(const std::string& path, const EstimatorConfig& config);

}  // namespace omnilivo
