#include "estimator/vision/update/track_selection.h"

#include <algorithm>
#include <limits>

#include "estimator/core/math_constants.h"

namespace omnilivo {

namespace {

/// cam < 0: any camera.
int closestView(const VisualPoint& point, int cam, const Eigen::Vector3d& centre_w) {
  int best = -1;
  double best_angle = std::numeric_limits<double>::infinity();
  for (int k = 0; k < point.numObservations(); ++k) {
    const VisualObservation& o = point.observations()[static_cast<size_t>(k)];
    if ((cam >= 0 && o.cam_id != cam) || o.image == nullptr) continue;
    const double a = viewAngle(point.position_w(), o.cameraCentre_w(), centre_w);
    if (a < best_angle) {
      best_angle = a;
      best = k;
    }
  }
  return best;
}

}  // namespace

int closestViewObservation(const VisualPoint& point, int cam, const Eigen::Vector3d& centre_w) {
  return cam < 0 ? -1 : closestView(point, cam, centre_w);
}

int closestViewObservationAnyCamera(const VisualPoint& point, const Eigen::Vector3d& centre_w) {
  return closestView(point, -1, centre_w);
}

TrackChoice chooseReference(VisualPoint& point, int cam_cur, const std::vector<bool>& visible_now,
                            int64_t frame, const Eigen::Vector3d& centre_w,
                            const MigrationConfig& migration,
                            const ReferenceSelectionConfig& selection) {
  TrackChoice choice;
  const int cam_ref = point.referenceCamera();
  if (cam_cur < 0 || cam_ref < 0) return choice;
  MigrationQuery q;
  q.cam_ref = cam_ref;
  q.cam_cur = cam_cur;
  q.visible_now = visible_now;
  q.history = MigrationHistory{point.lastCamera(), point.lastFrame()};
  q.frame = frame;
  choice.decision = detectMigration(q, migration);
  if (choice.decision.migrated) {
    choice.reselected = updateReferenceOnMigration(point, choice.decision, selection);
  }
  if (selection.rule == ReferenceSelectionConfig::Rule::kClosestView) {
    const int own = closestViewObservation(point, cam_cur, centre_w);
    if (own >= 0) point.setReference(own);
  } else if (!choice.decision.migrated && point.referenceCamera() != cam_cur &&
             closestViewObservation(point, cam_cur, centre_w) >= 0) {
    const ReferenceChoice c = selectReference(point.observations(), cam_cur, selection);
    if (c.index >= 0) point.setReference(c.index);
  }
  const VisualObservation* ref = point.reference();
  const bool cross = ref != nullptr && ref->cam_id != cam_cur;
  if (cross && (!migration.enabled ||
                (migration.cross_view_rows == MigrationConfig::CrossViewRows::kOnMigration &&
                 !choice.decision.migrated))) {
    choice.ref_index = point.referenceIndex();
    return choice;  // intra-camera references only, or Cross-View rows only on M = 1
  }
  if (ref == nullptr || ref->image == nullptr) return choice;
  if (ref->cam_id != cam_cur && migration.max_view_angle_deg < 180.0) {
    // Step 4: the Cross-View reference must be seen from near the current view.
    const double max_rad = migration.max_view_angle_deg * (kPi / 180.0);
    if (viewAngle(point.position_w(), ref->cameraCentre_w(), centre_w) > max_rad) {
      const int closest = closestViewObservationAnyCamera(point, centre_w);
      const VisualObservation* c =
          closest >= 0 ? &point.observations()[static_cast<size_t>(closest)] : nullptr;
      if (c == nullptr || viewAngle(point.position_w(), c->cameraCentre_w(), centre_w) > max_rad) {
        choice.ref_index = point.referenceIndex();
        choice.too_oblique = true;
        return choice;
      }
      point.setReference(closest);
      ref = point.reference();
    }
  }
  choice.use = true;
  choice.ref_index = point.referenceIndex();
  choice.kind = ref->cam_id == cam_cur ? ResidualKind::kIntraCamera : ResidualKind::kCrossView;
  return choice;
}

std::vector<size_t> capTracks(size_t n, int max_tracks) {
  std::vector<size_t> keep;
  const size_t cap = max_tracks > 0 ? static_cast<size_t>(max_tracks) : n;
  keep.reserve(std::min(n, cap));
  for (size_t k = 0; k < n; ++k) {
    if (n <= cap || (k * cap) / n != ((k + 1) * cap) / n) keep.push_back(k);
  }
  return keep;
}

}  // namespace omnilivo
