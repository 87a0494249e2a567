# montecarlo: two short scenarios, 25 seeds, LIO-only and full; NEES over time against its
# chi-square band in the report (nees.csv per run from the run's covariance.csv, truth aligned
# 6-DoF at the first estimated pose; results.md/json: the ANEES per time step over the seeds with
# the 95% band of chi2(3N)/N, validation/metrics/nees_series.h).
# Run: build/bin/omnilivo suite validation/suites/montecarlo.yaml -o out/montecarlo --jobs 1
# Gauges: `lio` / `full` run default.yaml, whose 1 mm / 1 mrad first-pose prior stays in the
# covariance while the alignment removes it from the error (that lowers their ANEES). The
# *_gauge0 variants declare the first pose the gauge (prior 1e-6): relative to it the filter is
# overconfident, because the map error is tracked in 1 s epochs (map_error_epoch_s) whose voxels
# all take the epoch's first scan's pose error while the young map's error changes scan by scan.
# The *_scan variants, in the same gauge, track one epoch per scan and model the simulated
# LiDAR's 1 cm range noise (default.yaml: 2 cm): near the dof, at a higher ATE on turning.
name: montecarlo
size: ci
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25]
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
  - name: lio_scan
    config: {vision: {enabled: false}, imu_init: {prior: {yaw_std_rad: 1.0e-6, pos_std_m: 1.0e-6}},
             lidar: {sigma_range_m: 0.01}, map: {map_error_epoch_s: 0.1}}
  - name: full_scan
    config: {vision: {enabled: true}, imu_init: {prior: {yaw_std_rad: 1.0e-6, pos_std_m: 1.0e-6}},
             lidar: {sigma_range_m: 0.01}, map: {map_error_epoch_s: 0.1}}
scenarios:
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.10
    max_failures: 2
  - scenario: ../../scenes/scenarios/turning.yaml
    ate_rmse_m: 0.10
    max_failures: 2
