# The left camera's (index 0) images are stamped 5 ms after their true exposure time, outside
# the 2 ms trigger window: they form no trigger with the other two and are counted as
# unmatched; every packet lacks camera 0 (`packets missing camera 0`).
base: ../turning.yaml
name: fault_camera_time_offset
duration_ci_s: 8
faults:
  - {type: camera_time_offset, camera: 0, offset_ms: 5}
