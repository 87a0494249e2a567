# Estimator preset for the simulated rigs (scenes/scenarios/*.yaml: MID360-like LiDAR with about
# 20k points per 10 Hz scan, 200 Hz IMU, 1 s static start). Schema and defaults:
# estimator/io/estimator_config_yaml.h; every key is optional. The IMU noise densities and the
# extrinsics come from the rig calibration (--calib), not from here.

packets:
  trigger_source: auto          # auto | cameras | lidar_scan_end (vision off: always scan ends)
  max_point_to_trigger_ms: 200  # Eq. (2) window
  imu_boundary_reach_ms: 100

imu_init:
  window_s: 0.5                 # the simulated rigs stand still for the first second
  min_samples: 50
  max_accel_norm_std: 0.15      # m/s^2
  max_gyro_norm_std: 0.03       # rad/s
  fallback: wait_for_static     # fail | assume_level | wait_for_static
  wait_timeout_s: 10.0
  assume_level_after_timeout: false

propagation:
  max_step_ms: 10

undistort:
  max_extrapolation_ms: 100

preprocess:
  downsample_voxel_m: 0.3       # one point per 0.3 m cell of the undistorted scan
  max_points: 4000
  min_range_m: 0.5
  max_range_m: 100.0

lidar:
  sigma_range_m: 0.02
  sigma_bearing_deg: 0.1
  max_iterations: 5
  gate_with_pose_covariance: true
  min_residuals: 20

map:
  voxel_size_m: 0.5
  max_levels: 3
  planarity_threshold: 0.0025
  prune_radius_m: 100.0
  sigma_gate: 3.0

map_cloud:                      # map.pcd / map.ply
  enabled: true
  voxel_m: 0.1
  max_points: 2000000

robustness:
  max_imu_gap_ms: 50            # longer IMU holes skip the frame (counted)

vision:                         # Alg. 1 lines 3-16 (estimator/vio_module.h); livo_sim.yaml turns it on
  enabled: false                # LIO only here; `omnilivo run --vision on` overrides
  # cameras: [0, 1, 2]          # rig indices and/or names; default: every camera of the rig
  patch_size: 8                 # pixels per side, every pyramid level
  pyramid_levels: 3             # stored per observation; the update runs coarse-to-fine over them
  grid_cell_px: 40              # new-point grid; one tracked point per cell and camera
  min_shi_tomasi: 5.0
  max_iterations: 10            # Alg. 1: l_max
  rot_threshold_deg: 0.001      # Alg. 1 stop: |d theta| < 0.001 deg ...
  pos_threshold_mm: 0.01        # ... and |d t| < 0.01 mm
  outlier_mean_sq: 100          # gain-compensated patch mean squared error above: dropped
  estimate_exposure: true       # tau_c in the state (the first camera in use fixes the gauge)
  adaptive_covariance: true     # Eq. (19-20); false: fixed_sigma
  sigma_min: 100
  sigma_max: 1000
  e_max: 100
  lambda: 0.3
  cross_view: true              # Eq. (4, 10); false: intra-camera references only
  colored_map: {enabled: true, voxel_m: 0.1, max_points: 2000000}
