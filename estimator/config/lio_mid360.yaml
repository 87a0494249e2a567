# Estimator preset, LiDAR-inertial only, for a Livox MID360 with its built-in IMU (FAST-LIVO2 /
# Omni-LIVO style bags: livox_ros_driver/CustomMsg at 10 Hz, about 20k points per scan, IMU at
# 200 Hz in g: set `accel_unit: g` in the rig calibration). Schema: estimator_config_yaml.h.

packets:
  trigger_source: lidar_scan_end
  max_point_to_trigger_ms: 200
  imu_boundary_reach_ms: 100

imu_init:
  window_s: 1.0
  min_samples: 100
  max_accel_norm_std: 0.2       # handheld starts are seldom perfectly still
  max_gyro_norm_std: 0.05
  fallback: wait_for_static
  wait_timeout_s: 20.0
  assume_level_after_timeout: true
  prior: {tilt_gauge: initial_frame}  # the tilt error in g_w (imu_init.h, TiltGauge)

propagation:
  max_step_ms: 10

undistort:
  max_extrapolation_ms: 100

preprocess:
  downsample_voxel_m: 0.5       # FAST-LIVO2's filter_size_surf for the MID360
  max_points: 4000
  min_range_m: 0.5              # the MID360's own body and the operator
  max_range_m: 100.0

lidar:
  sigma_range_m: 0.02           # MID360: 2 cm (1 sigma) at 10 m
  sigma_bearing_deg: 0.15
  max_iterations: 5
  rot_threshold_deg: 0.01         # ESIKF stop: |d theta| < 0.01 deg and |d p| < 0.1 mm
  pos_threshold_mm: 0.1           # (10x the VIO's: tighter costs iterations, same result)
  gate_with_pose_covariance: true
  min_residuals: 30
  reassociate_rot_deg: 0.05      # ESIKF iterations >= 2 search the whole scan again after this
  reassociate_pos_m: 0.005       # move, else only the points whose match can change (0, 0: always)

map:
  voxel_size_m: 0.5
  max_levels: 3
  min_points_to_fit: 5
  planarity_threshold: 0.01     # indoor/outdoor mixed scenes: looser than the simulator's
  max_points_per_node: 50
  prune_radius_m: 150.0
  sigma_gate: 3.0
  # The map's own error in the LiDAR update (lidar/update/map_error.h): the pose covariance does not
  # drop below the error of the map it is registered to (voxel anchors + plane fits).
  model_map_error: true
  map_error_plane_fit: true
  map_error_max_fraction: 0.9
  # How the prior's error shares the map's (lidar/update/map_error_update.h, Schmidt update): the
  # pose rows with correlation map_error_correlation (1: the hold-out); map_error_whole_state: the
  # velocity and biases too, through their correlation with the pose; map_error_epochs: tracked
  # (lidar/update/map_epochs.h), Cov(state, anchor) kept per map epoch of map_error_epoch_s, at most
  # map_error_max_epochs. Pose rows only: with the whole state the box room is far less consistent;
  # tracked epochs: the plain hold-out drifts on long runs (figures: docs/results.md).
  map_error_correlation: 1.0
  map_error_whole_state: false
  map_error_epochs: true
  map_error_epoch_s: 1.0
  map_error_max_epochs: 32

map_cloud:
  enabled: true
  voxel_m: 0.1
  max_points: 5000000

robustness:
  max_imu_gap_ms: 50
  gap_velocity_std_m_s: 1.0

vision:
  enabled: false
