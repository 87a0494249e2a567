#pragma once
// Uncertainty of one LiDAR return (Yuan et al. 2022, Sec. III-A): range noise along the beam and
// bearing noise across it, in the LiDAR frame; and its transport to the world frame through the
// extrinsic T_b_l and the body pose (R_w_b, p_w_b), optionally adding the pose's own covariance.

#include <Eigen/Core>
#include <optional>
#include <string>

#include "estimator/core/math_constants.h"
#include "estimator/core/state.h"

namespace omnilivo {

/// Sensor noise of one return (1-sigma): 2 cm range, 0.1 deg bearing by default.
struct PointNoiseConfig {
  double sigma_range_m = 0.02;                 // along the beam
  double sigma_bearing_rad = 0.1 * kDegToRad;  // across the beam (0.1 deg)
};

/// An error naming the offending field, or nothing when every field is in range.
std::optional<std::string> validate(const PointNoiseConfig& config);

/// A world point with its 3x3 covariance: what the voxel map stores and fits planes to.
struct PointWithCov {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Matrix3d cov_w = Eigen::Matrix3d::Zero();
};

/// Covariance of p_l in L: sigma_r^2 d d^T + (r sin sigma_b)^2 (I - d d^T), d = p_l / r, r = |p_l|
/// (FAST-LIVO2's calcBodyCov written in closed form). At r ~ 0 (no bearing) sigma_r^2 I.
Eigen::Matrix3d lidarPointCovariance(const Eigen::Vector3d& p_l, const PointNoiseConfig& noise);

/// lidarPointCovariance for many points with one noise model: sin(sigma_b) taken once (a libm
/// call per point was 30 % of the function). Bit for bit the free function's result.
class LidarPointNoise {
 public:
  explicit LidarPointNoise(const PointNoiseConfig& noise);
  Eigen::Matrix3d covariance(const Eigen::Vector3d& p_l) const;

 private:
  double var_range_ = 0.0;
  double sin_bearing_ = 0.0;
};

/// The [dθ, dp] block of a full error-state covariance (6x6, rotation first), read through the
/// layout's rot()/pos() blocks.
Eigen::Matrix<double, 6, 6> poseCovariance(const Eigen::MatrixXd& P, const StateLayout& layout);

/// Covariance of p_w = R_w_b (R_b_l p_l + t_b_l) + p_w_b:
///   R_w_l cov_l R_w_l^T  [+ J cov_pose J^T with J = [-R_w_b hat(p_b), I] (right perturbation)]
/// p_b = R_b_l p_l + t_b_l is the point in the body frame; cov_pose is the [dθ, dp] covariance.
Eigen::Matrix3d worldPointCovariance(const Eigen::Matrix3d& cov_l, const Eigen::Matrix3d& R_b_l,
                                     const Eigen::Vector3d& p_b, const Eigen::Matrix3d& R_w_b,
                                     const Eigen::Matrix<double, 6, 6>* cov_pose = nullptr);

/// worldPointCovariance for many points at one pose, with the pose's part moved to W once:
/// -R_w_b hat(p_b) = -hat(q) R_w_b with q = R_w_b p_b, so
///   J cov_pose J^T = hat(q) C_rr,w hat(q)^T - hat(q) C_rp,w - (hat(q) C_rp,w)^T + C_pp,
///   C_rr,w = R_w_b C_rr R_w_b^T,  C_rp,w = R_w_b C_rp.
class WorldPointCovariance {
 public:
  WorldPointCovariance(const Eigen::Matrix3d& R_b_l, const Eigen::Matrix3d& R_w_b,
                       const Eigen::Matrix<double, 6, 6>* cov_pose);
  /// The covariance of the point p_b (body frame) with sensor covariance cov_l; the sensor's
  /// part alone (R_w_l cov_l R_w_l^T) is written to *cov_sensor_w when given.
  Eigen::Matrix3d operator()(const Eigen::Matrix3d& cov_l, const Eigen::Vector3d& p_b,
                             Eigen::Matrix3d* cov_sensor_w = nullptr) const;

 private:
  Eigen::Matrix3d R_w_b_, R_w_l_, C_rr_w_, C_rp_w_, C_pp_;
  bool with_pose_ = false;
};

/// Map-anchor covariance (the map's error that comes from the pose it was built at): a scan
/// inserted at a pose with error [dθ; dp] (right perturbation, world position) is displaced in W
/// by the world twist p_w -> p_w + φ x p_w + t with
///   φ = R_w_b dθ,  t = dp + hat(p_w_b) φ,  i.e. [φ; t] = J_ins [dθ; dp],
///   J_ins = [R_w_b, 0; hat(p_w_b) R_w_b, I];  returns J_ins cov_pose J_ins^T.
/// Every point of the scan shares this one error (it is not independent per point).
Eigen::Matrix<double, 6, 6> worldAnchorCovariance(const Eigen::Matrix3d& R_w_b,
                                                  const Eigen::Vector3d& p_w_b,
                                                  const Eigen::Matrix<double, 6, 6>& cov_pose);
/// J_ins above: [φ; t] = J_ins [dθ; dp].
Eigen::Matrix<double, 6, 6> worldAnchorJacobian(const Eigen::Matrix3d& R_w_b,
                                                const Eigen::Vector3d& p_w_b);

/// The pose error [dθ; dp] at (R_w_b, p_w_b) that registering to a map displaced by the twist
/// [φ; t] produces: dθ = R_w_b^T φ, dp = t + φ x p_w_b, i.e. G = [R_w_b^T, 0; -hat(p_w_b), I];
/// returns G cov_anchor_w G^T (the inverse of worldAnchorCovariance at the same pose).
Eigen::Matrix<double, 6, 6> anchorPoseCovariance(const Eigen::Matrix3d& R_w_b,
                                                 const Eigen::Vector3d& p_w_b,
                                                 const Eigen::Matrix<double, 6, 6>& cov_anchor_w);
/// G above: [dθ; dp] = G [φ; t].
Eigen::Matrix<double, 6, 6> anchorPoseJacobian(const Eigen::Matrix3d& R_w_b,
                                               const Eigen::Vector3d& p_w_b);

}  // namespace omnilivo
