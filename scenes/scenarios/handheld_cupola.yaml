# handheld_cupola: shaky hand-held walking (1.2 cm / 2 deg shake, 1.5 cm gait bob) with the
# four_cross camera layout in the cupola: from the east vestibule through its doorway into the
# hall, a quarter round the fountain (r ~ 4.5 m), out through the north doorway into the north
# vestibule, and back.
name: handheld_cupola
scene: ../cupola.xml
seed: 415
duration_ci_s: 15
duration_full_s: 80
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[12.5, 0], [4.5, 0], [3.2, 3.2], [0, 4.5], [0, 12.5]]
    closed: false
    corner_radius_m: 0.8
    height_m: 1.35
    speed_mps: 0.8
    ramp_s: 1.0
    end_turn_rate_dps: 80
    shake: {pos_m: 0.012, rot_deg: 2.0, bob_m: 0.015, step_hz: 1.8, freq_max_hz: 3.0}
rig:
  layout: four_cross
  camera: {width: 640, height: 480, fov_deg: 90, exposure_us: 5000,
           vignetting_beta: [-0.3, 0.05, 0.0]}
lidar: {pattern: mid360, T_b_l: {xyz: [0, 0, 0.12]}}
imu:
  initial_gyro_bias: [0.0025, -0.002, 0.001]
  initial_accel_bias: [0.05, 0.02, -0.04]
