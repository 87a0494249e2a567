# montecarlo: one short scenario, many seeds, LIO-only and full; NEES over time against its
# chi-square band in the report (nees.csv per run from the run's covariance.csv, truth aligned
# by 4-DoF yaw + position at the first estimated pose; results.md/json: the ANEES per time step
# over the seeds with the 95% band of chi2(3N)/N, validation/nees_series.h).
# Run: build/bin/omnilivo suite validation/suites/montecarlo.yaml -o out/montecarlo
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
scenarios:
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.10
    max_failures: 2
