#include "estimator/lio_update.h"

#include <cmath>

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

  const MeasurementFunction measure = [&](const NavState& x_check, int iteration,
                                          LinearizedMeasurement& out) {
    // Eq. (16) at x̌: r = n^T (R_w_b (R_b_l p_l + t_b_l) + p_w - q), H over [dθ, dp].
    const std::vector<PointToPlaneTerm> terms =
        buildPointToPlaneTerms(map, scan, T_b_l, x_check.R_w_b, x_check.p_w, gate_cov);
    if (iteration == 1 && static_cast<int>(terms.size()) < config.min_residuals) {
      result.too_few_residuals = true;
      return false;
    }
    out = LinearizedMeasurement({layout.rot(), layout.pos()});
    Eigen::Matrix<double, 1, 6> h;
    double sum_abs = 0.0, sum_sigma = 0.0;
    for (const PointToPlaneTerm& t : terms) {
      h << t.J_r_rot, t.J_r_pos;
      if (out.addRow(h, t.r, t.variance)) {
        sum_abs += std::abs(t.r);
        sum_sigma += std::abs(t.r) / std::sqrt(t.variance);
      }
    }
    result.residuals = out.rows;
    result.residual_mean_m = out.rows > 0 ? sum_abs / out.rows : 0.0;
    result.residual_mean_sigma = out.rows > 0 ? sum_sigma / out.rows : 0.0;
    return out.rows > 0;
  };
  result.esikf = esikfUpdate(x, P, layout, measure, config.esikf);
  return result;
}

}  // namespace omnilivo
