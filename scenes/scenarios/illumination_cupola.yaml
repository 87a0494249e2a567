# illumination_cupola: the illumination schedule (every light dims to a quarter and back on a
# 15-s cycle, the front camera's exposure steps 4 -> 8 -> 4 ms, the right camera auto-exposes)
# walking round the cupola's fountain (circle of radius 4 m) with gentle 45-deg look-arounds.
name: illumination_cupola
scene: ../cupola.xml
seed: 212
duration_ci_s: 15
duration_full_s: 75
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[4.000, 0.000], [3.696, 1.531], [2.828, 2.828], [1.531, 3.696], [0.000, 4.000],
           [-1.531, 3.696], [-2.828, 2.828], [-3.696, 1.531], [-4.000, 0.000], [-3.696, -1.531],
           [-2.828, -2.828], [-1.531, -3.696], [0.000, -4.000], [1.531, -3.696], [2.828, -2.828],
           [3.696, -1.531]]
    closed: true
    corner_radius_m: 2.0
    height_m: 1.4
    speed_mps: 1.0
    turns: {angle_deg: 45, duration_s: 1.5, interval_s: 5.0}
    shake: {pos_m: 0.005, rot_deg: 0.3, bob_m: 0.01}
rig:
  layout: three_lrf
  camera: {width: 640, height: 480, fov_deg: 90, exposure_us: 4000,
           vignetting_beta: [-0.3, 0.05, 0.0]}
  cameras:
    - {}
    - {exposure_us_schedule: {step: true, period_s: 15,
                              keys: [[0, 4000], [5, 8000], [10, 4000]]}}
    - {auto_exposure: true}
lidar: {pattern: mid360, T_b_l: {xyz: [0, 0, 0.12]}}
imu:
  initial_gyro_bias: [-0.0015, 0.002, 0.001]
  initial_accel_bias: [-0.04, 0.03, 0.02]
lighting:
  - {light: light_main, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_ring_1, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_ring_2, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_ring_3, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_ring_4, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_stage, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
