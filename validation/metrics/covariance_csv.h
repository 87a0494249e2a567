#pragma once
// The pose covariance log `omnilivo run` writes next to trajectory.tum (covariance.csv,
// estimator/pipeline/frame_log.h covarianceLogHeader()): per pose t_ns, the 3x3 position block
// (dp_w, world frame) and the 3x3 rotation block (dθ, right/body-frame perturbation R_w_b <- R_w_b
// Exp(dθ)), row-major. Reading checks the columns, the numbers, increasing stamps and symmetry, and
// every error names the file, the line ("file:line:", as estimator/io/csv.h) and the column.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"

namespace omnilivo {

struct PoseCovarianceSample {
  int64_t t_ns = 0;
  Eigen::Matrix3d P_pos = Eigen::Matrix3d::Zero();  // m^2, world frame
  Eigen::Matrix3d P_rot = Eigen::Matrix3d::Zero();  // rad^2, body frame (right perturbation)
};

using PoseCovarianceLog = std::vector<PoseCovarianceSample>;

/// Reads covariance.csv. Non-finite cells are allowed (a frame whose covariance broke: its NEES
/// is NaN and is left out later); text that is not a number, a missing column, stamps that do
/// not increase and blocks that are not symmetric (beyond 1e-6 of their largest entry) are errors.
Result<PoseCovarianceLog> readCovarianceCsv(const std::string& path);

/// Writes a log in the same format (what `omnilivo run` writes row by row).
Status writeCovarianceCsv(const std::string& path, const PoseCovarianceLog& log);

}  // namespace omnilivo
