#include "estimator/lidar/map/point_covariance.h"

#include <cmath>

#include "estimator/core/so3.h"

namespace omnilivo {

std::optional<std::string> validate(const PointNoiseConfig& config) {
  if (!(config.sigma_range_m > 0.0) || !std::isfinite(config.sigma_range_m)) {
    return "sigma_range_m must be finite and > 0, got " + std::to_string(config.sigma_range_m);
  }
  if (!(config.sigma_bearing_rad >= 0.0) || !std::isfinite(config.sigma_bearing_rad)) {
    return "sigma_bearing_rad must be finite and >= 0, got " +
           std::to_string(config.sigma_bearing_rad);
  }
  return std::nullopt;
}

Eigen::Matrix3d lidarPointCovariance(const Eigen::Vector3d& p_l, const PointNoiseConfig& noise) {
  return LidarPointNoise(noise).covariance(p_l);
}

LidarPointNoise::LidarPointNoise(const PointNoiseConfig& noise)
    : var_range_(noise.sigma_range_m * noise.sigma_range_m),
      sin_bearing_(std::sin(noise.sigma_bearing_rad)) {}

Eigen::Matrix3d LidarPointNoise::covariance(const Eigen::Vector3d& p_l) const {
  const double range = p_l.norm();
  if (!(range > 1e-9)) return var_range_ * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d d = p_l / range;
  const Eigen::Matrix3d along = d * d.transpose();
  // A small bearing error b moves the point by r sin(b) across the beam (Yuan et al., Eq. 2).
  const double s = sin_bearing_;
  const double var_across = range * range * s * s;
  return var_range_ * along + var_across * (Eigen::Matrix3d::Identity() - along);
}

Eigen::Matrix<double, 6, 6> poseCovariance(const Eigen::MatrixXd& P, const StateLayout& layout) {
  const StateBlock& r = layout.rot();
  const StateBlock& p = layout.pos();
  Eigen::Matrix<double, 6, 6> C;
  C.topLeftCorner<3, 3>() = P.block<3, 3>(r.offset, r.offset);
  C.topRightCorner<3, 3>() = P.block<3, 3>(r.offset, p.offset);
  C.bottomLeftCorner<3, 3>() = P.block<3, 3>(p.offset, r.offset);
  C.bottomRightCorner<3, 3>() = P.block<3, 3>(p.offset, p.offset);
  return C;
}

Eigen::Matrix3d worldPointCovariance(const Eigen::Matrix3d& cov_l, const Eigen::Matrix3d& R_b_l,
                                     const Eigen::Vector3d& p_b, const Eigen::Matrix3d& R_w_b,
                                     const Eigen::Matrix<double, 6, 6>* cov_pose) {
  return WorldPointCovariance(R_b_l, R_w_b, cov_pose)(cov_l, p_b);
}

WorldPointCovariance::WorldPointCovariance(const Eigen::Matrix3d& R_b_l,
                                           const Eigen::Matrix3d& R_w_b,
                                           const Eigen::Matrix<double, 6, 6>* cov_pose)
    : R_w_b_(R_w_b), R_w_l_(R_w_b * R_b_l), with_pose_(cov_pose != nullptr) {
  if (!with_pose_) return;
  C_rr_w_ = R_w_b * cov_pose->topLeftCorner<3, 3>() * R_w_b.transpose();
  C_rp_w_ = R_w_b * cov_pose->topRightCorner<3, 3>();
  C_pp_ = cov_pose->bottomRightCorner<3, 3>();
}

Eigen::Matrix3d WorldPointCovariance::operator()(const Eigen::Matrix3d& cov_l,
                                                 const Eigen::Vector3d& p_b,
                                                 Eigen::Matrix3d* cov_sensor_w) const {
  // Every point of every scan and iteration comes here: one triangle of each symmetric product,
  // and hat(q)'s zeros skipped (the products in full cost ~2.5x the instructions).
  const Eigen::Matrix3d A = R_w_l_ * cov_l;
  Eigen::Matrix3d cov_w;
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) cov_w(i, j) = cov_w(j, i) = A.row(i).dot(R_w_l_.row(j));
  }
  if (cov_sensor_w != nullptr) *cov_sensor_w = cov_w;
  if (!with_pose_) return cov_w;
  // d p_w / d dθ = -R_w_b hat(p_b) = -hat(q) R_w_b (right perturbation of R_w_b), so the pose
  // part is hat(q) C_rr,w hat(q)^T - hat(q) C_rp,w - (hat(q) C_rp,w)^T + C_pp.
  const Eigen::Vector3d q = R_w_b_ * p_b;
  // Row i of hat(q) M: hat(q) = [0 -q2 q1; q2 0 -q0; -q1 q0 0].
  const auto hatTimes = [&q](const Eigen::Matrix3d& M) {
    Eigen::Matrix3d out;
    out.row(0) = q.z() * -M.row(1) + q.y() * M.row(2);
    out.row(1) = q.z() * M.row(0) - q.x() * M.row(2);
    out.row(2) = q.x() * M.row(1) - q.y() * M.row(0);
    return out;
  };
  const Eigen::Matrix3d B = hatTimes(C_rr_w_);  // hat(q) C_rr,w
  const Eigen::Matrix3d X = hatTimes(C_rp_w_);  // hat(q) C_rp,w
  for (int i = 0; i < 3; ++i) {
    // (B hat(q)^T)(i, j) = B.row(i) . hat(q).row(j)
    const double h[3] = {-q.z() * B(i, 1) + q.y() * B(i, 2), q.z() * B(i, 0) - q.x() * B(i, 2),
                         -q.y() * B(i, 0) + q.x() * B(i, 1)};
    for (int j = i; j < 3; ++j) {
      const double pose_ij = h[j] - X(i, j) - X(j, i) + 0.5 * (C_pp_(i, j) + C_pp_(j, i));
      cov_w(i, j) += pose_ij;
      if (j != i) cov_w(j, i) = cov_w(i, j);
    }
  }
  return cov_w;
}

Eigen::Matrix<double, 6, 6> worldAnchorJacobian(const Eigen::Matrix3d& R_w_b,
                                                const Eigen::Vector3d& p_w_b) {
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = R_w_b;
  J.bottomLeftCorner<3, 3>() = so3::hat(p_w_b) * R_w_b;
  J.bottomRightCorner<3, 3>().setIdentity();
  return J;
}

Eigen::Matrix<double, 6, 6> worldAnchorCovariance(const Eigen::Matrix3d& R_w_b,
                                                  const Eigen::Vector3d& p_w_b,
                                                  const Eigen::Matrix<double, 6, 6>& cov_pose) {
  const Eigen::Matrix<double, 6, 6> J = worldAnchorJacobian(R_w_b, p_w_b);
  const Eigen::Matrix<double, 6, 6> C = J * cov_pose * J.transpose();
  return 0.5 * (C + C.transpose());
}

Eigen::Matrix<double, 6, 6> anchorPoseJacobian(const Eigen::Matrix3d& R_w_b,
                                               const Eigen::Vector3d& p_w_b) {
  Eigen::Matrix<double, 6, 6> G = Eigen::Matrix<double, 6, 6>::Zero();
  G.topLeftCorner<3, 3>() = R_w_b.transpose();
  G.bottomLeftCorner<3, 3>() = -so3::hat(p_w_b);
  G.bottomRightCorner<3, 3>().setIdentity();
  return G;
}

Eigen::Matrix<double, 6, 6> anchorPoseCovariance(const Eigen::Matrix3d& R_w_b,
                                                 const Eigen::Vector3d& p_w_b,
                                                 const Eigen::Matrix<double, 6, 6>& cov_anchor_w) {
  const Eigen::Matrix<double, 6, 6> G = anchorPoseJacobian(R_w_b, p_w_b);
  const Eigen::Matrix<double, 6, 6> C = G * cov_anchor_w * G.transpose();
  return 0.5 * (C + C.transpose());
}

}  // namespace omnilivo
