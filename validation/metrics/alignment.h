#pragma once
// Alignment of an estimated trajectory's positions onto ground truth before ATE, as evo does:
// Umeyama's closed form (S. Umeyama, "Least-squares estimation of transformation parameters
// between two point patterns", IEEE PAMI 1991, Eq. 34-43) in SE(3) or Sim(3), plus the 4-DoF
// alignment for VIO/LIO (translation + yaw about the gravity axis z of the world; roll and pitch
// are observable from gravity and must not be aligned away).
// The result S_gt_est maps estimated-world points into the ground-truth world:
// p_gt = scale * R * p_est + t.

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"

namespace omnilivo {

enum class AlignmentMode { kNone, kSe3, kSim3, kFourDof };

/// "none", "se3", "sim3", "4dof".
const char* alignmentModeName(AlignmentMode mode);
std::optional<AlignmentMode> parseAlignmentMode(const std::string& name);

struct SimilarityTransform {
  double scale = 1.0;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();

  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return scale * (R * p) + t; }
  /// Moves a pose into the target world: rotation R * R_w_b, position apply(p_w).
  Eigen::Isometry3d applyToPose(const Eigen::Isometry3d& T_w_b) const;
};

/// Umeyama: minimises sum |p_gt - (s R p_est + t)|^2 with s = 1 unless `with_scale`.
/// Errors on fewer than 3 points or a degenerate (collinear / coincident) point set.
Result<SimilarityTransform> alignUmeyama(const std::vector<Eigen::Vector3d>& p_est,
                                         const std::vector<Eigen::Vector3d>& p_gt, bool with_scale);

/// 4-DoF: minimises the same cost over R = Rz(yaw) only (closed form), s = 1.
/// Errors on fewer than 2 points or when the horizontal spread gives no yaw.
Result<SimilarityTransform> alignFourDof(const std::vector<Eigen::Vector3d>& p_est,
                                         const std::vector<Eigen::Vector3d>& p_gt);

/// Dispatches on the mode; kNone gives the identity.
Result<SimilarityTransform> alignPositions(AlignmentMode mode,
                                           const std::vector<Eigen::Vector3d>& p_est,
                                           const std::vector<Eigen::Vector3d>& p_gt);

}  // namespace omnilivo
