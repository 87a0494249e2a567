#include "validation/metrics/alignment.h"

#include <cmath>

#include <Eigen/SVD>

namespace omnilivo {
namespace {

Status checkSizes(const std::vector<Eigen::Vector3d>& p_est,
                  const std::vector<Eigen::Vector3d>& p_gt, size_t min_points) {
  if (p_est.size() != p_gt.size()) {
    return Error{"alignment: " + std::to_string(p_est.size()) + " estimated vs " +
                 std::to_string(p_gt.size()) + " ground-truth points"};
  }
  if (p_est.size() < min_points) {
    return Error{"alignment: needs at least " + std::to_string(min_points) +
                 " matched poses, got " + std::to_string(p_est.size())};
  }
  for (size_t i = 0; i < p_est.size(); ++i) {
    if (!p_est[i].allFinite() || !p_gt[i].allFinite()) {
      return Error{"alignment: non-finite position at pair " + std::to_string(i)};
    }
  }
  return Status::success();
}

Eigen::Vector3d mean(const std::vector<Eigen::Vector3d>& p) {
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  for (const auto& x : p) {
    m += x;
  }
  return m / static_cast<double>(p.size());
}

}  // namespace

const char* alignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone:
      return "none";
    case AlignmentMode::kSe3:
      return "se3";
    case AlignmentMode::kSim3:
      return "sim3";
    case AlignmentMode::kFourDof:
      return "4dof";
  }
  return "unknown";
}

std::optional<AlignmentMode> parseAlignmentMode(const std::string& name) {
  for (AlignmentMode m :
       {AlignmentMode::kNone, AlignmentMode::kSe3, AlignmentMode::kSim3, AlignmentMode::kFourDof}) {
    if (name == alignmentModeName(m)) {
      return m;
    }
  }
  return std::nullopt;
}

Eigen::Isometry3d SimilarityTransform::applyToPose(const Eigen::Isometry3d& T_w_b) const {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = R * T_w_b.linear();
  out.translation() = apply(T_w_b.translation());
  return out;
}

Result<SimilarityTransform> alignUmeyama(const std::vector<Eigen::Vector3d>& p_est,
                                         const std::vector<Eigen::Vector3d>& p_gt,
                                         bool with_scale) {
  Status ok = checkSizes(p_est, p_gt, 3);
  if (!ok) {
    return Error{ok.error()};
  }
  const double n = static_cast<double>(p_est.size());
  const Eigen::Vector3d mean_x = mean(p_est);        // Eq. 34
  const Eigen::Vector3d mean_y = mean(p_gt);         // Eq. 35
  double sigma_x2 = 0.0;                             // Eq. 36
  Eigen::Matrix3d cov_xy = Eigen::Matrix3d::Zero();  // Eq. 38
  for (size_t i = 0; i < p_est.size(); ++i) {
    const Eigen::Vector3d dx = p_est[i] - mean_x;
    sigma_x2 += dx.squaredNorm();
    cov_xy += (p_gt[i] - mean_y) * dx.transpose();
  }
  sigma_x2 /= n;
  cov_xy /= n;

  Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov_xy, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& d = svd.singularValues();
  // Rank >= 2 is needed for a unique rotation (Umeyama, text after Eq. 39); points spread over
  // less than a line leave it undetermined.
  const double tol = 1e-12 * std::max(1.0, d(0));
  if (!(d(0) > tol) || !(d(1) > tol)) {
    return Error{
        "alignment: degenerate point set (collinear or coincident positions); cannot align"};
  }
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity();  // Eq. 43
  if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0.0) {
    S(2, 2) = -1.0;
  }

  SimilarityTransform T;
  T.R = svd.matrixU() * S * svd.matrixV().transpose();                   // Eq. 40
  T.scale = with_scale ? (d.asDiagonal() * S).trace() / sigma_x2 : 1.0;  // Eq. 42
  T.t = mean_y - T.scale * (T.R * mean_x);                               // Eq. 41
  return T;
}

Result<SimilarityTransform> alignFourDof(const std::vector<Eigen::Vector3d>& p_est,
                                         const std::vector<Eigen::Vector3d>& p_gt) {
  Status ok = checkSizes(p_est, p_gt, 2);
  if (!ok) {
    return Error{ok.error()};
  }
  const Eigen::Vector3d mean_x = mean(p_est);
  const Eigen::Vector3d mean_y = mean(p_gt);
  // With R = Rz(yaw) the cost is constant - 2 [cos(yaw) A + sin(yaw) B] with
  // A = sum(gx ex + gy ey), B = sum(gy ex - gx ey) over centred points: yaw = atan2(B, A).
  double a = 0.0, b = 0.0, ex2 = 0.0, gx2 = 0.0;
  for (size_t i = 0; i < p_est.size(); ++i) {
    const Eigen::Vector3d e = p_est[i] - mean_x;
    const Eigen::Vector3d g = p_gt[i] - mean_y;
    a += g.x() * e.x() + g.y() * e.y();
    b += g.y() * e.x() - g.x() * e.y();
    ex2 += e.head<2>().squaredNorm();
    gx2 += g.head<2>().squaredNorm();
  }
  if (!(std::hypot(a, b) > 1e-12 * std::max(1.0, std::sqrt(ex2 * gx2)))) {
    return Error{"alignment: no horizontal spread of positions; 4-DoF yaw is undetermined"};
  }
  SimilarityTransform T;
  T.R = Eigen::AngleAxisd(std::atan2(b, a), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.t = mean_y - T.R * mean_x;
  return T;
}

Result<SimilarityTransform> alignPositions(AlignmentMode mode,
                                           const std::vector<Eigen::Vector3d>& p_est,
                                           const std::vector<Eigen::Vector3d>& p_gt) {
  switch (mode) {
    case AlignmentMode::kNone:
      return SimilarityTransform{};
    case AlignmentMode::kSe3:
      return alignUmeyama(p_est, p_gt, false);
    case AlignmentMode::kSim3:
      return alignUmeyama(p_est, p_gt, true);
    case AlignmentMode::kFourDof:
      return alignFourDof(p_est, p_gt);
  }
  return Error{"alignment: unknown mode"};
}

}  // namespace omnilivo
