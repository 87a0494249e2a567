# No LiDAR scan for 1 s from 4 s of the turning walk: the frames of that second have no points
# (vision on: `vision_only`, the cameras alone correct the IMU-propagated state; LIO only: no
# packets, IMU-only propagation), then the LiDAR update picks up again.
base: ../turning.yaml
name: fault_lidar_dropout
duration_ci_s: 8
faults:
  - {type: lidar_dropout, start_s: 4, duration_s: 1}
