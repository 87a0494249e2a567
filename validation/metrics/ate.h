#pragma once
// Absolute trajectory error over matched, already aligned pose pairs (evo's APE): per pair
// E_i = T_gt_i^-1 T_est_i; translation error |t(E_i)| = |p_est_i - p_gt_i| in metres and rotation
// error angle(R(E_i)) in degrees, summarised by ErrorStats.

#include <vector>

#include "estimator/types/trajectory.h"
#include "validation/metrics/statistics.h"

namespace omnilivo {

struct AteResult {
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  std::vector<double> translation_errors_m;  // per pair, in input order
  std::vector<double> rotation_errors_deg;
};

/// gt[k] and est[k] are a matched pair; the shorter length is used if they differ.
AteResult computeAte(const Trajectory& gt, const Trajectory& est);

/// Rotation angle of R in degrees, in [0, 180] (robust near 0 and near 180).
double rotationAngleDeg(const Eigen::Matrix3d& R);

}  // namespace omnilivo
