#include "estimator/lidar/update/point_to_plane.h"

#include <algorithm>
#include <optional>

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

namespace {

/// The term of scan point i against the map at (R_w_b, p_w_b), or false when it finds no plane.
bool associateTerm(const VoxelMap& map, const ScanPoint& s, int i, const Eigen::Isometry3d& T_b_l,
                   const Eigen::Matrix3d& R_w_b, const Eigen::Vector3d& p_w_b,
                   const WorldPointCovariance& world_covariance, PointToPlaneTerm* t) {
  const Eigen::Vector3d p_b = T_b_l * s.p_l;
  const Eigen::Vector3d p_w = R_w_b * p_b + p_w_b;
  Eigen::Matrix3d cov_sensor_w;
  const Eigen::Matrix3d cov_gate_w = world_covariance(s.cov_l, p_b, &cov_sensor_w);
  const std::optional<PlaneMatch> match = map.associate(p_w, cov_gate_w);
  if (!match) return false;
  const Eigen::Vector3d& n = match->plane->n_w;
  t->point_index = i;
  t->r = match->distance;
  t->J_r_rot = -n.transpose() * R_w_b * so3::hat(p_b);
  t->J_r_pos = n.transpose();
  // sigma_r^2 with the sensor noise in place of the gating covariance.
  t->variance = match->sigma2 + n.dot((cov_sensor_w - cov_gate_w) * n);
  t->n_w = n;
  t->plane_level = match->level;
  t->plane = match->plane;
  t->plane_variance = std::max(0.0, match->sigma2 - n.dot(cov_gate_w * n));
  t->p_w = p_w;
  t->cov_anchor_w = match->cov_anchor_w;
  t->anchor_shares = match->anchor_shares;
  t->contested = match->candidates > 1;
  t->gate_variance = match->sigma2;
  return true;
}

bool usable(const ScanPoint& s) { return s.p_l.allFinite() && s.cov_l.allFinite(); }

void relinearize(const ScanPoint& s, const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                 const Eigen::Vector3d& p_w_b, PointToPlaneTerm* t) {
  const Eigen::Vector3d p_b = T_b_l * s.p_l;
  t->p_w = R_w_b * p_b + p_w_b;
  t->r = t->plane->signedDistance(t->p_w);  // Eq. (16)
  t->J_r_rot = -t->n_w.transpose() * R_w_b * so3::hat(p_b);
}

}  // namespace

void buildPointToPlaneTerms(const VoxelMap& map, const std::vector<ScanPoint>& scan,
                            const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                            const Eigen::Vector3d& p_w_b,
                            const Eigen::Matrix<double, 6, 6>* cov_pose,
                            std::vector<PointToPlaneTerm>* terms, std::vector<int>* unmatched) {
  terms->clear();
  terms->reserve(scan.size());
  if (unmatched) unmatched->clear();
  const WorldPointCovariance world_covariance(T_b_l.linear(), R_w_b, cov_pose);
  PointToPlaneTerm t;
  for (size_t i = 0; i < scan.size(); ++i) {
    if (!usable(scan[i])) continue;
    if (associateTerm(map, scan[i], static_cast<int>(i), T_b_l, R_w_b, p_w_b, world_covariance,
                      &t)) {
      terms->push_back(t);
    } else if (unmatched) {
      unmatched->push_back(static_cast<int>(i));
    }
  }
}

void relinearizePointToPlaneTerms(const std::vector<ScanPoint>& scan,
                                  const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                                  const Eigen::Vector3d& p_w_b,
                                  std::vector<PointToPlaneTerm>* terms) {
  for (PointToPlaneTerm& t : *terms) {
    relinearize(scan[static_cast<size_t>(t.point_index)], T_b_l, R_w_b, p_w_b, &t);
  }
}

int refreshPointToPlaneTerms(const VoxelMap& map, const std::vector<ScanPoint>& scan,
                             const Eigen::Isometry3d& T_b_l, const Eigen::Matrix3d& R_w_b,
                             const Eigen::Vector3d& p_w_b,
                             const Eigen::Matrix<double, 6, 6>* cov_pose,
                             std::vector<PointToPlaneTerm>* terms, std::vector<int>* unmatched) {
  const WorldPointCovariance world_covariance(T_b_l.linear(), R_w_b, cov_pose);
  const double gate2 = map.config().sigma_gate * map.config().sigma_gate;
  std::vector<PointToPlaneTerm> out;
  out.reserve(terms->size() + unmatched->size());
  std::vector<int> still_unmatched;
  int searched = 0;
  // Merge the two ascending lists so that the output stays in point order.
  size_t a = 0, b = 0;
  PointToPlaneTerm fresh;
  while (a < terms->size() || b < unmatched->size()) {
    const bool take_term =
        b == unmatched->size() || (a < terms->size() && (*terms)[a].point_index < (*unmatched)[b]);
    if (take_term && !(*terms)[a].contested) {
      PointToPlaneTerm& t = (*terms)[a];
      const VoxelKey voxel_before = map.keyOf(t.p_w);
      relinearize(scan[static_cast<size_t>(t.point_index)], T_b_l, R_w_b, p_w_b, &t);
      // Its match stays when the point stays in its root voxel (the voxel decides the
      // candidates: a surface on a voxel face has a plane on each side) and within the gate.
      if (map.keyOf(t.p_w) == voxel_before && t.r * t.r < gate2 * t.gate_variance) {
        out.push_back(t);
        ++a;
        continue;
      }
    }
    const int i = take_term ? (*terms)[a++].point_index : (*unmatched)[b++];
    ++searched;
    if (associateTerm(map, scan[static_cast<size_t>(i)], i, T_b_l, R_w_b, p_w_b, world_covariance,
                      &fresh)) {
      out.push_back(fresh);
    } else {
      still_unmatched.push_back(i);
    }
  }
  terms->swap(out);
  unmatched->swap(still_unmatched);
  return searched;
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
    if (!usable(s)) continue;
    const Eigen::Vector3d p_b = T_b_l * s.p_l;
    PointWithCov p;
    p.p_w = R_w_b * p_b + p_w_b;
    p.cov_w = world_covariance(s.cov_l, p_b);
    out.push_back(p);
  }
  return out;
}

}  // namespace omnilivo
