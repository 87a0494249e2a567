# smoke: what CI gates on (ci/test.sh runs it after ctest). Every scenario at CI size (15 s),
# the full estimator and LIO-only, one seed. A run fails when its SE3-aligned ATE RMSE exceeds
# its bound or when more frames than allowed fail (too few plane matches, rejected update). Each
# ATE bound is about 4x (2.7-4.4x) the worst ATE measured over seeds 1-3 for that scenario and
# variant, and max_failures 2 is twice the most failed frames measured, so that a regression of a
# few times fails CI. The fault scenarios (scenes/scenarios/faults/: the turning walk, 8 s, with
# one kind of bad input each) run with the full estimator only; their counted skips are in each
# run's run.log.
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
    ate_rmse_m: 0.010
    max_failures: 2
  - scenario: ../../scenes/scenarios/illumination.yaml
    ate_rmse_m: 0.010
    ate_rmse_m_by_variant: {lio: 0.0075}
    max_failures: 2
  - scenario: ../../scenes/scenarios/corridor.yaml
    ate_rmse_m: 0.007
    ate_rmse_m_by_variant: {full: 0.005}
    max_failures: 2
  - scenario: ../../scenes/scenarios/handheld.yaml
    ate_rmse_m: 0.010
    ate_rmse_m_by_variant: {full: 0.0065}
    max_failures: 2
  # Bad input (README "Bad input"): the run must go through each and stay within its bound.
  - scenario: ../../scenes/scenarios/faults/camera_black.yaml
    variants: [full]
    ate_rmse_m: 0.010
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/camera_saturated.yaml
    variants: [full]
    ate_rmse_m: 0.010
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/lidar_dropout.yaml   # the gap's vision-only poses count
    variants: [full]
    ate_rmse_m: 0.020
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/imu_drop.yaml
    variants: [full]
    ate_rmse_m: 0.011
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/imu_jitter.yaml
    variants: [full]
    ate_rmse_m: 0.014
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/camera_time_offset.yaml
    variants: [full]
    ate_rmse_m: 0.010
    max_failures: 2
  - scenario: ../../scenes/scenarios/faults/corrupt_message.yaml
    variants: [full]
    ate_rmse_m: 0.010
    max_failures: 2
# The cameras must help where they should: on these two scenarios `full` is below LIO-only on
# every seed of 1-3, the worst seed of `full` below the best of `lio`. Gated: CI fails when not.
# Not gated: turning (full and lio within a few percent of each other) and illumination (lio
# lower).
relations:
  - {on: corridor, order: [full, lio], gate: true}
  - {on: handheld, order: [full, lio], gate: true}
