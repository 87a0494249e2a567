#pragma once
// Cross-View temporal migration (Eq. 4) and the reference re-selection it triggers (Eq. 4b).
// Pure functions over plain inputs: which cameras see the point now, its reference and current
// cameras and its tracking history; the Eq. (4b) choice over its observations.
//
// Eq. (4): M(p, i -> j) = 1 iff all five hold, checked in this order:
//   1. cam_ref(p) = i       the camera of p's reference observation
//   2. cam_cur(p) = j       the camera chosen to observe p in the current frame
//   3. i != j
//   4. exclusive_visible(p, j): pi_j(T_cj_w p) lies in camera j's valid region Omega_j (in
//      front, inside the image with a border) and p lies in no other camera's valid region now
//   5. temporal_migrated(p, i -> j): the camera that observed p in the most recent frame it was
//      tracked in was i, that frame is at most max_frame_gap frames back (1 = the previous
//      frame: "successive frames"), and j sees p now (visible_now[j]). The pipeline
//      (vio_module.cpp) records only the frames p is seen by its reference camera, so "the most
//      recent frame" is the last one p was in i; a gap > 1 lets p cross the band between two
//      abutting FoVs where no patch fits (livo_sim.yaml: 5 frames).
// When M = 0 the reason names the first condition that fails.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/map/visual_point.h"

namespace omnilivo {

struct MigrationConfig {
  bool enabled = true;     // false: M is always 0 (the paper's "w/o Cross-View" ablation)
  int max_frame_gap = 1;   // condition 5: frames since the point was last tracked, >= 1
  double border_px = 0.0;  // Omega_c: the image inset by this many pixels (visibleCameras' border)
  // Not in the paper (track_selection.h): a Cross-View reference whose viewing ray from the
  // point differs from the current camera's by more than this is not used (180: no limit).
  double max_view_angle_deg = 180.0;
  // When a point the current camera has not observed gives Cross-View rows (Eq. 10).
  // kUnobserved: in every frame the current camera has no observation of it (so also in the frames
  // after M fired, until the camera observed it). kOnMigration (the paper's letter): only in the
  // frame M(p, i -> j) = 1; otherwise the point gives no rows this frame.
  enum class CrossViewRows { kUnobserved, kOnMigration };
  CrossViewRows cross_view_rows = CrossViewRows::kUnobserved;
};

/// Where the point was tracked before this frame (VisualPoint::lastCamera/lastFrame).
struct MigrationHistory {
  int last_cam = -1;        // cam_cur(p) in that frame; -1: never tracked
  int64_t last_frame = -1;  // its frame index
};

/// Everything Eq. (4) looks at for one point in the current frame.
struct MigrationQuery {
  int cam_ref = -1;               // cam_ref(p), -1: no reference
  int cam_cur = -1;               // cam_cur(p), -1: not observed now
  std::vector<bool> visible_now;  // per camera: p in Omega_c now
  MigrationHistory history;
  int64_t frame = 0;  // the current frame's index
};

enum class MigrationReason {
  kMigrated,               // M = 1
  kDisabled,               // MigrationConfig::enabled is false
  kReferenceNotI,          // condition 1
  kCurrentNotJ,            // condition 2
  kSameCamera,             // condition 3
  kNotVisibleInJ,          // condition 4: not in Omega_j
  kVisibleInOtherCamera,   // condition 4: also in another camera's Omega
  kNotTemporallyMigrated,  // condition 5
};
const char* toString(MigrationReason reason);

struct MigrationDecision {
  bool migrated = false;
  MigrationReason reason = MigrationReason::kReferenceNotI;
  int from_cam = -1, to_cam = -1;  // i and j
};

/// Condition 4.
bool exclusiveVisible(const std::vector<bool>& visible_now, int j);
/// Condition 5.
bool temporalMigrated(const MigrationHistory& history, int64_t frame,
                      const std::vector<bool>& visible_now, int i, int j,
                      const MigrationConfig& config);

/// Eq. (4) for the pair i -> j.
MigrationDecision migrationIndicator(const MigrationQuery& query, int i, int j,
                                     const MigrationConfig& config);
/// Eq. (4) for the only pair that can be 1: i = cam_ref, j = cam_cur.
MigrationDecision detectMigration(const MigrationQuery& query, const MigrationConfig& config);

/// T_c_w of every camera for body pose T_w_b: (T_w_b T_b_c)^-1.
std::vector<Eigen::Isometry3d> cameraPosesFromBody(const Eigen::Isometry3d& T_w_b,
                                                   const std::vector<Eigen::Isometry3d>& T_b_c);

/// visible[c] = cameras[c] projects p_w (through T_c_w[c]) with status kOk and `border` px
/// (Omega_c). A null camera or missing pose gives false.
std::vector<bool> visibleCameras(const std::vector<const CameraModel*>& cameras,
                                 const std::vector<Eigen::Isometry3d>& T_c_w,
                                 const Eigen::Vector3d& p_w, double border);

/// cam_cur(p): the reference camera if it sees p, else the seeing camera whose projection is
/// nearest its image centre (relative to the half diagonal), -1 if none sees p.
int selectCurrentCamera(const std::vector<const CameraModel*>& cameras,
                        const std::vector<Eigen::Isometry3d>& T_c_w, const Eigen::Vector3d& p_w,
                        const std::vector<bool>& visible, int cam_ref);

// ---- Eq. (4b): reference re-selection --------------------------------------------------------

struct ReferenceSelectionConfig {
  /// On migration, first look for observations from the current camera.
  bool prefer_current_camera = true;
  enum class CurrentCameraRule {
    kMostRecent,          // the most recent one (largest t_ns): closest view, smallest warp
    kMinPhotometricError  // the one with the lowest Eq. (4b) error (against all observations)
  };
  CurrentCameraRule current_camera_rule = CurrentCameraRule::kMostRecent;
  /// Which observation is the reference in the frame (track_selection.h chooseReference).
  /// kClosestView: the current camera's observation seen along the ray closest to the current one,
  /// whenever it has one, also right after Eq. (4b) chose another. kEq4b (the paper's letter): the
  /// reference changes only when it is not of the current camera: on M = 1 to Eq. (4b)'s choice,
  /// else (the current camera has an observation) to selectReference's over the current camera's
  /// observations; a reference of the current camera is kept.
  enum class Rule { kClosestView, kEq4b };
  Rule rule = Rule::kClosestView;
};

/// Eq. (4b)'s objective for observation k: (1 / (|O| - 1)) sum_{m != k} |tau_k I_k - tau_m I_m|^2
/// over the level-0 patches. Intensities are compared exposure-compensated (tau * I', the
/// radiance), so that an exposure difference between cameras or frames is not counted as
/// photometric error. O is the set of observations whose level-0 patch has as many samples as
/// observation k's; 0 when O has one element, +inf for an observation without a level-0 patch.
double meanPhotometricError(const std::vector<VisualObservation>& observations, int k);

struct ReferenceChoice {
  enum class Rule {
    kNone,           // no usable observation
    kCurrentCamera,  // an observation of the current camera
    kMinError,       // argmin of Eq. (4b) over all observations
  };
  int index = -1;
  Rule rule = Rule::kNone;
  double error = 0.0;  // Eq. (4b) error of the chosen observation
};

/// Eq. (4b): prefer an observation from cam_cur (config), else the argmin of
/// meanPhotometricError (ties: the lowest index). Observations without a level-0 patch are
/// never chosen.
ReferenceChoice selectReference(const std::vector<VisualObservation>& observations, int cam_cur,
                                const ReferenceSelectionConfig& config);

/// On M = 1 sets point's reference to selectReference(..., decision.to_cam, ...) and returns
/// the choice; otherwise leaves the point unchanged (rule kNone).
ReferenceChoice updateReferenceOnMigration(VisualPoint& point, const MigrationDecision& decision,
                                           const ReferenceSelectionConfig& config);

}  // namespace omnilivo
