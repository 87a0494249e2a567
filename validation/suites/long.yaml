# long: the turning loop walked for 10 minutes (600 m round the cupola's fountain, 3 cameras
# 640x480), LIO only and full, for memory and frame time over a long run: the report plots the
# resident set and the maps' sizes over time and tabulates frame time and RSS per minute; the
# tables give each variant's peak RSS. The CI-size cut is long_ci.yaml (120 s). Bounds: about 4x
# the ATE of docs/results.md's 10-minute runs.
# Run: build/bin/omnilivo suite validation/suites/long.yaml -o out/long
name: long
size: full
seeds: [101]
config: ../../estimator/config/default.yaml
simulate: {duration_s: 600}
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: full
    config: {vision: {enabled: true}}
scenarios:
  - scenario: ../../scenes/scenarios/turning.yaml
    ate_rmse_m: 0.012
    ate_rmse_m_by_variant: {full: 0.008}
