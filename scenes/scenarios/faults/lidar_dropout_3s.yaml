# No LiDAR scan for 3 s from 4 s of the turning walk: the frames of those seconds have no points;
# with vision on the cameras alone correct the propagated state (`vision_only`), then the LiDAR
# update picks up again.
base: ../turning.yaml
name: fault_lidar_dropout_3s
duration_ci_s: 10
faults:
  - {type: lidar_dropout, start_s: 4, duration_s: 3}
