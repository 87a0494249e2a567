#include "estimator/lidar/update/lidar_update.h"

#include <cmath>
#include <optional>
#include <vector>

#include "estimator/core/flat_hash_map.h"
#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/update/map_error.h"
#include "estimator/lidar/update/map_error_update.h"

namespace omnilivo {
namespace {

/// The normal equations of the matched terms, with each point's weight 1 / (sensor + k plane)
/// written to *weights (0 for a row left out).
struct Normal {
  Eigen::Matrix<double, 6, 6> HtWH = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> HtWr = Eigen::Matrix<double, 6, 1>::Zero();
  double chi2 = 0.0, sum_sq = 0.0, sum_abs = 0.0, sum_sigma = 0.0;
  int rows = 0;
};

/// Number of terms matched to each plane.
using PlaneCounts = FlatHashMap<const Plane*, int>;

Normal accumulate(const std::vector<PointToPlaneTerm>& terms, PlaneCounts* planes,
                  std::vector<double>* weights) {
  // The plane's own error is common to every point matched to it: counted once per plane,
  // not once per point, by giving each of its k points the variance sensor + k * plane.
  planes->clear();
  planes->reserve(terms.size());  // no rehash below: the count pointers stay valid
  std::vector<const int*> matches(terms.size());
  for (size_t i = 0; i < terms.size(); ++i) {
    int* count = planes->emplace(terms[i].plane, 0).first;
    ++*count;
    matches[i] = count;
  }
  weights->assign(terms.size(), 0.0);
  Normal n;
  Eigen::Matrix<double, 6, 1> h;
  for (size_t i = 0; i < terms.size(); ++i) {
    const PointToPlaneTerm& t = terms[i];
    h << t.J_r_rot.transpose(), t.J_r_pos.transpose();
    if (!(t.variance > 0.0) || !std::isfinite(t.r) || !std::isfinite(t.variance) ||
        !std::isfinite(t.plane_variance) || !h.allFinite()) {
      continue;
    }
    const double var = t.variance + (static_cast<double>(*matches[i]) - 1.0) * t.plane_variance;
    const double w = 1.0 / var;
    (*weights)[i] = w;
    // w h formed first: the product of a scaled vector goes through Eigen's generic
    // (out-of-line) assignment loop.
    const Eigen::Matrix<double, 6, 1> wh = w * h;
    n.HtWH.noalias() += wh * h.transpose();
    n.HtWr.noalias() += (w * t.r) * h;
    n.chi2 += w * t.r * t.r;
    n.sum_sq += t.r * t.r;
    n.sum_abs += std::abs(t.r);
    n.sum_sigma += std::abs(t.r) / std::sqrt(t.variance);  // the point's own sigma_r
    ++n.rows;
  }
  return n;
}

}  // namespace

LidarUpdateResult lidarUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                              const VoxelMap& map, const std::vector<ScanPoint>& scan,
                              const Eigen::Isometry3d& T_b_l, const LidarUpdateConfig& config,
                              MapEpochs* epochs) {
  LidarUpdateResult result;
  // Gating uses the prior's pose uncertainty (FAST-LIVO2); P itself changes only at the end.
  Eigen::Matrix<double, 6, 6> cov_pose = poseCovariance(P, layout);
  const Eigen::Matrix<double, 6, 6>* gate_cov =
      config.gate_with_pose_covariance ? &cov_pose : nullptr;

  // Reused across the iterations (no per-iteration allocation).
  std::vector<PointToPlaneTerm> terms;
  PlaneCounts planes;
  std::vector<double> weights;
  std::vector<int> unmatched;  // finite points that found no plane at the last search
  // Eq. (16) at the prior x̂: r = n^T (R_w_b (R_b_l p_l + t_b_l) + p_w - q), H over [dθ, dp].
  buildPointToPlaneTerms(map, scan, T_b_l, x.R_w_b, x.p_w, gate_cov, &terms, &unmatched);
  if (static_cast<int>(terms.size()) < config.min_residuals) {
    // Map lock-out (nothing to register against, e.g. new surroundings): no update; the
    // matched count is kept for the log.
    result.too_few_residuals = true;
    result.residuals = static_cast<int>(terms.size());
    result.esikf.message = "too few residuals";
    return result;
  }

  // The map's own error (map_error.h, map_error_update.h): the update sees the pose relative to
  // the map, y = δx - E m, with prior Cov(y), and its result becomes the state's update by the
  // Schmidt (consider) rule. The default (ρ = 1, pose rows) is the hold-out: the part Σ_m of
  // the prior's pose covariance that is the map's error is left out of the update and added
  // back, P = (P^- - E Σ_m E^T)^+ + E Σ_m E^T.
  const VoxelMapConfig& map_config = map.config();
  Matrix6d sigma_m = Matrix6d::Zero();
  MapRelativeUpdate relative;
  EpochRelativeUpdate epoch_relative;
  const bool tracked = map_config.model_map_error && map_config.map_error_epochs && epochs;
  // The normal equations of the terms at x̂, when already formed here (the first iteration
  // measures at x̂ with the same terms: it reuses them).
  std::optional<Normal> normal_at_prior;
  if (tracked) {
    // The tracked anchors (map_epochs.h): Cov(y) from Cov(δx, a), Cov(a) and the mixing M_e.
    normal_at_prior = accumulate(terms, &planes, &weights);
    result.map_error_model =
        mapErrorModel(terms, weights, x.R_w_b, x.p_w, map_config.map_error_plane_fit);
    epoch_relative = epochs->enter(result.map_error_model, layout, x, &P);
    result.map_epochs_used = epoch_relative.active;
    sigma_m = epoch_relative.relative.sigma_m;  // Σ_m: anchors' part + plane-fit part
    cov_pose = poseCovariance(P, layout);
  } else if (map_config.model_map_error) {
    normal_at_prior = accumulate(terms, &planes, &weights);
    sigma_m = clampToPrior(
        mapPoseCovariance(terms, weights, x.R_w_b, x.p_w, map_config.map_error_plane_fit), P,
        layout, map_config.map_error_max_fraction);
    relative = enterMapRelative(sigma_m, map_config.map_error_correlation,
                                map_config.map_error_whole_state, layout, x, &P);
    // Where a point falls relative to the map's planes depends on the pose relative to the
    // map: the later associations gate with that part only (the full pose covariance, which
    // holds the map's error, would widen the gate on a long run until wrong planes match).
    cov_pose = poseCovariance(P, layout);
  }
  result.map_pose_covariance = sigma_m;

  // Where the whole scan was last associated (x̂ first).
  Eigen::Matrix3d R_w_b_assoc = x.R_w_b;
  Eigen::Vector3d p_w_assoc = x.p_w;
  const double reassociate_rot_rad = config.reassociate_rot_deg * kPi / 180.0;
  const MeasurementFunction measure = [&](const NavState& x_check, int iteration,
                                          LinearizedMeasurement& out) {
    // Iteration 1 uses the association at x̂ (above). A later one searches the whole scan again
    // when the pose moved beyond the thresholds since the last search; otherwise only the
    // points whose match can change (no plane, several candidates, another root voxel, out of
    // the gate now) are searched again and the others re-linearised at x̌
    // (refreshPointToPlaneTerms). Re-linearising every match without these re-searches keeps
    // stale matches across voxel faces and gates: the long corridor (long_run_test.cpp)
    // drifts along its axis.
    if (iteration > 1) {
      const double moved_rot = so3::log(R_w_b_assoc.transpose() * x_check.R_w_b).norm();
      const double moved_pos = (x_check.p_w - p_w_assoc).norm();
      if (moved_rot > reassociate_rot_rad || moved_pos > config.reassociate_pos_m) {
        buildPointToPlaneTerms(map, scan, T_b_l, x_check.R_w_b, x_check.p_w, gate_cov, &terms,
                               &unmatched);
        R_w_b_assoc = x_check.R_w_b;
        p_w_assoc = x_check.p_w;
        ++result.associations;
      } else {
        refreshPointToPlaneTerms(map, scan, T_b_l, x_check.R_w_b, x_check.p_w, gate_cov, &terms,
                                 &unmatched);
      }
    }
    // The normal equations in fixed size (esikf_measurement.h lets the fields be set directly),
    // with the row checks of LinearizedMeasurement::addRow.
    const Normal n =
        iteration == 1 && normal_at_prior ? *normal_at_prior : accumulate(terms, &planes, &weights);
    out = LinearizedMeasurement({layout.rot(), layout.pos()});
    out.HtWH = n.HtWH;
    out.HtWr = n.HtWr;
    out.chi2 = n.chi2;
    out.sum_sq = n.sum_sq;
    out.rows = n.rows;
    result.residuals = n.rows;
    result.residual_mean_m = n.rows > 0 ? n.sum_abs / n.rows : 0.0;
    result.residual_mean_sigma = n.rows > 0 ? n.sum_sigma / n.rows : 0.0;
    return n.rows > 0;
  };
  result.esikf = esikfUpdate(x, P, layout, measure, config.esikf);
  if (tracked) {
    epochs->leave(epoch_relative, layout, &x, &P);
  } else if (map_config.model_map_error) {
    leaveMapRelative(relative, layout, &x, &P);
  }
  return result;
}

}  // namespace omnilivo
