# IMU stamps jittered by N(0, 1 ms) (clamped to +-2.25 ms, so they stay ordered at 200 Hz); the
# measured values are those of the true time. Counted as irregular intervals, not skipped.
base: ../turning.yaml
name: fault_imu_jitter
duration_ci_s: 8
faults:
  - {type: imu_jitter, std_ms: 1.0}
