# smoke: what CI gates on (ci/test.sh runs it after ctest). Every scenario at CI size (15 s),
# the full estimator and LIO-only, one seed. Bounds are generous regression gates, not the
# paper's figures: a run fails when its SE3-aligned ATE RMSE exceeds the bound or when more
# frames than allowed fail (too few plane matches, rejected update).
# Run: build/bin/omnilivo suite validation/suites/smoke.yaml -o out/smoke
name: smoke
size: ci
seeds: [1]
simulate: {max_width: 320}   # 320x240 cameras keep the suite within minutes on 2 cores
config: ../../estimator/config/default.yaml
variants:
  - name: full
    config: {vision: {enabled: true}}
  - name: lio
    config: {vision: {enabled: false}}
scenarios:
  - scenario: ../../scenes/scenarios/turning.yaml
    ate_rmse_m: 0.10
    max_failures: 2
  - scenario: ../../scenes/scenarios/illumination.yaml
    ate_rmse_m: 0.10
    max_failures: 2
  - scenario: ../../scenes/scenarios/corridor.yaml
    ate_rmse_m: 0.30
    max_failures: 5
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.10
    max_failures: 2
