# corridor_320: the straight walks (scenes/scenarios/corridor*.yaml) where point-to-plane is weakest
# along the walking axis, LIO-only against the full estimator over ten seeds at CI size with
# 320x240 cameras (as the smoke suite; 640x480: validation/suites/corridor.yaml). `full <= lio` is
# gated on the means over the seeds.
# Run: build/bin/omnilivo suite validation/suites/corridor_320.yaml -o out/corridor_320
name: corridor_320
size: ci
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
simulate: {max_width: 320}
config: ../../estimator/config/default.yaml
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: full
    config: {vision: {enabled: true}}
scenarios:
  - scenario: ../../scenes/scenarios/corridor.yaml             # corridor scene
    ate_rmse_m: 0.05
    max_failures: 5
  - scenario: ../../scenes/scenarios/corridor_cupola.yaml
    ate_rmse_m: 0.05
    max_failures: 5
  - scenario: ../../scenes/scenarios/corridor_construction.yaml
    ate_rmse_m: 0.05
    max_failures: 5
relations:
  - {on: corridor, order: [full, lio], gate: true}
