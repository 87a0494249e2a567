#pragma once
// Time association of an estimated trajectory with ground truth, in the manner of evo's
// `nearest_time` synchronisation: every estimated pose is matched to the ground-truth pose nearest
// in time (t_est + offset vs t_gt), if within `max_dt_ns`. When several estimated poses pick the
// same ground-truth pose, only the one closest in time keeps it (ties: the earlier one), so the
// matching is one-to-one and, for time-ordered inputs, increasing in both indices.

#include <cstdint>
#include <vector>

#include "estimator/types/trajectory.h"

namespace omnilivo {

struct AssociationOptions {
  int64_t max_dt_ns = 10'000'000;  // |t_est + offset - t_gt| allowed (evo --t_max_diff 0.01)
  int64_t offset_ns = 0;           // added to estimated stamps before matching (evo --t_offset)
};

struct MatchedPair {
  size_t gt_index = 0;
  size_t est_index = 0;
  int64_t dt_ns = 0;  // (t_est + offset) - t_gt
};

/// Pairs sorted by est_index. Empty when nothing matches (callers turn that into an error).
std::vector<MatchedPair> associate(const Trajectory& gt, const Trajectory& est,
                                   const AssociationOptions& options = {});

/// The matched poses side by side: gt[k] and est[k] belong to pairs[k].
struct MatchedTrajectories {
  Trajectory gt;
  Trajectory est;
  std::vector<MatchedPair> pairs;
};

MatchedTrajectories selectMatched(const Trajectory& gt, const Trajectory& est,
                                  const std::vector<MatchedPair>& pairs);

}  // namespace omnilivo
