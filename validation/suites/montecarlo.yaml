# montecarlo: one short scenario, many seeds, LIO-only and full; NEES over time against its
# chi-square band in the report (nees.csv per run from the run's covariance.csv, truth aligned
# by 4-DoF yaw + position at the first estimated pose; results.md/json: the ANEES per time step
# over the seeds with the 95% band of chi2(3N)/N, validation/metrics/nees_series.h).
# Run: build/bin/omnilivo suite validation/suites/montecarlo.yaml -o out/montecarlo
# Gauge caveat: the preset's first-pose prior (imu_init.prior pos_std_m, yaw_std_rad: 1 mm,
# 1 mrad) stays in the covariance (with map.map_error_epochs it is the first map epoch's anchor)
# while the 6-DoF alignment removes it from the error, which lowers the ANEES; the *_gauge0
# variants set it to 1e-6 and give the consistency relative to the first pose.
name: montecarlo
size: ci
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
config: ../../estimator/config/default.yaml
nees: true
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: full
    config: {vision: {enabled: true}}
  - name: lio_gauge0
    config: {vision: {enabled: false}, imu_init: {prior: {yaw_std_rad: 1.0e-6, pos_std_m: 1.0e-6}}}
  - name: full_gauge0
    config: {vision: {enabled: true}, imu_init: {prior: {yaw_std_rad: 1.0e-6, pos_std_m: 1.0e-6}}}
scenarios:
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.10
    max_failures: 2
