# montecarlo: one short scenario, many seeds, LIO-only and full; NEES over time against its
# chi-square band in the report (nees.csv per run).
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
