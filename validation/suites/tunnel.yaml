# tunnel: the straight tunnel (scenes/scenarios/tunnel.yaml) where point-to-plane registration is
# degenerate along the walking axis: LIO-only follows the IMU there and drifts, the cameras on the
# textured walls bound it. Three seeds at CI size; `full <= lio` is gated. Bounds: about 4x the
# worst of seeds 1-3 per variant (docs/results.md); no frame failed in those runs.
# Run: build/bin/omnilivo suite validation/suites/tunnel.yaml -o out/tunnel
name: tunnel
size: ci
seeds: [1, 2, 3]
config: ../../estimator/config/default.yaml
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: full
    config: {vision: {enabled: true}}
scenarios:
  - scenario: ../../scenes/scenarios/tunnel.yaml
    ate_rmse_m: 4.5
    ate_rmse_m_by_variant: {full: 0.40}
    max_failures: 2
relations:
  - {on: tunnel, order: [full, lio], gate: true}
