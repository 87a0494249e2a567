cam0:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [300.0, 300.5, 320.0, 240.0]
  distortion_coeffs: [0.01, -0.002, 0.0003, 0.0]
  resolution: [640, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: 0.001
  T_cam_imu: [[0, -1, 0, 0.01], [0, 0, -1, 0.02], [1, 0, 0, 0.03], [0, 0, 0, 1]]
lidar:
  type: ouster
  topic: /os_cloud_node/points
  T_b_l: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.1, 0, 0, 0, 1]
  max_range_m: 120
imu:
  topic: /os_cloud_node/imu
  update_rate: 100
  accelerometer_noise_density: 2.0e-3
  accelerometer_random_walk: 3.0e-3
  gyroscope_noise_density: 1.7e-4
  gyroscope_random_walk: 2.0e-5
  accel_unit: g
