#include "tests/drawn/drawn_reference.h"

#include <cmath>
#include <limits>

namespace omnilivo::drawn {

double eq4bError(const std::vector<ObservationRecord>& obs, size_t k) {
  if (obs[k].patch.empty()) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  int others = 0;
  for (size_t m = 0; m < obs.size(); ++m) {
    if (m == k || obs[m].patch.size() != obs[k].patch.size()) continue;
    double sq = 0.0;
    for (size_t s = 0; s < obs[k].patch.size(); ++s) {
      const double d = obs[k].tau * obs[k].patch[s] - obs[m].tau * obs[m].patch[s];
      sq += d * d;
    }
    sum += sq;
    ++others;
  }
  return others > 0 ? sum / others : 0.0;
}

Eq4bChoice eq4bChoice(const std::vector<ObservationRecord>& obs, int j,
                      const ReferenceSelectionConfig& config) {
  Eq4bChoice out;
  double best = std::numeric_limits<double>::infinity();
  if (config.prefer_current_camera) {
    const bool most_recent =
        config.current_camera_rule == ReferenceSelectionConfig::CurrentCameraRule::kMostRecent;
    for (size_t k = 0; k < obs.size(); ++k) {
      if (obs[k].cam_id != j || obs[k].patch.empty()) continue;
      const double e = eq4bError(obs, k);
      if (out.index < 0 ||
          (most_recent ? obs[k].t_ns > obs[static_cast<size_t>(out.index)].t_ns : e < best)) {
        out.index = static_cast<int>(k);
        best = e;
      }
    }
    if (out.index >= 0) {
      out.current_camera = true;
      return out;
    }
  }
  for (size_t k = 0; k < obs.size(); ++k) {
    if (obs[k].patch.empty()) continue;
    const double e = eq4bError(obs, k);
    if (out.index < 0 || e < best) {
      out.index = static_cast<int>(k);
      best = e;
    }
  }
  return out;
}

double rayAngle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d u = a - p, v = b - p;
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

int expectedReference(const TrackRecord& r, const Eq4bChoice& eq4b,
                      const ReferenceSelectionConfig& config) {
  if (config.rule == ReferenceSelectionConfig::Rule::kClosestView) {
    int best = -1;
    double best_angle = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < r.observations.size(); ++k) {
      const ObservationRecord& o = r.observations[k];
      if (o.cam_id != r.cam_cur || !o.has_image) continue;
      const double a = rayAngle(r.p_w, o.centre_w, r.centre_w);
      if (a < best_angle) {
        best_angle = a;
        best = static_cast<int>(k);
      }
    }
    if (best >= 0) return best;
  }
  return eq4b.index >= 0 ? eq4b.index : r.ref_before;
}

}  // namespace omnilivo::drawn
