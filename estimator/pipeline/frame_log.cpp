#include "estimator/pipeline/frame_log.h"
#include "estimator/core/math_constants.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <type_traits>

namespace omnilivo {
namespace {

/// sqrt of the largest variance of a block (the worst axis), NaN when P is missing.
double worstStd(const Eigen::MatrixXd& P, const StateBlock& block) {
  if (P.rows() < block.offset + block.size) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt(P.diagonal().segment(block.offset, block.size).maxCoeff());
}

double mib(int64_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

/// Per-camera values as one cell, "a;b;c" (camera order), "" when there are none.
template <typename T>
std::string joined(const std::vector<T>& values) {
  std::string out;
  char buf[32];
  for (size_t i = 0; i < values.size(); ++i) {
    if constexpr (std::is_integral_v<T>) {
      std::snprintf(buf, sizeof(buf), "%lld", static_cast<long long>(values[i]));
    } else {
      std::snprintf(buf, sizeof(buf), "%.6g", static_cast<double>(values[i]));
    }
    out += (i ? ";" : "") + std::string(buf);
  }
  return out;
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
                                                   "vision_ms",
                                                   "vio_update_ms",
                                                   "vis_images_ms",
                                                   "vis_tracks_ms",
                                                   "vis_points_ms",
                                                   "vis_color_ms",
                                                   "vis_candidates",
                                                   "vis_tracked",
                                                   "vis_points",
                                                   "vis_points_per_cam",
                                                   "vis_cross_view",
                                                   "vis_migrations",
                                                   "vis_outliers",
                                                   "vis_occluded",
                                                   "vis_new_points",
                                                   "visual_map_points",
                                                   "vis_iterations",
                                                   "vis_mse_before",
                                                   "vis_mse_after",
                                                   "sigma_per_cam",
                                                   "tau_per_cam",
                                                   "tau_ratio_log_std_per_cam",
                                                   "colored_points",
                                                   "pos_std_m",
                                                   "rot_std_deg",
                                                   "vis_mse_per_cam",
                                                   "rss_mb",
                                                   "voxel_map_mb",
                                                   "visual_observations",
                                                   "visual_map_mb",
                                                   "colored_map_mb",
                                                   "image_pool_mb",
                                                   "map_cloud_points",
                                                   "map_cloud_mb",
                                                   "vis_new_points_cell_taken",
                                                   "vis_points_evicted",
                                                   "vis_points_retired"};
  return kHeader;
}

std::vector<FrameLogValue> frameLogRow(const FrameResult& frame, const StateLayout& layout) {
  const FrameStats& s = frame.stats;
  const StageTimings& t = s.timings;
  const VisionFrameStats& v = s.vision;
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
          t.vision_ms,
          t.vio_update_ms,
          t.vis_images_ms,
          t.vis_tracks_ms,
          t.vis_points_ms,
          t.vis_color_ms,
          static_cast<int64_t>(v.candidates),
          static_cast<int64_t>(v.tracked),
          static_cast<int64_t>(v.points),
          joined(v.points_per_cam),
          static_cast<int64_t>(v.cross_view),
          static_cast<int64_t>(v.migrations),
          static_cast<int64_t>(v.outliers),
          static_cast<int64_t>(v.occluded),
          static_cast<int64_t>(v.new_points),
          static_cast<int64_t>(v.visual_map_points),
          static_cast<int64_t>(v.iterations),
          v.mean_sq_before,
          v.mean_sq_after,
          joined(v.sigma_per_cam),
          joined(v.tau_per_cam),
          joined(v.tau_ratio_log_std_per_cam),
          v.colored_points,
          pose ? worstStd(frame.covariance, layout.pos()) : nan,
          pose ? worstStd(frame.covariance, layout.rot()) * kRadToDeg : nan,
          joined(v.mean_sq_per_cam),
          s.memory.rss_bytes >= 0 ? mib(s.memory.rss_bytes) : nan,
          mib(s.memory.voxel_map_bytes),
          s.memory.visual_observations,
          mib(s.memory.visual_map_bytes),
          mib(s.memory.colored_map_bytes),
          mib(s.memory.image_pool_bytes),
          s.memory.map_cloud_points,
          mib(s.memory.map_cloud_bytes),
          static_cast<int64_t>(v.new_points_cell_taken),
          static_cast<int64_t>(v.points_evicted),
          static_cast<int64_t>(v.points_retired)};
}

const std::vector<std::string>& covarianceLogHeader() {
  static const std::vector<std::string> kHeader = [] {
    std::vector<std::string> h{"t_ns"};
    const char* axes = "xyz";
    for (const char* block : {"pos", "rot"}) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) h.push_back(std::string(block) + "_" + axes[r] + axes[c]);
      }
    }
    return h;
  }();
  return kHeader;
}

std::vector<FrameLogValue> covarianceLogRow(const FrameResult& frame, const StateLayout& layout) {
  std::vector<FrameLogValue> row{frame.stats.t_ns};
  if (frame.hasPose()) row.front() = frame.state.t_ns;
  const Eigen::MatrixXd& P = frame.covariance;
  for (const StateBlock* block : {&layout.pos(), &layout.rot()}) {
    const bool fits =
        frame.hasPose() && block->size == 3 && P.rows() == layout.dim() && P.cols() == layout.dim();
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        row.push_back(fits ? P(block->offset + r, block->offset + c)
                           : std::numeric_limits<double>::quiet_NaN());
      }
    }
  }
  return row;
}

}  // namespace omnilivo
