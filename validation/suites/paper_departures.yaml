# paper_departures: see docs/paper_departures.md (what each variant puts back or takes over, and the measured
# table). Run: build/bin/omnilivo suite validation/suites/paper_departures.yaml -o out/paper_departures --jobs 1
name: paper_departures
size: ci
seeds: [1, 2, 3]
config: ../../estimator/config/default.yaml
nees: true
variants:
  - name: lio
    config: {vision: {enabled: false}}
  - name: full
    config: {vision: {enabled: true}}
  - name: paper
    config:
      preprocess: {downsample_voxel_m: 0.5}
      map: {voxel_size_m: 1.0, model_map_error: false}
      vision: {enabled: true, max_tracks_per_frame: 150, outlier_mean_sq: 1e9, max_warp_scale: 0,
               model_map_error: false, cross_reference_tau: state, exposure_scale: false,
               max_patch_intensity: 1e9, cross_view_rows: on_migration, migration_max_frame_gap: 1,
               reference_rule: eq4b, reference_current_camera: min_error}
  - name: d-exposure
    config: {vision: {enabled: true, cross_reference_tau: state, exposure_scale: false}}
  - name: d-cvrows
    config: {vision: {enabled: true, cross_view_rows: on_migration}}
  - name: d-ref
    config: {vision: {enabled: true, reference_rule: eq4b, reference_current_camera: min_error}}
  - name: d-vio-hold
    config: {vision: {enabled: true, model_map_error: false}}
  - name: d-map-error
    config: {map: {model_map_error: false}, vision: {enabled: true, model_map_error: false}}
  - name: d-intensity
    config: {vision: {enabled: true, max_patch_intensity: 1e9}}
  - name: d-outlier
    config: {vision: {enabled: true, outlier_mean_sq: 1e9}}
  - name: d-warp
    config: {vision: {enabled: true, max_warp_scale: 0}}
  - name: d-voxel
    config: {map: {voxel_size_m: 1.0}, preprocess: {downsample_voxel_m: 0.5}, vision: {enabled: true}}
  - name: d-cap
    config: {vision: {enabled: true, max_tracks_per_frame: 150}}
scenarios:
  - scenario: ../../scenes/scenarios/turning.yaml
  - scenario: ../../scenes/scenarios/illumination.yaml
  - scenario: ../../scenes/scenarios/corridor.yaml
  - scenario: ../../scenes/scenarios/handheld.yaml
