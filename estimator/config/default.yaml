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
  prior: {tilt_gauge: initial_frame}  # the tilt error in g_w (imu_init.h, TiltGauge); or gravity

propagation:
  max_step_ms: 10
  tau_random_walk: 0.6          # per camera inverse exposure, 1/sqrt(s): steps, auto-exposure,
  tau_random_walk_relative: true  # ... of log tau (the lights and exposures change by factors)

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
  rot_threshold_deg: 0.01         # ESIKF stop: |d theta| < 0.01 deg and |d p| < 0.1 mm
  pos_threshold_mm: 0.1           # (10x the VIO's: tighter costs iterations, same result)
  gate_with_pose_covariance: true
  min_residuals: 20
  reassociate_rot_deg: 0.05      # ESIKF iterations >= 2 search the whole scan again after this
  reassociate_pos_m: 0.005       # move, else only the points whose match can change (0, 0: always)

map:
  voxel_size_m: 0.5
  max_levels: 3
  planarity_threshold: 0.0025
  prune_radius_m: 100.0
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

map_cloud:                      # map.pcd / map.ply
  enabled: true
  voxel_m: 0.1
  max_points: 2000000

robustness:
  max_imu_gap_ms: 50            # longer IMU holes skip the frame (counted)

vision:                         # Alg. 1 lines 3-16 (pipeline/vio_module.h)
  enabled: true                 # with the calibration's cameras (none: LIO); `--vision off`: LIO
  # cameras: [0, 1, 2]          # rig indices and/or names; default: every camera of the rig
  patch_size: 8                 # pixels per side, every pyramid level
  pyramid_levels: 3             # stored per observation; the update runs coarse-to-fine over them
  max_observations: 10          # per visual point (their patches are most of a long run's memory)
  max_visual_points: 6000       # visual map budget (~300 MB of patches at 640x480): when full,
                                # the least recently tracked points go
  retire_after_rejections: 5    # a point the update rejects this many frames in a row goes
  grid_cell_px: 40              # new-point grid; one tracked point per cell and camera
  min_shi_tomasi: 5.0
  max_iterations: 10            # Alg. 1: l_max
  rot_threshold_deg: 0.001      # Alg. 1 stop: |d theta| < 0.001 deg ...
  pos_threshold_mm: 0.01        # ... and |d t| < 0.01 mm
  outlier_mean_sq: 100          # gain-compensated patch mean sq. error above: dropped (10 RMS)
  max_warp_scale: 1.4           # a patch the reference warp stretches/shrinks more: dropped
                                # (walls seen at grazing angles by another camera; 0: off)
  model_map_error: true         # the LiDAR update's map error is kept through this update
  patch_shift_sigma_px: 0.0     # > 0: each patch's rows share a shift error of this std
                                # (R = sigma I + s^2 G G^T; more consistent, higher ATE)
  estimate_exposure: true       # tau_c in the state (exposure_gauge: how the scale is fixed)
  # The paper's exposure model (vio_update.h, exposure_scale.h): every tau estimated, the scale
  # fixed by the first frame's references, Eq. (9)'s tau_ref the stored one, clipped samples
  # give no rows: far smaller tau ratio errors under changing light than the gauge camera pinned
  # and tau_ref from the state, and a lower ATE (CI ablation; figures: docs/results.md).
  exposure_gauge: first_frame
  intra_reference_tau: stored
  cross_reference_tau: stored
  exposure_scale: true
  max_patch_intensity: 190
  adaptive_covariance: true     # Eq. (19-20); false: fixed_sigma
  sigma_min: 100
  sigma_max: 1000
  e_max: 100
  lambda: 0.3
  cross_view: true              # Eq. (4, 10); false: intra-camera references only
  cross_view_rows: unobserved   # Cross-View rows for every point the current camera has not
                                # observed (on_migration: only when Eq. 4's M fires, the paper)
  reference_rule: closest_view  # the current camera's closest view is the reference (eq4b: Eq.
                                # 4b's choice kept, the paper; track_selection.h)
  reference_current_camera: most_recent  # Eq. (4b)'s pick among the current camera's (min_error)
  max_tracks_per_frame: 0       # tracked points per frame (0: no cap; the paper: 150)
  colored_map: {enabled: true, voxel_m: 0.1, max_points: 2000000}
