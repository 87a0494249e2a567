# paper_plus_one: see docs/paper_departures.md (what each variant puts back or takes over, and the measured
# table). Run: build/bin/omnilivo suite validation/suites/paper_plus_one.yaml -o out/paper_plus_one --jobs 1
name: paper_plus_one
size: ci
seeds: [1, 2, 3]
config: ../../estimator/config/paper.yaml
nees: true
variants:
  - name: paper
  - name: p+exposure
    config: {vision: {cross_reference_tau: stored, exposure_scale: true}}
  - name: p+cvrows
    config: {vision: {cross_view_rows: unobserved}}
  - name: p+ref
    config: {vision: {reference_rule: closest_view, reference_current_camera: most_recent}}
  - name: p+hold
    config: {map: {model_map_error: true}, vision: {model_map_error: true}}
  - name: p+intensity
    config: {vision: {max_patch_intensity: 190}}
  - name: p+outlier
    config: {vision: {outlier_mean_sq: 100}}
  - name: p+warp
    config: {vision: {max_warp_scale: 1.4}}
  - name: p+voxel
    config: {map: {voxel_size_m: 0.5}, preprocess: {downsample_voxel_m: 0.3}}
  - name: p+nocap
    config: {vision: {max_tracks_per_frame: 0}}
scenarios:
  - {scenario: ../../scenes/scenarios/turning.yaml, max_failures: 10}
  - {scenario: ../../scenes/scenarios/illumination.yaml, max_failures: 10}
  - {scenario: ../../scenes/scenarios/corridor.yaml, max_failures: 10}
  - {scenario: ../../scenes/scenarios/handheld.yaml, max_failures: 10}
