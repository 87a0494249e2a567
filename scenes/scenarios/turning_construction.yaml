# turning_construction: the turning motion (repeated fast 90-deg yaw turns in 1 s every 2.5 s,
# signs +,-,-,+, peak 141 deg/s) on the construction site's loop road round the container yard
# (the illumination loop, |x| = 16 or |y| = 12), so map points migrate between the cameras
# outdoors: ground plane, container walls, the building frame and the fence.
name: turning_construction
scene: ../construction.xml
seed: 111
duration_ci_s: 15
duration_full_s: 90
trajectory:
  knot_dt_s: 0.05
  walk:
    path: [[-16, -12], [16, -12], [16, 12], [-16, 12]]
    closed: true
    corner_radius_m: 3.0
    height_m: 1.4
    speed_mps: 1.0
    ramp_s: 1.5
    turns: {angle_deg: 90, duration_s: 1.0, interval_s: 2.5}
    shake: {pos_m: 0.005, rot_deg: 0.3, bob_m: 0.01}
rig:
  layout: three_lrf
  camera: {width: 640, height: 480, fov_deg: 90, exposure_us: 4000,
           vignetting_beta: [-0.3, 0.05, 0.0]}
lidar: {pattern: mid360, T_b_l: {xyz: [0, 0, 0.12]}}
imu:
  initial_gyro_bias: [0.002, -0.001, 0.0015]
  initial_accel_bias: [0.03, -0.02, 0.05]
