# tunnel: walking a straight tunnel of constant cross-section (scenes/tunnel.xml: four planes, the
# ends beyond the LiDAR's range): point-to-plane registration is degenerate along the axis x (LIO
# only follows the IMU there), the textured walls let the cameras observe it.
name: tunnel
scene: ../tunnel.xml
seed: 404
duration_ci_s: 15
duration_full_s: 60
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[0, 0], [35, 0]]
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
