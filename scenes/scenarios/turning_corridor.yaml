# turning_corridor: the turning motion (repeated fast 90-deg yaw turns in 1 s every 2.5 s, signs
# +,-,-,+) walking the corridor scene from its west end (doorways of rooms A and B) along the
# 33-m straight stretch and back: the side walls sweep across all three cameras at every turn.
name: turning_corridor
scene: ../corridor.xml
seed: 112
duration_ci_s: 15
duration_full_s: 90
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[0, 0], [38, 0]]
    closed: false
    height_m: 1.4
    speed_mps: 1.0
    ramp_s: 1.5
    end_turn_rate_dps: 90
    turns: {angle_deg: 90, duration_s: 1.0, interval_s: 2.5}
    shake: {pos_m: 0.004, rot_deg: 0.3, bob_m: 0.01}
rig:
  layout: three_lrf
  camera: {width: 640, height: 480, fov_deg: 90, exposure_us: 4000,
           vignetting_beta: [-0.3, 0.05, 0.0]}
lidar: {pattern: mid360, T_b_l: {xyz: [0, 0, 0.12]}}
imu:
  initial_gyro_bias: [0.001, 0.0015, -0.002]
  initial_accel_bias: [0.02, 0.04, -0.03]
