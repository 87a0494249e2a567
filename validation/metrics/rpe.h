#pragma once
// Relative pose error (evo's RPE) over matched pose pairs: for a segment (i, j),
// E_ij = (T_gt_i^-1 T_gt_j)^-1 (T_est_i^-1 T_est_j); translation |t(E_ij)| in metres, rotation
// angle(R(E_ij)) in degrees.
// Segments are chosen on the ground truth (evo's --pairs_from_reference):
//  - metres, consecutive: from the first pose, a segment ends at the first pose whose travelled
//    ground-truth path since the segment start is >= delta; the next starts there. (evo starts
//    its first segment at the first such pose instead of pose 0.)
//  - metres, all pairs: from every pose i, the pose j whose path from i is nearest delta, kept if
//    within rel_tol * delta (evo's --all_pairs).
//  - frames: (0, d), (d, 2d), ...; all pairs: (i, i + d) for every i.

#include <string>
#include <utility>
#include <vector>

#include "estimator/core/status.h"
#include "estimator/types/trajectory.h"
#include "validation/metrics/statistics.h"

namespace omnilivo {

enum class RpeUnit { kMeters, kFrames };

struct RpeOptions {
  double delta = 1.0;  // metres of ground-truth path, or frames (a positive integer)
  RpeUnit unit = RpeUnit::kMeters;
  bool all_pairs = false;
  double rel_tol = 0.1;  // all_pairs in metres: accepted |path - delta| / delta
};

const char* rpeUnitName(RpeUnit unit);  // "m", "frames"

struct RpeResult {
  RpeOptions options;
  std::vector<std::pair<size_t, size_t>> segments;  // indices into the matched trajectories
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  std::vector<double> translation_errors_m;  // per segment
  std::vector<double> rotation_errors_deg;
};

/// Travelled path length of a trajectory (sum of consecutive position distances).
double pathLength(const Trajectory& trajectory);

/// Segment selection on the ground truth, as described above.
Result<std::vector<std::pair<size_t, size_t>>> selectRpeSegments(const Trajectory& gt,
                                                                 const RpeOptions& options);

/// gt[k] and est[k] are a matched pair (equal sizes required). Too short a trajectory gives zero
/// segments (count 0, NaN statistics), not an error; invalid options are an error.
Result<RpeResult> computeRpe(const Trajectory& gt, const Trajectory& est,
                             const RpeOptions& options);

}  // namespace omnilivo
