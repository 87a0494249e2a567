# corridor_construction: corridor-like walking on the construction site: up and down the 18.5-m
# straight aisle between the two rows of containers (y = 0, x in [-8.5, 10]; container walls
# 2.8 m to either side, some stacked two high), turning round on the spot at each end.
name: corridor_construction
scene: ../construction.xml
seed: 313
duration_ci_s: 15
duration_full_s: 90
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[-8.5, 0], [10, 0]]
    closed: false
    height_m: 1.4
    speed_mps: 1.0
    end_turn_rate_dps: 90
    shake: {pos_m: 0.004, rot_deg: 0.3, bob_m: 0.01}
rig:
  layout: three_lrf
  camera: {width: 640, height: 480, fov_deg: 90, exposure_us: 4000,
           vignetting_beta: [-0.3, 0.05, 0.0]}
lidar: {pattern: mid360, T_b_l: {xyz: [0, 0, 0.12]}}
imu:
  initial_gyro_bias: [0.001, 0.0015, -0.002]
  initial_accel_bias: [0.02, 0.04, -0.03]
