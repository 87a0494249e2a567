#include "estimator/lio_update.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "estimator/lidar/point_covariance.h"

namespace omnilivo {

LidarUpdateResult lidarUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                              const VoxelMap& map, const std::vector<ScanPoint>& scan,
                              const Eigen::Isometry3d& T_b_l, const LidarUpdateConfig& config) {
  LidarUpdateResult result;
  // Gating uses the prior's pose uncertainty (FAST-LIVO2); P itself changes only at the end.
  const Eigen::Matrix<double, 6, 6> cov_pose = poseCovariance(P, layout);
  const Eigen::Matrix<double, 6, 6>* gate_cov =
      config.gate_with_pose_covariance ? &cov_pose : nullptr;

  // Reused across the iterations (no per-iteration allocation).
  std::vector<PointToPlaneTerm> terms;
  std::vector<const Plane*> planes;
  const MeasurementFunction measure = [&](const NavState& x_check, int iteration,
                                          LinearizedMeasurement& out) {
    // Eq. (16) at x̌: r = n^T (R_w_b (R_b_l p_l + t_b_l) + p_w - q), H over [dθ, dp].
    buildPointToPlaneTerms(map, scan, T_b_l, x_check.R_w_b, x_check.p_w, gate_cov, &terms);
    if (iteration == 1 && static_cast<int>(terms.size()) < config.min_residuals) {
      // Map lock-out (nothing to register against, e.g. new surroundings): no update; the
      // matched count is kept for the log.
      result.too_few_residuals = true;
      result.residuals = static_cast<int>(terms.size());
      return false;
    }
    // The normal equations in fixed size (esikf_measurement.h lets the fields be set directly),
    // with the row checks of LinearizedMeasurement::addRow.
    Eigen::Matrix<double, 6, 6> HtWH = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> HtWr = Eigen::Matrix<double, 6, 1>::Zero();
    // The plane's own error is common to every point matched to it: counted once per plane,
    // not once per point, by giving each of its k points the variance sensor + k * plane.
    planes.clear();
    for (const PointToPlaneTerm& t : terms) planes.push_back(t.plane);
    std::sort(planes.begin(), planes.end(), std::less<const Plane*>());
    const auto matchesOf = [&](const Plane* plane) {
      const auto range =
          std::equal_range(planes.begin(), planes.end(), plane, std::less<const Plane*>());
      return static_cast<double>(range.second - range.first);
    };
    Eigen::Matrix<double, 6, 1> h;
    double chi2 = 0.0, sum_sq = 0.0, sum_abs = 0.0, sum_sigma = 0.0;
    int rows = 0;
    for (const PointToPlaneTerm& t : terms) {
      h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
      if (!(t.variance > 0.0) || !std::isfinite(t.r) || !std::isfinite(t.variance) ||
          !std::isfinite(t.plane_variance) || !h.allFinite()) {
        continue;
      }
      const double var = t.variance + (matchesOf(t.plane) - 1.0) * t.plane_variance;
      const double w = 1.0 / var;
      HtWH.noalias() += (w * h) * h.transpose();
      HtWr.noalias() += (w * t.r) * h;
      chi2 += w * t.r * t.r;
      sum_sq += t.r * t.r;
      sum_abs += std::abs(t.r);
      sum_sigma += std::abs(t.r) / std::sqrt(t.variance);  // the point's own sigma_r
      ++rows;
    }
    out = LinearizedMeasurement({layout.rot(), layout.pos()});
    out.HtWH = HtWH;
    out.HtWr = HtWr;
    out.chi2 = chi2;
    out.sum_sq = sum_sq;
    out.rows = rows;
    result.residuals = rows;
    result.residual_mean_m = rows > 0 ? sum_abs / rows : 0.0;
    result.residual_mean_sigma = rows > 0 ? sum_sigma / rows : 0.0;
    return rows > 0;
  };
  result.esikf = esikfUpdate(x, P, layout, measure, config.esikf);
  return result;
}

}  // namespace omnilivo
