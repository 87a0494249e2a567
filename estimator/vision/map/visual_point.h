#pragma once
// A visual map point (Eq. 17-18): world position on a LiDAR plane, its normal, and a bounded list
// of observations {patch pyramid, T_c_w, tau, camera id} with the current reference observation.
// New observations are added on enough motion or view change; when the list is full the least
// useful non-reference observation is dropped (VisualPointConfig::DropRule).

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/reference_patch.h"

namespace omnilivo {

struct VisualPointConfig {
  int patch_size = kDefaultPatchSize;  // pixels per side, every level (FAST-LIVO2: 8)
  int pyramid_levels = 3;              // levels stored per observation (paper: 3-4)
  // Bound on |O(p)|, >= 2 (the reference + one more). Most of a long run's memory is these
  // observations' warp windows: 10 keeps a mapped loop under ~250 MB of visual map at 640x480
  // with the same ATE as 20 (docs/results.md).
  int max_observations = 10;
  // Pixels (of each level) kept around the patch for the reference warp W_H (Eq. 10): an
  // observation stores a window of patch_size + 1 + 2 warp_margin_px pixels a side per level,
  // not the frame; a warped sample beyond it is kReferenceOutside. 8 (for patch 8) lets the warp
  // scale the patch up ~2.5x (a reference seen from ~2.5x closer) or rotate it freely at ~1.5x.
  int warp_margin_px = 8;
  // A new observation is useful (shouldAddObservation) when, relative to the most recent one,
  // the camera centre moved more than min_translation_m, or the camera rotated more than
  // min_rotation_deg, or the viewing ray from the point turned more than min_view_angle_deg.
  // A camera other than the last one's is always a new view (it differs by the rig's rotation).
  double min_translation_m = 0.5;  // FAST-LIVO2's update distance
  double min_rotation_deg = 10.0;
  double min_view_angle_deg = 5.0;
  enum class DropRule {
    // Drop the observation whose viewing ray is closest to another kept observation's (the most
    // redundant view; ties: the oldest). Keeps the view diversity Eq. (4b) chooses from.
    kMostSimilarView,
    kOldest,  // drop the oldest (smallest t_ns)
  };
  DropRule drop_rule = DropRule::kMostSimilarView;
};

/// Names the first field out of range ("" -> ok).
Status validate(const VisualPointConfig& config);

/// One observation of a visual point (Eq. 18's {P^(k), T^(k), tau^(k), id^(k)}).
struct VisualObservation {
  int cam_id = 0;
  int64_t t_ns = 0;
  Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();  // world -> camera at t_ns
  double tau = 1.0;                                         // camera's inverse exposure at t_ns
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();             // level-0 pixel of the point
  PatchPyramid patch;  // vignetting-normalised I' around uv (not multiplied by tau)
  /// The normalised image the reference patch is warped from into another view (Eq. 10's W_H).
  /// From makeObservation: this observation's own windows of the frame's levels (Eq. 18's patch
  /// pyramid with the warp's margin, VisualPointConfig::warp_margin_px), so the frame itself is
  /// freed after its update; levels[l] has its top-left pixel at frame pixel image_origin[l]
  /// (level-l pixels), stored as CV_16FC1 (half precision). Empty image_origin: image is a whole
  /// frame. May be null (no warp).
  std::shared_ptr<const ImagePyramid> image;
  std::vector<Eigen::Vector2i> image_origin;

  Eigen::Vector3d cameraCentre_w() const { return T_c_w.inverse().translation(); }
};

/// Approximate heap and inline bytes an observation keeps alive: the struct, its patch levels,
/// and its own warp windows (a whole-frame `image`, empty image_origin, is shared with the frame
/// and not counted).
size_t observationBytes(const VisualObservation& obs);

/// Why shouldAddObservation said yes or no.
enum class ObservationNeed {
  kFirst,        // the point has no observation yet
  kNewCamera,    // a camera other than the most recent observation's
  kTranslation,  // the camera moved more than min_translation_m
  kRotation,     // it rotated more than min_rotation_deg
  kViewAngle,    // the viewing ray turned more than min_view_angle_deg
  kNotNeeded,    // none of the above
  kInvalid,      // non-finite pose
};

class VisualPoint {
 public:
  /// n_w is normalised (a zero normal stays zero; warps then report a degenerate plane).
  VisualPoint(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w);

  const Eigen::Vector3d& position_w() const { return p_w_; }
  const Eigen::Vector3d& normal_w() const { return n_w_; }
  const std::vector<VisualObservation>& observations() const { return observations_; }
  int numObservations() const { return static_cast<int>(observations_.size()); }

  /// Index of the reference observation (-1 when there is none) and its camera (-1).
  int referenceIndex() const { return ref_index_; }
  const VisualObservation* reference() const;
  int referenceCamera() const;
  /// False (nothing changed) for an index out of range.
  bool setReference(int index);

  /// Appends obs; when that exceeds config.max_observations, drops one observation other than
  /// the reference and the new one (DropRule). The first observation becomes the reference.
  /// Returns the index of the new observation after the drop.
  int addObservation(VisualObservation obs, const VisualPointConfig& config);

  /// Index of the most recent observation (largest t_ns, later insertion on ties), -1 if none.
  int latestIndex() const;

  /// Tracking history for Eq. (4)'s temporal_migrated: the camera that observed the point in
  /// the most recent frame it was tracked in (cam_cur then), and that frame's index.
  void markTracked(int64_t frame, int cam_id) {
    last_frame_ = frame;
    last_cam_ = cam_id;
  }
  int lastCamera() const { return last_cam_; }
  int64_t lastFrame() const { return last_frame_; }

  /// The outcome of a VIO update the point was tracked in: consecutive rejections (not an inlier
  /// at the posterior) are counted, an inlier resets the count.
  void recordUpdate(bool inlier) { rejections_ = inlier ? 0 : rejections_ + 1; }
  int rejections() const { return rejections_; }

  /// Approximate bytes of the point with its observations (observationBytes).
  size_t approxMemoryBytes() const { return sizeof(*this) + observation_bytes_; }

 private:
  Eigen::Vector3d p_w_;
  Eigen::Vector3d n_w_;
  std::vector<VisualObservation> observations_;
  int ref_index_ = -1;
  int last_cam_ = -1;
  int64_t last_frame_ = -1;
  int rejections_ = 0;
  size_t observation_bytes_ = 0;  // sum of observationBytes over observations_
};

/// Whether camera cam_id at pose T_c_w (world -> camera) adds a useful view of point, by the
/// rules of VisualPointConfig, checked in the order of ObservationNeed.
ObservationNeed shouldAddObservation(const VisualPoint& point, int cam_id,
                                     const Eigen::Isometry3d& T_c_w,
                                     const VisualPointConfig& config);
inline bool isNeeded(ObservationNeed need) {
  return need != ObservationNeed::kNotNeeded && need != ObservationNeed::kInvalid;
}

/// The index DropRule removes from observations (never `keep_a` or `keep_b`); -1 when no other
/// observation exists. For kMostSimilarView the viewing rays are p_w - centre.
int observationToDrop(const std::vector<VisualObservation>& observations,
                      const Eigen::Vector3d& p_w, int keep_a, int keep_b,
                      VisualPointConfig::DropRule rule);

/// The observation of p_w by camera `camera` (id cam_id) at pose T_c_w (world -> camera) in the
/// frame `image` (normalised pyramid with at least config.pyramid_levels levels): projects p_w,
/// extracts config.patch_size patches on config.pyramid_levels levels (reference_patch.h) and
/// copies the warp's windows of those levels (VisualObservation::image; `image` is not kept).
/// nullopt when p_w is not in front of the camera with every level's patch inside
/// (`border` level pixels from the edges), or the image is null.
std::optional<VisualObservation> makeObservation(
    const Eigen::Vector3d& p_w, const CameraModel& camera, int cam_id, int64_t t_ns,
    const Eigen::Isometry3d& T_c_w, double tau, std::shared_ptr<const ImagePyramid> image,
    const VisualPointConfig& config, double border = 0.0);

/// The windows of frame levels 0 .. num_levels-1 around uv (level-0 pixels): level l covers the
/// pixels floor(uv / 2^l) - patch_size/2 - margin ... + patch_size + margin (each axis), clipped
/// to the level, copied (they do not share the frame's memory). origin[l] is the frame pixel of
/// window l's top-left pixel. False for num_levels beyond the frame, a non-finite uv, or a
/// window with less than 2x2 pixels inside the level.
bool cropPyramid(const ImagePyramid& frame, const Eigen::Vector2d& uv, int patch_size, int margin,
                 int num_levels, ImagePyramid* window, std::vector<Eigen::Vector2i>* origin);

/// Angle (rad) between the rays from p_w to two camera centres (0 for a degenerate ray).
double viewAngle(const Eigen::Vector3d& p_w, const Eigen::Vector3d& centre_a_w,
                 const Eigen::Vector3d& centre_b_w);

}  // namespace omnilivo
