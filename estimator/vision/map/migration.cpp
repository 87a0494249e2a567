#include "estimator/vision/map/migration.h"

#include <cmath>
#include <limits>

namespace omnilivo {

const char* toString(MigrationReason reason) {
  switch (reason) {
    case MigrationReason::kMigrated:
      return "migrated";
    case MigrationReason::kDisabled:
      return "migration disabled";
    case MigrationReason::kReferenceNotI:
      return "reference camera is not i";
    case MigrationReason::kCurrentNotJ:
      return "current camera is not j";
    case MigrationReason::kSameCamera:
      return "i == j";
    case MigrationReason::kNotVisibleInJ:
      return "not in camera j's valid region";
    case MigrationReason::kVisibleInOtherCamera:
      return "also visible in another camera";
    case MigrationReason::kNotTemporallyMigrated:
      return "not seen by i in the previous frame";
  }
  return "?";
}

namespace {

bool visibleIn(const std::vector<bool>& visible, int c) {
  return c >= 0 && c < static_cast<int>(visible.size()) && visible[c];
}

}  // namespace

bool exclusiveVisible(const std::vector<bool>& visible_now, int j) {
  if (!visibleIn(visible_now, j)) return false;
  for (int c = 0; c < static_cast<int>(visible_now.size()); ++c) {
    if (c != j && visible_now[c]) return false;
  }
  return true;
}

bool temporalMigrated(const MigrationHistory& history, int64_t frame,
                      const std::vector<bool>& visible_now, int i, int j,
                      const MigrationConfig& config) {
  if (i < 0 || history.last_cam != i || history.last_frame < 0) return false;
  const int64_t gap = frame - history.last_frame;
  return gap >= 1 && gap <= config.max_frame_gap && visibleIn(visible_now, j);
}

MigrationDecision migrationIndicator(const MigrationQuery& q, int i, int j,
                                     const MigrationConfig& config) {
  MigrationDecision d;
  d.from_cam = i;
  d.to_cam = j;
  if (!config.enabled) {
    d.reason = MigrationReason::kDisabled;
  } else if (q.cam_ref != i || i < 0) {
    d.reason = MigrationReason::kReferenceNotI;
  } else if (q.cam_cur != j || j < 0) {
    d.reason = MigrationReason::kCurrentNotJ;
  } else if (i == j) {
    d.reason = MigrationReason::kSameCamera;
  } else if (!visibleIn(q.visible_now, j)) {
    d.reason = MigrationReason::kNotVisibleInJ;
  } else if (!exclusiveVisible(q.visible_now, j)) {
    d.reason = MigrationReason::kVisibleInOtherCamera;
  } else if (!temporalMigrated(q.history, q.frame, q.visible_now, i, j, config)) {
    d.reason = MigrationReason::kNotTemporallyMigrated;
  } else {
    d.migrated = true;
    d.reason = MigrationReason::kMigrated;
  }
  return d;
}

MigrationDecision detectMigration(const MigrationQuery& query, const MigrationConfig& config) {
  return migrationIndicator(query, query.cam_ref, query.cam_cur, config);
}

std::vector<Eigen::Isometry3d> cameraPosesFromBody(const Eigen::Isometry3d& T_w_b,
                                                   const std::vector<Eigen::Isometry3d>& T_b_c) {
  std::vector<Eigen::Isometry3d> out;
  out.reserve(T_b_c.size());
  for (const auto& T : T_b_c) out.push_back((T_w_b * T).inverse());
  return out;
}

std::vector<bool> visibleCameras(const std::vector<const CameraModel*>& cameras,
                                 const std::vector<Eigen::Isometry3d>& T_c_w,
                                 const Eigen::Vector3d& p_w, double border) {
  std::vector<bool> visible(cameras.size(), false);
  for (size_t c = 0; c < cameras.size(); ++c) {
    if (cameras[c] == nullptr || c >= T_c_w.size()) continue;
    Eigen::Vector2d uv;
    visible[c] = cameras[c]->project(T_c_w[c] * p_w, &uv, nullptr, border) == ProjectionStatus::kOk;
  }
  return visible;
}

int selectCurrentCamera(const std::vector<const CameraModel*>& cameras,
                        const std::vector<Eigen::Isometry3d>& T_c_w, const Eigen::Vector3d& p_w,
                        const std::vector<bool>& visible, int cam_ref) {
  if (visibleIn(visible, cam_ref)) return cam_ref;
  int best = -1;
  double best_dist = std::numeric_limits<double>::infinity();
  for (int c = 0; c < static_cast<int>(visible.size()); ++c) {
    if (!visible[c] || c >= static_cast<int>(cameras.size()) || cameras[c] == nullptr ||
        c >= static_cast<int>(T_c_w.size())) {
      continue;
    }
    Eigen::Vector2d uv;
    if (cameras[c]->project(T_c_w[c] * p_w, &uv) != ProjectionStatus::kOk) continue;
    const CameraModel& cam = *cameras[c];
    const Eigen::Vector2d centre(0.5 * (cam.width() - 1), 0.5 * (cam.height() - 1));
    const double dist = (uv - centre).norm() / (0.5 * std::hypot(cam.width(), cam.height()));
    if (dist < best_dist) {
      best_dist = dist;
      best = c;
    }
  }
  return best;
}

// ---- Eq. (4b) ----------------------------------------------------------------------------------

namespace {

const std::vector<float>* levelZero(const VisualObservation& o) {
  if (o.patch.levels.empty() || o.patch.levels[0].empty()) return nullptr;
  return &o.patch.levels[0];
}

}  // namespace

double meanPhotometricError(const std::vector<VisualObservation>& observations, int k) {
  if (k < 0 || k >= static_cast<int>(observations.size())) {
    return std::numeric_limits<double>::infinity();
  }
  const std::vector<float>* I_k = levelZero(observations[k]);
  if (I_k == nullptr) return std::numeric_limits<double>::infinity();
  const double tau_k = observations[k].tau;
  double sum = 0.0;
  int others = 0;
  for (int m = 0; m < static_cast<int>(observations.size()); ++m) {
    if (m == k) continue;
    const std::vector<float>* I_m = levelZero(observations[m]);
    if (I_m == nullptr || I_m->size() != I_k->size()) continue;
    const double tau_m = observations[m].tau;
    double sq = 0.0;
    for (size_t s = 0; s < I_k->size(); ++s) {
      const double diff = tau_k * (*I_k)[s] - tau_m * (*I_m)[s];
      sq += diff * diff;
    }
    sum += sq;
    ++others;
  }
  return others > 0 ? sum / others : 0.0;
}

ReferenceChoice selectReference(const std::vector<VisualObservation>& observations, int cam_cur,
                                const ReferenceSelectionConfig& config) {
  ReferenceChoice choice;
  const int n = static_cast<int>(observations.size());
  if (config.prefer_current_camera && cam_cur >= 0) {
    using Rule = ReferenceSelectionConfig::CurrentCameraRule;
    for (int k = 0; k < n; ++k) {
      if (observations[k].cam_id != cam_cur || levelZero(observations[k]) == nullptr) continue;
      const double error = meanPhotometricError(observations, k);
      const bool better =
          choice.index < 0 || (config.current_camera_rule == Rule::kMostRecent
                                   ? observations[k].t_ns > observations[choice.index].t_ns
                                   : error < choice.error);
      if (better) {
        choice.index = k;
        choice.error = error;
      }
    }
    if (choice.index >= 0) {
      choice.rule = ReferenceChoice::Rule::kCurrentCamera;
      return choice;
    }
  }
  for (int k = 0; k < n; ++k) {
    if (levelZero(observations[k]) == nullptr) continue;
    const double error = meanPhotometricError(observations, k);
    if (choice.index < 0 || error < choice.error) {
      choice.index = k;
      choice.error = error;
    }
  }
  if (choice.index >= 0) choice.rule = ReferenceChoice::Rule::kMinError;
  return choice;
}

ReferenceChoice updateReferenceOnMigration(VisualPoint& point, const MigrationDecision& decision,
                                           const ReferenceSelectionConfig& config) {
  if (!decision.migrated) return ReferenceChoice{};
  const ReferenceChoice choice = selectReference(point.observations(), decision.to_cam, config);
  if (choice.index >= 0) point.setReference(choice.index);
  return choice;
}

}  // namespace omnilivo
