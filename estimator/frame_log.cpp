#include "estimator/frame_log.h"

#include <cmath>
#include <limits>

namespace omnilivo {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// sqrt of the largest variance of a block (the worst axis), NaN when P is missing.
double worstStd(const Eigen::MatrixXd& P, const StateBlock& block) {
  if (P.rows() < block.offset + block.size) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(P.diagonal().segment(block.offset, block.size).maxCoeff());
}

}  // namespace

const std::vector<std::string>& frameLogHeader() {
  static const std::vector<std::string> kHeader = {"frame",
                                                   "t_ns",
                                                   "outcome",
                                                   "propagate_ms",
                                                   "undistort_ms",
                                                   "downsample_ms",
                                                   "update_ms",
                                                   "map_insert_ms",
                                                   "prune_ms",
                                                   "total_ms",
                                                   "imu_samples",
                                                   "points_in",
                                                   "points_valid",
                                                   "points_used",
                                                   "residuals",
                                                   "residual_mean_m",
                                                   "residual_mean_sigma",
                                                   "iterations",
                                                   "converged",
                                                   "esikf_outcome",
                                                   "undistort_clamped",
                                                   "map_voxels",
                                                   "pos_std_m",
                                                   "rot_std_deg"};
  return kHeader;
}

std::vector<FrameLogValue> frameLogRow(const FrameResult& frame, const StateLayout& layout) {
  const FrameStats& s = frame.stats;
  const StageTimings& t = s.timings;
  const bool pose = frame.hasPose();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return {s.frame,
          s.t_ns,
          std::string(toString(s.outcome)),
          t.propagate_ms,
          t.undistort_ms,
          t.downsample_ms,
          t.update_ms,
          t.map_insert_ms,
          t.prune_ms,
          t.total_ms,
          static_cast<int64_t>(s.imu_samples),
          static_cast<int64_t>(s.points_in),
          static_cast<int64_t>(s.points_valid),
          static_cast<int64_t>(s.points_used),
          static_cast<int64_t>(s.residuals),
          s.residual_mean_m,
          s.residual_mean_sigma,
          static_cast<int64_t>(s.iterations),
          static_cast<int64_t>(s.converged ? 1 : 0),
          std::string(toString(s.esikf_outcome)),
          static_cast<int64_t>(s.undistort_clamped),
          s.map_voxels,
          pose ? worstStd(frame.covariance, layout.pos()) : nan,
          pose ? worstStd(frame.covariance, layout.rot()) * kRadToDeg : nan};
}

}  // namespace omnilivo
