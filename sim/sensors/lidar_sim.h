#pragma once
// LidarSimulator: casts a ScanPattern's rays into a RayCaster scene and emits omnilivo::LidarScan.
// Every ray is cast from the sensor pose at its own time (motion distortion is real): the pose
// callback T_w_l_at(t) is evaluated at the ends of blocks of rays spanning <= pose_block_ns and
// interpolated inside (slerp + linear). Interpolation error over a block of length h:
//   |dp| <= h^2 / 8 * max|p''|,  |dtheta| <= h^2 / 8 * max|omega'| + O(h^3)  (exact for constant
//   velocity and constant-axis rotation), so a point at range r moves <= |dp| + r |dtheta|:
//   h = 1 ms, 20 m/s^2, 20 rad/s^2, r = 50 m -> 2.5 um + 125 um. pose_block_ns = 0 calls the
//   callback once per distinct ray time (exact).
// Points: p_l = (true range + N(0, sigma^2)) * dir_l, i.e. in the LiDAR frame at the point's own
// time; intensity = intensity_scale * reflectivity * |cos(incidence)| (Lambertian, no range
// falloff, like calibrated Livox reflectivity). Rays with no surface within [min, max] range
// give no point. Noise comes from std::mt19937_64 seeded by (seed, frame index), so a frame is
// bit-identical whatever was simulated before it.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"
#include "sim/sensors/lidar_pattern.h"
#include "sim/sensors/lidar_raycaster.h"

namespace omnilivo {

using PoseAtTime = std::function<Eigen::Isometry3d(int64_t t_ns)>;

struct LidarSimConfig {
  double min_range_m = 0.1;
  double max_range_m = 70.0;
  double range_noise_sigma_m = 0.02;
  double intensity_scale = 255.0;
  int64_t pose_block_ns = 1'000'000;  // <= 1 ms; 0 = evaluate the pose for every ray
  RayQuery query = RayQuery::kPacket16;
  uint64_t seed = 1;
};

struct LidarScanStats {
  int64_t rays = 0;
  int64_t returns = 0;
  int64_t pose_evaluations = 0;
  // Time inside the ray caster, for throughput reports only: wall and this thread's CPU time
  // (the latter is what to quote on a shared machine; Embree casts on the calling thread).
  double cast_seconds = 0.0;
  double cast_cpu_seconds = 0.0;
};

class LidarSimulator {
 public:
  static Result<std::unique_ptr<LidarSimulator>> create(std::shared_ptr<const RayCaster> caster,
                                                        std::shared_ptr<const ScanPattern> pattern,
                                                        const LidarSimConfig& config);

  /// Frame `frame_index` of the pattern, starting at t_start_ns (= scan.t_ns); points have
  /// t_offset_ns in [0, frame_period_ns()). A non-finite pose drops the rays at that time.
  LidarScan scan(int64_t frame_index, int64_t t_start_ns, const PoseAtTime& T_w_l_at);

  int64_t frame_period_ns() const { return pattern_->frame_period_ns(); }
  const LidarScanStats& last_stats() const { return stats_; }
  const LidarSimConfig& config() const { return config_; }

 private:
  LidarSimulator(std::shared_ptr<const RayCaster> caster,
                 std::shared_ptr<const ScanPattern> pattern, const LidarSimConfig& config);

  std::shared_ptr<const RayCaster> caster_;
  std::shared_ptr<const ScanPattern> pattern_;
  LidarSimConfig config_;
  LidarScanStats stats_;
  std::vector<WorldRay> rays_w_;
  std::vector<RayHit> hits_;
  std::vector<char> pose_ok_;
};

/// Pose between T_a (s = 0) and T_b (s = 1): slerp of rotation, linear translation.
Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                  double s);

}  // namespace omnilivo
