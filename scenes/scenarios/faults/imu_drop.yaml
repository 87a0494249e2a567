# 5 % of the IMU samples are missing (independently, seeded): the estimator integrates across
# the longer intervals and counts them (`imu intervals > 1.5 periods`).
base: ../turning.yaml
name: fault_imu_drop
duration_ci_s: 8
faults:
  - {type: imu_drop, fraction: 0.05}
