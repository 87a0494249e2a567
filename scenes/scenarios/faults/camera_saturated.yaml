# The right camera (index 2) is saturated (all 255) for 2 s from 4 s of the turning walk; its
# images are rejected by the vision update (counted) while the others carry on.
base: ../turning.yaml
name: fault_camera_saturated
duration_ci_s: 8
faults:
  - {type: camera_saturated, camera: 2, start_s: 4, duration_s: 2}
