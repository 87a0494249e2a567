# Simulated Omni-LIVO rig: the paper's left / front / right cameras (Fig. 3), 90 deg horizontal FoV
# each, yawed +90, 0, -90 deg about the body z axis, around a MID360-like LiDAR at the origin.
# Schema: estimator/io/calibration_yaml.h.
#
# Frames: body B = IMU, x forward, y left, z up. Camera axes: x right, y down, z optical axis.
# T_b_c maps camera -> body (p_b = T_b_c * p_c), row-major. The front camera looks along +x_b:
# its z axis is +x_b, its x axis is -y_b, its y axis is -z_b. The left and right cameras are the
# front one rotated by +90 and -90 deg about z_b. Cameras sit 5 cm out along their optical axis
# and 5 cm above the LiDAR/IMU.
# 320x240 with fu = fv = 160 gives 2 atan(160 / 160) = 90 deg horizontal FoV (small for CI).

cameras:
  - name: cam_left
    topic: /cam_left/image_raw
    model: pinhole-radtan
    intrinsics: [160.0, 160.0, 160.0, 120.0]  # fu, fv, pu, pv
    distortion_coeffs: [0.0, 0.0, 0.0, 0.0]    # k1, k2, p1, p2
    resolution: [320, 240]
    T_b_c:
      - [1.0,  0.0, 0.0, 0.0]
      - [0.0,  0.0, 1.0, 0.05]
      - [0.0, -1.0, 0.0, 0.05]
      - [0.0,  0.0, 0.0, 1.0]
    vignetting_beta: [0.30, 0.05, 0.0]  # Eq. (6), r normalised by the half diagonal
    vignetting_norm: half_diagonal
    time_offset_s: 0.0

  - name: cam_front
    topic: /cam_front/image_raw
    model: pinhole-radtan
    intrinsics: [160.0, 160.0, 160.0, 120.0]
    distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
    resolution: [320, 240]
    T_b_c:
      - [ 0.0,  0.0, 1.0, 0.05]
      - [-1.0,  0.0, 0.0, 0.0]
      - [ 0.0, -1.0, 0.0, 0.05]
      - [ 0.0,  0.0, 0.0, 1.0]
    vignetting_beta: [0.20, 0.02, 0.0]
    vignetting_norm: half_diagonal
    time_offset_s: 0.0

  - name: cam_right
    topic: /cam_right/image_raw
    model: pinhole-radtan
    intrinsics: [160.0, 160.0, 160.0, 120.0]
    distortion_coeffs: [0.0, 0.0, 0.0, 0.0]
    resolution: [320, 240]
    T_b_c:
      - [-1.0,  0.0,  0.0,  0.0]
      - [ 0.0,  0.0, -1.0, -0.05]
      - [ 0.0, -1.0,  0.0,  0.05]
      - [ 0.0,  0.0,  0.0,  1.0]
    vignetting_beta: [0.25, 0.0, 0.01]
    vignetting_norm: half_diagonal
    time_offset_s: 0.0

lidar:
  type: livox_custom          # livox_ros_driver/CustomMsg, like a MID360
  topic: /livox/lidar
  T_b_l:                      # the IMU is inside the LiDAR: LiDAR frame = body frame
    - [1.0, 0.0, 0.0, 0.0]
    - [0.0, 1.0, 0.0, 0.0]
    - [0.0, 0.0, 1.0, 0.0]
    - [0.0, 0.0, 0.0, 1.0]
  min_range_m: 0.1
  max_range_m: 40.0
  time_offset_s: 0.0

imu:
  topic: /livox/imu
  update_rate: 200.0
  accelerometer_noise_density: 2.0e-3  # m/s^2/sqrt(Hz)
  accelerometer_random_walk: 3.0e-3    # m/s^3/sqrt(Hz)
  gyroscope_noise_density: 1.7e-4      # rad/s/sqrt(Hz)
  gyroscope_random_walk: 2.0e-5        # rad/s^2/sqrt(Hz)
  accel_unit: m/s^2                    # the simulator writes m/s^2 (a real MID360 reports g)
