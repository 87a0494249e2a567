#pragma once
// The whole trajectory evaluation of `omnilivo evaluate`: associate by time, align the matched
// estimate (SE3 / Sim3 / 4-DoF / none), then ATE over all pairs and RPE for each requested delta
// on the aligned estimate (RPE is invariant to a rigid alignment; Sim3 also corrects its scale).

#include <vector>

#include "estimator/core/status.h"
#include "estimator/types/trajectory.h"
#include "validation/metrics/alignment.h"
#include "validation/metrics/association.h"
#include "validation/metrics/ate.h"
#include "validation/metrics/rpe.h"

namespace omnilivo {

struct EvaluationOptions {
  AssociationOptions association;
  AlignmentMode alignment = AlignmentMode::kSe3;
  std::vector<RpeOptions> rpe = std::vector<RpeOptions>(1);  // one default RPE (1 m)
};

struct EvaluationResult {
  EvaluationOptions options;
  size_t gt_poses = 0;
  size_t est_poses = 0;
  std::vector<MatchedPair> pairs;
  double gt_duration_s = 0.0;
  double gt_path_length_m = 0.0;  // over the matched ground-truth poses
  SimilarityTransform S_gt_est;   // the alignment applied to the estimate
  AteResult ate;
  std::vector<RpeResult> rpe;  // one per options.rpe entry, same order
};

/// Errors: an empty trajectory, no matched pairs (the message gives both time spans), an
/// alignment that is not determined by the matched positions, invalid RPE options.
Result<EvaluationResult> evaluate(const Trajectory& gt, const Trajectory& est,
                                  const EvaluationOptions& options = {});

}  // namespace omnilivo
