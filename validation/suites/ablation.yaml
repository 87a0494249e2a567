# ablation: the paper's variants on every scenario at full size (60-90 s), three seeds. Shaped
# like the paper's ATE table (rows scenario, columns variant). Takes hours on 2 cores.
# The relations the paper reports (full <= w/o cvtm on turning, full <= w/o ac on illumination,
# ATE falling from 1 to 2 to 3 cameras, vision helping on corridor) are read off results.md.
# Run: build/bin/omnilivo suite validation/suites/ablation.yaml -o out/ablation
name: ablation
size: full
seeds: [1, 2, 3]
config: ../../estimator/config/default.yaml
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: 1-cam
    config: {vision: {enabled: true, cameras: [cam_front]}}
  - name: 2-cam
    config: {vision: {enabled: true, cameras: [cam_left, cam_front]}}
  - name: w/o ac
    config: {vision: {enabled: true, adaptive_covariance: false}}
  - name: w/o cvtm
    config: {vision: {enabled: true, cross_view: false}}
  - name: full
    config: {vision: {enabled: true}}
scenarios:
  - scenario: ../../scenes/scenarios/turning.yaml
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/illumination.yaml
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/corridor.yaml
    ate_rmse_m: 0.50
    max_failures: 20
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.20
    max_failures: 10
