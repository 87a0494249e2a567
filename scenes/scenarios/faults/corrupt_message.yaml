# Three extra messages whose payload is cut in half are written into the bag (LiDAR at 5 s, the
# front camera at 6 s, the IMU at 6.5 s); the bag reader skips them (`messages malformed
# (skipped)`) and the run goes on. (Written bags only: the in-memory stream has no such fault.)
base: ../turning.yaml
name: fault_corrupt_message
duration_ci_s: 8
faults:
  - {type: corrupt_message, topic: /livox/lidar, at_s: 5}
  - {type: corrupt_message, topic: /cam_front/image, at_s: 6}
  - {type: corrupt_message, topic: /livox/imu, at_s: 6.5}
