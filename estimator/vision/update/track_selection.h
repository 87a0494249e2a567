#pragma once
// The reference of a tracked visual point in the current frame (paper Sec. "Cross-View Direct
// Method"): with its current camera j chosen (migration.h selectCurrentCamera),
//   1. if cam_ref != j and migration is on, Eq. (4) decides M(p, cam_ref -> j); on M = 1 the
//      reference is re-selected by Eq. (4b) (counted as a migration);
//   2. if camera j has an observation, the one whose viewing ray is closest to the current one
//      becomes the reference: an intra-camera residual (Eq. 9) (ReferenceSelectionConfig::rule
//      kClosestView; with kEq4b the reference moves only off another camera: Eq. 4b's choice on
//      M = 1, else selectReference's among camera j's observations, and one of j is kept);
//   3. otherwise the (possibly re-selected) reference of another camera gives a Cross-View
//      residual (Eq. 10) when migration is on (MigrationConfig::cross_view_rows kOnMigration:
//      only when M = 1 this frame), and the point is not used when it is off (the
//      "w/o Cross-View" ablation: intra-camera references only).
//   4. (not in the paper; MigrationConfig::max_view_angle_deg) a Cross-View reference seen
//      along a ray more than max_view_angle_deg from the current one is replaced by the
//      observation of any camera closest in view; if that one is beyond the limit too, the
//      point is not used (too_oblique). Eq. (4b) picks the reference by photometric error, so
//      it can be seen from the far side (front vs back camera); then an error of the map
//      point's position along the ray becomes a pixel error that is the same in every frame,
//      a bias the rows cannot average out.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "estimator/vision/map/migration.h"
#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {

struct TrackChoice {
  bool use = false;  // the point gives residuals this frame
  ResidualKind kind = ResidualKind::kIntraCamera;
  int ref_index = -1;          // the point's reference after the choice
  MigrationDecision decision;  // Eq. (4) for cam_ref -> cam_cur (kDisabled / kSameCamera ...)
  ReferenceChoice reselected;  // Eq. (4b) when decision.migrated
  bool too_oblique = false;    // step 4: no reference within max_view_angle_deg
};

/// Chooses (and sets) point's reference for current camera cam_cur at camera centre centre_w.
/// visible_now: per camera, whether the point is in its valid region now (Eq. 4's condition 4).
TrackChoice chooseReference(VisualPoint& point, int cam_cur, const std::vector<bool>& visible_now,
                            int64_t frame, const Eigen::Vector3d& centre_w,
                            const MigrationConfig& migration,
                            const ReferenceSelectionConfig& selection);

/// The indices of the tracks kept under a cap of max_tracks per frame (0: all): every track when
/// there are at most max_tracks, else max_tracks spread evenly over the list (track k is kept when
/// floor(k max / n) steps), so each camera keeps its share and its grid coverage.
std::vector<size_t> capTracks(size_t n, int max_tracks);

/// The observation of camera cam with the viewing ray (from the point) closest to the one from
/// centre_w; -1 when cam has no observation with an image.
int closestViewObservation(const VisualPoint& point, int cam, const Eigen::Vector3d& centre_w);

/// The same over every camera's observations (-1: none with an image).
int closestViewObservationAnyCamera(const VisualPoint& point, const Eigen::Vector3d& centre_w);

}  // namespace omnilivo
