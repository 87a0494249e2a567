# turning: walking ~1 m/s round the cupola's fountain (circle of radius 4 m) with repeated fast
# yaw turns: every 2.5 s the rig turns by 90 deg in 1 s (cosine profile, peak 141 deg/s, signs
# +,-,-,+), so map points migrate between the left, front and right cameras.
# This file shows every key of the format (sim/scenario/scenario_yaml.h); the others leave
# defaults out.
name: turning
scene: ../cupola.xml          # relative to this file
seed: 101                     # per-sensor seeds derive from it (sensorSeed)
size: ci                      # ci | full; the runner may override
duration_ci_s: 15
duration_full_s: 90
trajectory:
  knot_dt_s: 0.05             # B-spline knot spacing; walk samples are taken at the knots
  walk:                       # or `waypoints: [[t_s, x, y, z, yaw_deg, pitch_deg, roll_deg], ...]`
    path: [[4.000, 0.000], [3.696, 1.531], [2.828, 2.828], [1.531, 3.696], [0.000, 4.000],
           [-1.531, 3.696], [-2.828, 2.828], [-3.696, 1.531], [-4.000, 0.000], [-3.696, -1.531],
           [-2.828, -2.828], [-1.531, -3.696], [0.000, -4.000], [1.531, -3.696], [2.828, -2.828],
           [3.696, -1.531]]
    closed: true
    corner_radius_m: 2.0
    height_m: 1.4
    speed_mps: 1.0
    ramp_s: 1.5
    static_start_s: 1.0
    end_turn_rate_dps: 90     # open paths only
    pitch_deg: 0.0
    turns: {angle_deg: 90, duration_s: 1.0, interval_s: 2.5}
    shake: {pos_m: 0.005, rot_deg: 0.3, bob_m: 0.01, step_hz: 1.8, freq_min_hz: 0.7,
            freq_max_hz: 3.5}
rig:
  layout: three_lrf           # three_lrf | four_cross | ring (with count: 1..6) | custom
  rate_hz: 10                 # common trigger rate of all cameras
  mount_radius_m: 0.06
  mount_height_m: 0.05
  camera:                     # defaults for every camera
    width: 640
    height: 480
    fov_deg: 90               # or fx (and optionally fy, cx, cy)
    exposure_us: 4000
    vignetting_beta: [-0.3, 0.05, 0.0]
    auto_exposure: false
    auto_exposure_target: 0.45
  cameras:                    # per-camera overrides in layout order (left, front, right)
    - {}
    - {}
    - {}
lidar:
  pattern: mid360             # mid360 | spinning
  rings: 4
  rate_hz: 10
  points_per_scan: 20000
  min_range_m: 0.1
  max_range_m: 40
  elevation_deg: [-7, 52]
  range_noise_m: 0.01
  T_b_l: {xyz: [0, 0, 0.12], ypr_deg: [0, 0, 0]}
imu:
  rate_hz: 200
  gyroscope_noise_density: 1.7e-4
  gyroscope_random_walk: 2.0e-5
  accelerometer_noise_density: 2.0e-3
  accelerometer_random_walk: 3.0e-3
  initial_gyro_bias: [0.002, -0.001, 0.0015]
  initial_accel_bias: [0.03, -0.02, 0.05]
  gravity: [0, 0, -9.81]
  noise_enabled: true
lighting: []                  # see illumination.yaml
