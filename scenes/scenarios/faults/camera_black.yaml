# The front camera (index 1 of three_lrf: left, front, right) is black (all 0) for 2 s from 4 s
# of the turning walk. The vision update rejects those images (counted as `images rejected
# (vision)`) and keeps using the other two cameras.
base: ../turning.yaml
name: fault_camera_black
duration_ci_s: 8
faults:
  - {type: camera_black, camera: 1, start_s: 4, duration_s: 2}
