# demo: the chain ci/demo.sh runs on the default scenario (turning, three cameras, CI size):
# simulate -> run (full estimator) -> evaluate -> report.
name: demo
size: ci
seeds: [1]
config: ../../estimator/config/default.yaml
variants:
  - name: full
    config: {vision: {enabled: true}}
scenarios:
  - scenario: ../../scenes/scenarios/turning.yaml
    ate_rmse_m: 0.10
    max_failures: 2
