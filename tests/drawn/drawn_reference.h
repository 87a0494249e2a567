#pragma once
// The reference rules of track_selection.h and migration.h recomputed from the estimator's record
// of one reference choice (TrackRecord, VisionConfig::record_tracks), written out here so that a
// property compares the estimator with an independent implementation:
//   * Eq. (4b): on M(p, i -> j) = 1 the reference is re-selected among p's observations,
//     preferring camera j's (the most recent of them, or the one of least Eq. 4b error, as
//     ReferenceSelectionConfig::current_camera_rule says), else the argmin of Eq. (4b)'s
//     objective over all, in migration.h's exposure-compensated form |tau_k I_k - tau_m I_m|^2
//     over the level-0 patches of the same size (the paper writes |I_k - I_m|^2);
//   * then with ReferenceSelectionConfig::Rule::kClosestView camera j's observation (with an
//     image) whose viewing ray from p is closest to the current one replaces it when there is one;
//     with kEq4b Eq. (4b)'s choice is kept.

#include <cstddef>
#include <vector>

#include <Eigen/Core>

#include "estimator/pipeline/estimator_stats.h"
#include "estimator/vision/map/migration.h"

namespace omnilivo::drawn {

/// Eq. (4b)'s objective for observation k: the mean over the other observations with a level-0
/// patch of k's size of |tau_k I_k - tau_m I_m|^2 (0 without another, +inf without a patch).
double eq4bError(const std::vector<ObservationRecord>& obs, size_t k);

/// The observation Eq. (4b) re-selects on M = 1 into camera j (-1: none), and whether it came
/// from camera j's observations.
struct Eq4bChoice {
  int index = -1;
  bool current_camera = false;
};
Eq4bChoice eq4bChoice(const std::vector<ObservationRecord>& obs, int j,
                      const ReferenceSelectionConfig& config);

/// The angle at p between the rays to two camera centres.
double rayAngle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

/// The reference the rules leave after M = 1 in record r (its observations, current camera and
/// centre): Eq. (4b)'s choice, or with kClosestView camera j's observation closest in view;
/// r.ref_before when Eq. (4b) finds none.
int expectedReference(const TrackRecord& r, const Eq4bChoice& eq4b,
                      const ReferenceSelectionConfig& config);

}  // namespace omnilivo::drawn
