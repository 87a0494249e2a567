#include "sim/sensors/lidar_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <random>

namespace omnilivo {

Eigen::Isometry3d interpolatePose(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b,
                                  double s) {
  const Eigen::Quaterniond q_a(T_a.linear()), q_b(T_b.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q_a.slerp(s, q_b).toRotationMatrix();
  T.translation() = (1.0 - s) * T_a.translation() + s * T_b.translation();
  return T;
}

namespace {

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Pose inside one block [T_a (s = 0), T_b (s = 1)], the same as interpolatePose but with the
// per-block work (quaternions, angle) done once and the direction rotated by the quaternion.
class BlockInterpolator {
 public:
  BlockInterpolator(const Eigen::Isometry3d& T_a, const Eigen::Isometry3d& T_b)
      : q_a_(Eigen::Quaterniond(T_a.linear()).normalized()),
        q_b_(Eigen::Quaterniond(T_b.linear()).normalized()),
        p_a_(T_a.translation()),
        dp_(T_b.translation() - T_a.translation()) {
    double d = q_a_.dot(q_b_);
    if (d < 0) {  // shortest path
      q_b_.coeffs() = -q_b_.coeffs();
      d = -d;
    }
    theta_ = std::acos(std::min(d, 1.0));
    sin_theta_ = std::sin(theta_);
    identity_rel_ = q_a_.coeffs() == q_b_.coeffs();
  }

  void ray(double s, const Eigen::Vector3d& dir_l, Eigen::Vector3d* origin_w,
           Eigen::Vector3d* dir_w) const {
    *origin_w = p_a_ + s * dp_;
    if (s <= 0.0 || identity_rel_) {
      *dir_w = q_a_ * dir_l;
      return;
    }
    if (s >= 1.0) {
      *dir_w = q_b_ * dir_l;
      return;
    }
    Eigen::Quaterniond q;
    if (sin_theta_ < 1e-9) {
      q.coeffs() = (1.0 - s) * q_a_.coeffs() + s * q_b_.coeffs();
    } else {
      const double wa = std::sin((1.0 - s) * theta_) / sin_theta_;
      const double wb = std::sin(s * theta_) / sin_theta_;
      q.coeffs() = wa * q_a_.coeffs() + wb * q_b_.coeffs();
    }
    *dir_w = q.normalized() * dir_l;
  }

 private:
  Eigen::Quaterniond q_a_, q_b_;
  Eigen::Vector3d p_a_, dp_;
  double theta_ = 0, sin_theta_ = 0;
  bool identity_rel_ = false;
};

}  // namespace

Result<std::unique_ptr<LidarSimulator>> LidarSimulator::create(
    std::shared_ptr<const RayCaster> caster, std::shared_ptr<const ScanPattern> pattern,
    const LidarSimConfig& c) {
  if (caster == nullptr || pattern == nullptr) {
    return Error{"lidar sim: ray caster and scan pattern are required"};
  }
  if (!std::isfinite(c.min_range_m) || !std::isfinite(c.max_range_m) || c.min_range_m < 0 ||
      !(c.min_range_m < c.max_range_m)) {
    return Error{"lidar sim: need 0 <= min_range_m < max_range_m (finite)"};
  }
  if (!std::isfinite(c.range_noise_sigma_m) || c.range_noise_sigma_m < 0) {
    return Error{"lidar sim: range_noise_sigma_m must be finite and >= 0"};
  }
  if (!std::isfinite(c.intensity_scale) || c.intensity_scale < 0) {
    return Error{"lidar sim: intensity_scale must be finite and >= 0"};
  }
  if (c.pose_block_ns < 0 || c.pose_block_ns > 1'000'000) {
    return Error{"lidar sim: pose_block_ns must be in [0, 1e6] (<= 1 ms)"};
  }
  return std::unique_ptr<LidarSimulator>(
      new LidarSimulator(std::move(caster), std::move(pattern), c));
}

LidarSimulator::LidarSimulator(std::shared_ptr<const RayCaster> caster,
                               std::shared_ptr<const ScanPattern> pattern,
                               const LidarSimConfig& config)
    : caster_(std::move(caster)), pattern_(std::move(pattern)), config_(config) {}

LidarScan LidarSimulator::scan(int64_t frame_index, int64_t t_start_ns,
                               const PoseAtTime& T_w_l_at) {
  stats_ = LidarScanStats{};
  const std::vector<LidarRay> rays_l = pattern_->frameRays(frame_index);
  const size_t n = rays_l.size();

  // World rays, each from the pose at its own time (pose interpolated inside short blocks).
  std::vector<WorldRay>& rays_w = rays_w_;  // scratch buffers reused across scans
  std::vector<char>& pose_ok = pose_ok_;
  rays_w.resize(n);
  pose_ok.assign(n, 1);
  size_t begin = 0;
  while (begin < n) {
    size_t end = begin + 1;  // block [begin, end)
    const int64_t t_a = rays_l[begin].t_offset_ns;
    if (config_.pose_block_ns > 0) {
      while (end < n && rays_l[end].t_offset_ns - t_a <= config_.pose_block_ns) ++end;
    } else {
      while (end < n && rays_l[end].t_offset_ns == t_a) ++end;
    }
    const int64_t t_b = rays_l[end - 1].t_offset_ns;
    const Eigen::Isometry3d T_a = T_w_l_at(t_start_ns + t_a);
    const Eigen::Isometry3d T_b = t_b == t_a ? T_a : T_w_l_at(t_start_ns + t_b);
    stats_.pose_evaluations += t_b == t_a ? 1 : 2;
    const bool finite = T_a.matrix().allFinite() && T_b.matrix().allFinite();
    if (!finite) {
      std::fill(pose_ok.begin() + begin, pose_ok.begin() + end, 0);
      begin = end;
      continue;
    }
    const BlockInterpolator interp(T_a, T_b);
    const double inv_span = t_b > t_a ? 1.0 / double(t_b - t_a) : 0.0;
    for (size_t i = begin; i < end; ++i) {
      const double s = double(rays_l[i].t_offset_ns - t_a) * inv_span;
      Eigen::Vector3d origin_w, dir_w;
      interp.ray(s, rays_l[i].dir_l.cast<double>(), &origin_w, &dir_w);
      WorldRay& r = rays_w[i];
      r.origin_w = origin_w.cast<float>();
      r.dir_w = dir_w.normalized().cast<float>();
      r.t_min = 0.f;  // a surface closer than min range occludes (no return), as on a sensor
      r.t_max = static_cast<float>(config_.max_range_m);
    }
    begin = end;
  }

  std::vector<RayHit>& hits = hits_;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadCpuSeconds();
  caster_->intersect(rays_w, &hits, config_.query);
  stats_.cast_cpu_seconds = threadCpuSeconds() - c0;
  stats_.cast_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stats_.rays = static_cast<int64_t>(n);

  const uint64_t k = static_cast<uint64_t>(frame_index);
  std::seed_seq seq{static_cast<uint32_t>(config_.seed), static_cast<uint32_t>(config_.seed >> 32),
                    static_cast<uint32_t>(k), static_cast<uint32_t>(k >> 32)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, 1.0);
  const auto& materials = caster_->mesh().materials;

  LidarScan scan;
  scan.t_ns = t_start_ns;
  scan.points.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const RayHit& h = hits[i];
    if (!pose_ok[i] || !h.hit || h.distance < config_.min_range_m) continue;
    const double range = h.distance + config_.range_noise_sigma_m * noise(rng);
    if (range < config_.min_range_m || range > config_.max_range_m) continue;
    const float cos_inc = std::abs(h.normal_w.dot(rays_w[i].dir_w));
    LidarPoint p;
    p.p_l = static_cast<float>(range) * rays_l[i].dir_l;
    p.intensity = static_cast<float>(config_.intensity_scale) *
                  materials[static_cast<size_t>(h.material)].reflectivity * cos_inc;
    p.t_offset_ns = rays_l[i].t_offset_ns;
    p.ring = rays_l[i].ring;
    scan.points.push_back(p);
  }
  stats_.returns = static_cast<int64_t>(scan.points.size());
  return scan;
}

}  // namespace omnilivo
