# The Omni-LIVO paper as written (../shared/paper/omni-livo.tex; docs/paper_departures.md):
# default.yaml with every rule and parameter the paper states put back to the paper's, vision on.
# A key the paper does not state keeps default.yaml's value and says so ("paper: -"). For the
# simulated rigs (scenes/scenarios/*.yaml), like default.yaml. Schema and defaults:
# estimator/io/estimator_config_yaml.h. The ablation suite runs it as the variant `paper`
# (validation/suites/ablation.yaml repeats the keys below that differ from default.yaml).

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
  downsample_voxel_m: 0.5       # Sec. IV-C: "surface filtering threshold 0.5 m" (default: 0.3)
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
  voxel_size_m: 1.0             # Sec. IV-C: "LiDAR voxel size 1.0 m" (default: 0.5)
  max_levels: 3
  planarity_threshold: 0.0025
  prune_radius_m: 100.0
  sigma_gate: 3.0
  # The map's own error in the LiDAR update (lidar/update/map_error.h): the pose covariance does not
  # drop below the error of the map it is registered to (voxel anchors + plane fits).
  model_map_error: false        # Sec. III-D: plain point-to-plane ESIKF (Eq. 16), no map error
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
  enabled: true                 # Sec. III: the sequential LiDAR then multi-camera update
  # cameras: [0, 1, 2]          # rig indices and/or names; default: every camera of the rig
  patch_size: 8                 # paper: - (P of Sec. IV-C's complexity is not given)
  pyramid_levels: 3             # paper: - (L likewise)
  grid_cell_px: 40              # Sec. III-F: "partitioning images into regular grids" (size: -)
  min_shi_tomasi: 5.0           # Sec. III-F: highest Shi-Tomasi response per cell (floor: -)
  max_tracks_per_frame: 150     # Sec. IV-C: "maximum 150 visual points per frame"
  max_iterations: 10            # Alg. 1: l_max = 10
  rot_threshold_deg: 0.001      # Alg. 1 stop: |d R| < 0.001 deg ...
  pos_threshold_mm: 0.01        # ... and |d t| < 0.01 mm
  outlier_mean_sq: 1e9          # paper: no outlier gate stated (Sec. III-C: "stricter
                                # photometric thresholds", no value): off (1e9)
  max_warp_scale: 0             # paper: no warp-scale gate (Eq. 8's homography for every patch)
  retire_after_rejections: 0    # paper: no rule for points the update keeps rejecting
  model_map_error: false        # Sec. III-E: the sequential ESIKF updates P in both steps
                                # (Alg. 1 last line: P = (I - K H) P^-), no map-error hold-out
  patch_shift_sigma_px: 0.0     # Alg. 1: R = sigma~ I (independent rows)
  estimate_exposure: true       # Sec. III-E: tau_c of every camera jointly optimised
  exposure_gauge: first_frame   # paper: - (tau of the first frame's references is 1)
  intra_reference_tau: stored   # Eq. (9): tau_ref, the reference's stored tau (Eq. 18's tau^(k))
  cross_reference_tau: state    # Eq. (10, 10b): tau_i of the state, d r / d tau_i = I_i
  exposure_scale: false         # Sec. III-C: no relative exposure factor estimation
  max_patch_intensity: 1e9      # paper: no clipped-sample gate (1e9: off)
  adaptive_covariance: true     # Eq. (19-20) with sigma_min 100, sigma_max 1000, e_max 100,
  sigma_min: 100                # lambda 0.3 (Sec. III-E)
  sigma_max: 1000
  e_max: 100
  lambda: 0.3
  cross_view: true              # Eq. (4, 10)
  cross_view_rows: on_migration # Eq. (4): Cross-View rows when M(p, i -> j) = 1
  migration_max_frame_gap: 1    # Eq. (4) temporal_migrated: "across successive frames"
  reference_rule: eq4b          # Eq. (4b): on migration the reference is switched, else kept
  reference_current_camera: min_error  # Eq. (4b): the current camera's observations first, by
                                # Eq. (4b)'s error among them
  colored_map: {enabled: true, voxel_m: 0.1, max_points: 2000000}
