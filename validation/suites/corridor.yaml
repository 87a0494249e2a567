# corridor: the straight walks (scenes/scenarios/corridor*.yaml) where point-to-plane is weakest
# along the walking axis, LIO-only against the full estimator over ten seeds at CI size with the
# scenarios' own 640x480 cameras. `full <= lio` is gated on the means over the seeds.
# Run: build/bin/omnilivo suite validation/suites/corridor.yaml -o out/corridor
# Smaller images, as the smoke suite's: validation/suites/corridor_320.yaml.
name: corridor
size: ci
seeds: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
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
