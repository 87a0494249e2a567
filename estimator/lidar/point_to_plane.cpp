#include "estimator/lidar/point_to_plane.h"

#include <algorithm>

#include "estimator/core/so3.h"

namespace omnilivo {

PointToPlaneTerm pointToPlane(const Plane& plane, const Eigen::Vector3d& p_l,
                              const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                              const Eigen::Vector3d& p_w_b, const Eigen::Matrix3d& cov_p_w) {
  const Eigen::Vector3d p_b = T_b_l * p_l;
  const Eigen::Vector3d p_w = R_w_b * p_b + p_w_b;
  PointToPlaneTerm t;
  t.r = plane.signedDistance(p_w);  // Eq. (16)
  t.J_r_rot = -plane.n_w.transpose() * R_w_b * so3::hat(p_b);
  t.J_r_pos = plane.n_w.transpose();
  t.variance = pointToPlaneVariance(plane, p_w, cov_p_w);
  t.n_w = plane.n_w;
  t.plane = &plane;
  t.plane_variance = planeDistanceVariance(plane, p_w);
  t.p_w = p_w;
  return t;
}

void scatterJacobian(const PointToPlaneTerm& term, const StateLayout& layout,
                     Eigen::Ref<Eigen::RowVectorXd> row) {
  row.segment(layout.rot().offset, layout.rot().size) = term.J_r_rot;
  row.segment(layout.pos().offset, layout.pos().size) = term.J_r_pos;
}

void buildPointToPlaneTerms(const VoxelMap& map, const std::vector<ScanPoint>& scan,
                            const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                            const Eigen::Vector3d& p_w_b,
                            const Eigen::Matrix<double, 6, 6>* cov_pose,
                            std::vector<PointToPlaneTerm>* terms) {
  terms->clear();
  terms->reserve(scan.size());
  const WorldPointCovariance world_covariance(T_b_l.linear(), R_w_b, cov_pose);
  for (size_t i = 0; i < scan.size(); ++i) {
    const ScanPoint& s = scan[i];
    if (!s.p_l.allFinite() || !s.cov_l.allFinite()) continue;
    const Eigen::Vector3d p_b = T_b_l * s.p_l;
    const Eigen::Vector3d p_w = R_w_b * p_b + p_w_b;
    Eigen::Matrix3d cov_sensor_w;
    const Eigen::Matrix3d cov_gate_w = world_covariance(s.cov_l, p_b, &cov_sensor_w);
    const std::optional<PlaneMatch> match = map.associate(p_w, cov_gate_w);
    if (!match) continue;
    const Eigen::Vector3d& n = match->plane->n_w;
    PointToPlaneTerm& t = terms->emplace_back();
    t.point_index = static_cast<int>(i);
    t.r = match->distance;
    t.J_r_rot = -n.transpose() * R_w_b * so3::hat(p_b);
    t.J_r_pos = n.transpose();
    // sigma_r^2 with the sensor noise in place of the gating covariance.
    t.variance = match->sigma2 + n.dot((cov_sensor_w - cov_gate_w) * n);
    t.n_w = n;
    t.plane_level = match->level;
    t.plane = match->plane;
    t.plane_variance = std::max(0.0, match->sigma2 - n.dot(cov_gate_w * n));
    t.p_w = p_w;
    t.cov_anchor_w = match->cov_anchor_w;
    t.anchor_shares = match->anchor_shares;
  }
}

std::vector<PointToPlaneTerm> buildPointToPlaneTerms(const VoxelMap& map,
                                                     const std::vector<ScanPoint>& scan,
                                                     const Eigen::Isometry3d& T_b_l,
                                                     const Eigen::Matrix3d& R_w_b,
                                                     const Eigen::Vector3d& p_w_b,
                                                     const Eigen::Matrix<double, 6, 6>* cov_pose) {
  std::vector<PointToPlaneTerm> terms;
  buildPointToPlaneTerms(map, scan, T_b_l, R_w_b, p_w_b, cov_pose, &terms);
  return terms;
}

std::vector<PointWithCov> scanToWorld(const std::vector<ScanPoint>& scan,
                                      const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                                      const Eigen::Vector3d& p_w_b,
                                      const Eigen::Matrix<double, 6, 6>* cov_pose) {
  std::vector<PointWithCov> out;
  out.reserve(scan.size());
  const WorldPointCovariance world_covariance(T_b_l.linear(), R_w_b, cov_pose);
  for (const ScanPoint& s : scan) {
    if (!s.p_l.allFinite() || !s.cov_l.allFinite()) continue;
    const Eigen::Vector3d p_b = T_b_l * s.p_l;
    PointWithCov p;
    p.p_w = R_w_b * p_b + p_w_b;
    p.cov_w = world_covariance(s.cov_l, p_b);
    out.push_back(p);
  }
  return out;
}

}  // namespace omnilivo
