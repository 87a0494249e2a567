# illumination_corridor: the illumination schedule (every light dims to a quarter and back on a
# 15-s cycle, the front camera's exposure steps 4 -> 8 -> 4 ms, the right camera auto-exposes)
# on a walk from room A through its doorway and along the corridor to x = 20 and back (no
# hand-held shake: the handheld route with the illumination rig).
name: illumination_corridor
scene: ../corridor.xml
seed: 213
duration_ci_s: 15
duration_full_s: 75
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[-0.5, 4.5], [1.7, 4.5], [1.7, 0], [20, 0]]
    closed: false
    corner_radius_m: 0.8
    height_m: 1.4
    speed_mps: 1.0
    end_turn_rate_dps: 90
    shake: {pos_m: 0.004, rot_deg: 0.3, bob_m: 0.01}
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
  - {light: light_corridor_west, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_corridor_east, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_room_a, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
  - {light: light_room_b, period_s: 15, keys: [[0, 1], [3, 1], [5, 0.25], [9, 0.25], [11, 1]]}
