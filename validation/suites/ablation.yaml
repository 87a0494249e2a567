# ablation: the paper's variants (and `paper`: the paper's rules and parameters, as
# estimator/config/paper.yaml) on every scenario at full size (60-90 s), three seeds, each
# motion (turning, illumination, corridor, handheld) in every scene (construction, corridor,
# cupola). Shaped like the paper's ATE table (rows scenario / scene, columns variant). Takes
# hours on 2 cores.
# The relations the paper reports (full <= w/o cvtm on turning, full <= w/o ac on illumination,
# ATE falling from 1 to 2 to 3 cameras, vision helping on corridor) are checked at the end
# (`relations`) and reported in results.md.
# Run: build/bin/omnilivo suite validation/suites/ablation.yaml -o out/ablation
# Seeds in several invocations (--seeds 1, then --seeds 2 3, same -o and cache), then one table:
#      build/bin/omnilivo suite validation/suites/ablation.yaml -o out/ablation --evaluate-only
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
  # The paper as written: the keys estimator/config/paper.yaml sets apart from default.yaml (the
  # departures and their effect: docs/paper_departures.md).
  - name: paper
    config:
      preprocess: {downsample_voxel_m: 0.5}
      map: {voxel_size_m: 1.0, model_map_error: false}
      vision: {enabled: true, max_tracks_per_frame: 150, outlier_mean_sq: 1e9, max_warp_scale: 0,
               model_map_error: false, cross_reference_tau: state, exposure_scale: false,
               max_patch_intensity: 1e9, cross_view_rows: on_migration,
               migration_max_frame_gap: 1, reference_rule: eq4b,
               reference_current_camera: min_error, retire_after_rejections: 0}
scenarios:
  # turning: fast yaw turns (cross-camera migration)
  - scenario: ../../scenes/scenarios/turning.yaml              # cupola
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/turning_construction.yaml
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/turning_corridor.yaml
    ate_rmse_m: 0.50
    max_failures: 20
  # illumination: dimming lights, exposure steps, auto-exposure
  - scenario: ../../scenes/scenarios/illumination.yaml         # construction
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/illumination_corridor.yaml
    ate_rmse_m: 0.50
    max_failures: 20
  - scenario: ../../scenes/scenarios/illumination_cupola.yaml
    ate_rmse_m: 0.20
    max_failures: 10
  # corridor: a straight stretch walked up and down
  - scenario: ../../scenes/scenarios/corridor_construction.yaml
    ate_rmse_m: 0.50
    max_failures: 20
  - scenario: ../../scenes/scenarios/corridor.yaml             # corridor
    ate_rmse_m: 0.50
    max_failures: 20
  - scenario: ../../scenes/scenarios/corridor_cupola.yaml
    ate_rmse_m: 0.50
    max_failures: 20
  # handheld: shake and gait bob, four_cross rig
  - scenario: ../../scenes/scenarios/handheld_construction.yaml
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/handheld.yaml             # corridor
    ate_rmse_m: 0.20
    max_failures: 10
  - scenario: ../../scenes/scenarios/handheld_cupola.yaml
    ate_rmse_m: 0.20
    max_failures: 10
# The paper's expected relations, checked on the ATE table (mean over seeds) and reported in
# results.md / results.json; one that does not hold is a finding, not a failed suite.
relations:
  - {on: turning, order: [full, w/o cvtm]}       # Cross-View migration helps when turning
  - {on: illumination, order: [full, w/o ac]}    # adaptive covariance helps under lighting changes
  - {on: all, order: [full, 2-cam, 1-cam]}       # ATE falls from 1 to 2 to 3 cameras
  - {on: corridor, order: [full, lio]}           # vision helps in the degenerate corridor
  - {on: all, order: [full, lio]}
