#pragma once
// What the Estimator reports: per frame (FrameStats: what happened, stage timings, point counts,
// update figures) and cumulatively (EstimatorReport: frames by outcome and the counted skips of
// bad input, printed at the end of a run). Plain data.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/esikf.h"
#include "estimator/types/measurement.h"
#include "estimator/vision/map/migration.h"

namespace omnilivo {

/// What became of one packet.
enum class FrameOutcome : int {
  kUpdated = 0,        // LiDAR update done, scan inserted into the map, pose output
  kMapInitialized,     // first frame after IMU init: the scan initialises the map, pose output
  kWaitingImuInit,     // skipped: the IMU initialisation has not finished (static window)
  kImuInitFailed,      // skipped: the IMU initialisation failed (see the report's message)
  kOlderThanState,     // skipped: t_sync not after the state time (time going backwards)
  kEmptyScan,          // skipped: the packet has no points (state propagated)
  kNoValidPoints,      // skipped: no finite point inside the range gate (all NaN...)
  kImuGap,             // skipped: IMU hole > max_imu_gap_ns (state carried across it)
  kPropagationFailed,  // skipped: no usable IMU sample at all (state untouched)
  kTooFewResiduals,    // update skipped: too few points found a plane (state propagated only;
                       // the scan is still inserted so the map grows into the new area)
  kUpdateFailed,       // skipped: the ESIKF rejected the measurement (state propagated only)
  kVisionOnly,         // no LiDAR update (no points, too few residuals or update failed; the
                       // warning says which), the VIO update on the propagated prior gave the
                       // pose, output
};
inline constexpr int kNumFrameOutcomes = 12;
const char* toString(FrameOutcome outcome);
/// Whether a frame with this outcome produced a corrected pose (LiDAR, or cameras alone).
inline bool hasPose(FrameOutcome o) {
  return o == FrameOutcome::kUpdated || o == FrameOutcome::kMapInitialized ||
         o == FrameOutcome::kVisionOnly;
}

/// Wall-clock time per pipeline stage of one frame, in milliseconds.
struct StageTimings {
  double propagate_ms = 0.0;   // IMU propagation to t_sync (Alg. 1 line 1)
  double undistort_ms = 0.0;   // per-point backward propagation into B at t_sync, T_b_l
  double downsample_ms = 0.0;  // range gate, voxel grid, cap
  double update_ms = 0.0;      // association + iterated ESIKF (Alg. 1 line 2; Eq. 16)
  double map_insert_ms = 0.0;  // plane map update (Eq. 14-15)
  double prune_ms = 0.0;       // bounded map
  double vision_ms = 0.0;      // the whole vision step (Alg. 1 lines 3-16, vio_module.h)
  double vio_update_ms = 0.0;  // ... of which the iterated VIO update,
  double vis_images_ms = 0.0;  // ... the normalised pyramids (Eq. 5-6),
  double vis_tracks_ms = 0.0;  // ... depth grids, candidates, references (Eq. 4, 4b, 17),
  double vis_points_ms = 0.0;  // ... new observations and new visual points,
  double vis_color_ms = 0.0;   // ... and the colored map
  double total_ms = 0.0;       // the whole processPacket call
};

/// One observation of a tracked point as the reference choice saw it (TrackRecord).
struct ObservationRecord {
  int cam_id = -1;
  int64_t t_ns = 0;
  Eigen::Vector3d centre_w = Eigen::Vector3d::Zero();  // camera centre
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();        // level-0 pixel of the point
  double tau = 1.0;                                    // stored inverse exposure
  bool has_image = false;                              // a warp source (closest-view candidates)
  std::vector<float> patch;                            // level 0 (TrackRecord::observations only)
};

/// One tracked point's Eq. (4) decision and reference choice in a frame (track_selection.h), for
/// a test's observer: filled only when VisionConfig::record_tracks asks, empty otherwise.
struct TrackRecord {
  int id = -1;                // visual map id
  int cam_cur = -1;           // Eq. (4)'s j
  int ref_before = -1;        // reference index before the choice (its camera: decision.from_cam)
  std::vector<bool> visible;  // Omega_c at the prior, by rig index (Eq. 4's condition 4)
  int last_cam = -1;          // the tracking history condition 5 read
  int64_t last_frame = -1;
  MigrationDecision decision;  // Eq. (4) for cam_ref -> cam_cur
  ReferenceChoice reselected;  // Eq. (4b) when decision.migrated
  int ref_after = -1;          // reference index after the choice
  bool used = false;           // gives residuals
  bool cross_view = false;     // ... Eq. (10) rows
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d centre_w = Eigen::Vector3d::Zero();  // the current camera's centre (prior)
  ObservationRecord oldest;                            // the earliest observation (no patch)
  std::vector<ObservationRecord> observations;         // all of them, with patches: migrated only
};

/// What the vision step did in one frame (all zero / empty with vision off).
struct VisionFrameStats {
  bool ran = false;               // vision on and the frame had usable images
  int images = 0;                 // usable images of the cameras in use
  int images_rejected = 0;        // wrong type / size, or black / saturated
  int candidates = 0;             // visual points found through the voxels of the scan
  int occluded = 0;               // skipped: a scan return in front of them (depth check)
  int tracked = 0;                // given to the update (one per grid cell and camera)
  int points = 0;                 // inliers at the posterior
  int cross_view = 0;             // ... with Eq. (10) rows
  int migrations = 0;             // Eq. (4) M = 1 this frame
  int outliers = 0;               // patches above the outlier gate (finest level)
  int new_points = 0;             // visual points created this frame
  int new_points_cell_taken = 0;  // not created: a point of their voxel already fills the cell
  int points_evicted = 0;         // removed from a full visual map (least recently tracked)
  int points_retired = 0;         // removed after retire_after_rejections rejections in a row
  int observations_added = 0;
  int visual_map_points = 0;     // after this frame
  int colored_points_frame = 0;  // colored or re-colored this frame
  int64_t colored_points = 0;    // points of the colored map
  int iterations = 0;            // ESIKF iterations of the finest level
  EsikfOutcome outcome = EsikfOutcome::kSkippedNoRows;
  double mean_sq_before = 0.0, mean_sq_after = 0.0;  // level 0 photometric error (intensity^2)
  std::vector<int> points_per_cam;                   // by cam_id
  std::vector<double> sigma_per_cam;                 // Eq. (20)'s sigma~ used
  std::vector<double> tau_per_cam;                   // posterior tau_c
  std::vector<double> tau_ratio_log_std_per_cam;     // std of log(tau_c / tau_gauge), posterior
  // Eq. (19)'s e per camera at this frame's posterior (the next frame's e(t-1) of Eq. 20): NaN
  // for a camera without rows; empty when no VIO update ran this frame.
  std::vector<double> mean_sq_per_cam;
  std::vector<TrackRecord> tracks;  // every reference choice (VisionConfig::record_tracks only)
  // (id, current camera) of every visible point not behind a scan return, the points Eq. (4)'s
  // history marks when that camera is their reference (VisionConfig::record_tracks only).
  std::vector<std::pair<int, int>> seen;
};

/// What the run keeps in memory after a frame (approximate bytes of each structure; the
/// process's resident set). Filled by the runner (estimator_runner.h), outside the frame's timing.
struct MemoryStats {
  int64_t rss_bytes = -1;           // process resident set (-1: unknown)
  int64_t voxel_map_bytes = 0;      // LiDAR voxel map: roots, octree nodes, points, fit sums
  int64_t visual_observations = 0;  // observations of all visual points
  int64_t visual_map_bytes = 0;     // visual points with their patches and warp windows
  int64_t colored_map_bytes = 0;    // the RGB-colored map
  int64_t image_pool_bytes = 0;     // normalised pyramids kept between frames
  int64_t map_cloud_bytes = 0;      // the exported LiDAR map (map.pcd)
  int64_t map_cloud_points = 0;
};

struct FrameStats {
  int64_t frame = 0;  // index of the packet (0-based, every packet counts)
  int64_t t_ns = 0;   // the packet's t_sync
  FrameOutcome outcome = FrameOutcome::kWaitingImuInit;
  StageTimings timings;
  int imu_samples = 0;
  int points_in = 0;                 // packet points
  int points_valid = 0;              // finite and inside the range gate
  int points_used = 0;               // after downsampling and the cap: what the update associates
  int residuals = 0;                 // points that found a plane (rows of the last linearisation)
  double residual_mean_m = 0.0;      // mean |r| at the last linearisation (Eq. 16)
  double residual_mean_sigma = 0.0;  // mean |r| / sigma_r there
  int iterations = 0;
  bool converged = false;
  EsikfOutcome esikf_outcome = EsikfOutcome::kSkippedNoRows;
  int undistort_clamped = 0;  // points beyond the trajectory's extrapolation limit
  int64_t map_voxels = 0;     // root voxels after pruning
  VisionFrameStats vision;
  MemoryStats memory;
};

/// Cumulative counts over all packets of a run.
struct EstimatorReport {
  int64_t packets = 0;
  int64_t outcomes[kNumFrameOutcomes] = {};  // indexed by FrameOutcome
  int64_t updates_not_converged = 0;         // updated, but stopped at max_iterations etc.
  int64_t imu_samples_non_finite = 0;        // skipped inside propagation
  int64_t imu_samples_unordered = 0;         // stamps not after the previous one in a packet
  int64_t undistort_points_clamped = 0;
  int64_t map_points_skipped = 0;  // the map refused (non-finite)
  int64_t images_rejected = 0;     // vision: wrong type / size, black or saturated (not used)
  // IMU intervals (ending inside a packet) longer than 1.5 or shorter than 0.5 nominal periods
  // (1 / rig imu rate): dropped samples, or jittered stamps. Counted, not skipped.
  int64_t imu_intervals_long = 0;
  int64_t imu_intervals_short = 0;
  std::string imu_init_message;  // how the IMU was initialised, or why it failed

  int64_t count(FrameOutcome o) const { return outcomes[static_cast<int>(o)]; }
  int64_t poses() const {
    return count(FrameOutcome::kUpdated) + count(FrameOutcome::kMapInitialized) +
           count(FrameOutcome::kVisionOnly);
  }
  int64_t skipped() const { return packets - poses(); }
};

/// Adds to report->imu_intervals_long/short the intervals between consecutive samples of `imu`
/// that end in (t_prev_ns, t_sync_ns] (so a packet boundary's interval counts once); nothing
/// when rate_hz <= 0.
void countImuIntervals(const std::vector<ImuSample>& imu, int64_t t_prev_ns, int64_t t_sync_ns,
                       double rate_hz, EstimatorReport* report);

/// A multi-line human-readable summary of the counts ("  updated  120" ...), zero counts left out
/// except poses, updated and map_initialized.
std::string formatReport(const EstimatorReport& report);

}  // namespace omnilivo
