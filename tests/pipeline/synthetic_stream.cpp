#include "tests/pipeline/synthetic_stream.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "estimator/core/math_constants.h"

namespace omnilivo::testing_lio {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const Eigen::Vector3d kGravity_w(0.0, 0.0, -9.81);

/// Entry distance into a box from outside (slab test); inf if missed or starting inside.
double hitOutside(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t_near = -kInf, t_far = kInf;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d(a)) < 1e-12) {
      if (o(a) < b.lo(a) || o(a) > b.hi(a)) return kInf;
      continue;
    }
    double t1 = (b.lo(a) - o(a)) / d(a), t2 = (b.hi(a) - o(a)) / d(a);
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near <= 0.0) return kInf;
  return t_near;
}

/// Exit distance from inside a box; inf when o is not inside.
double hitInside(const SceneBox& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  if ((o.array() < b.lo.array()).any() || (o.array() > b.hi.array()).any()) return kInf;
  double t = kInf;
  for (int a = 0; a < 3; ++a) {
    if (d(a) > 1e-12) t = std::min(t, (b.hi(a) - o(a)) / d(a));
    if (d(a) < -1e-12) t = std::min(t, (b.lo(a) - o(a)) / d(a));
  }
  return t;
}

Eigen::Matrix3d rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg * kPi / 180.0, axis).matrix();
}

}  // namespace

double castRayInBoxes(const std::vector<SceneBox>& boxes, const Eigen::Vector3d& o_w,
                      const Eigen::Vector3d& d_w) {
  double t = kInf;
  for (const SceneBox& b : boxes)
    t = std::min(t, b.inside ? hitInside(b, o_w, d_w) : hitOutside(b, o_w, d_w));
  return std::isfinite(t) && t > 0.0 ? t : -1.0;
}

std::vector<SceneBox> boxRoomScene() {
  return {{{-4.0, -4.0, 0.0}, {6.0, 4.0, 3.0}, true},
          {{3.5, 1.5, 0.0}, {4.2, 2.2, 3.0}, false},
          {{-2.0, -3.0, 0.0}, {-1.0, -2.0, 0.8}, false}};
}

RigCalib syntheticRig(const SyntheticStreamOptions& options) {
  RigCalib rig;
  rig.lidar.type = LidarType::kLivoxCustom;
  rig.lidar.T_b_l = Eigen::Isometry3d::Identity();
  rig.lidar.T_b_l.linear() =
      rot(3.0, Eigen::Vector3d::UnitZ()) * rot(-2.0, Eigen::Vector3d::UnitY());
  rig.lidar.T_b_l.translation() = Eigen::Vector3d(0.05, -0.02, 0.10);
  rig.lidar.min_range_m = 0.1;
  rig.lidar.max_range_m = 100.0;
  rig.imu.rate_hz = options.imu_rate_hz;
  const double sqrt_rate = std::sqrt(options.imu_rate_hz);
  rig.imu.gyroscope_noise_density = std::max(options.gyro_noise_std / sqrt_rate, 1e-5);
  rig.imu.accelerometer_noise_density = std::max(options.accel_noise_std / sqrt_rate, 1e-4);
  rig.imu.gyroscope_random_walk = 1e-6;
  rig.imu.accelerometer_random_walk = 1e-5;
  return rig;
}

std::vector<SensorMeasurement> syntheticStream(const SyntheticStreamOptions& options,
                                               double min_elevation_deg, double max_elevation_deg,
                                               const KinematicsAt& kinematics_at,
                                               const RangeAt& range_at) {
  std::mt19937_64 rng_imu(options.seed);
  std::mt19937_64 rng_lidar(options.seed * 7919 + 1);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double duration_ns = options.duration_s * 1e9;
  const int64_t imu_dt_ns = static_cast<int64_t>(std::llround(1e9 / options.imu_rate_hz));
  const int64_t scan_ns = static_cast<int64_t>(std::llround(1e9 / options.lidar_rate_hz));
  const int n = options.points_per_scan;
  const int64_t point_dt_ns = scan_ns / n;

  std::vector<std::pair<int64_t, SensorMeasurement>> timed;
  for (int64_t k = 0; k * imu_dt_ns <= duration_ns; ++k) {
    const int64_t t = options.t0_ns + k * imu_dt_ns;
    const BodyKinematics m = kinematics_at(t);
    ImuSample s;
    s.t_ns = t;
    s.gyro_b = m.omega_b;
    s.accel_b = m.R_w_b.transpose() * (m.a_w - kGravity_w);
    for (int a = 0; a < 3; ++a) {
      s.gyro_b(a) += options.gyro_noise_std * normal(rng_imu);
      s.accel_b(a) += options.accel_noise_std * normal(rng_imu);
    }
    timed.emplace_back(t, s);
  }
  const double sin_lo = std::sin(min_elevation_deg * kPi / 180.0);
  const double sin_hi = std::sin(max_elevation_deg * kPi / 180.0);
  for (int64_t k = 0; (k + 1) * scan_ns <= duration_ns; ++k) {
    LidarScan scan;
    scan.t_ns = options.t0_ns + k * scan_ns;
    scan.points.reserve(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int64_t offset = i * point_dt_ns;
      // Two golden-ratio sequences: azimuth and the sine of the elevation.
      const double g = static_cast<double>(k * n + i);
      const double az = 2.0 * kPi * std::fmod(g * 0.6180339887498949, 1.0);
      const double sin_el = sin_lo + (sin_hi - sin_lo) * std::fmod(g * 0.7548776662466927, 1.0);
      const double cos_el = std::sqrt(1.0 - sin_el * sin_el);
      const Eigen::Vector3d d_l(cos_el * std::cos(az), cos_el * std::sin(az), sin_el);
      const double range = range_at(scan.t_ns + offset, d_l);
      if (range <= 0.0) continue;
      LidarPoint p;
      p.p_l = ((range + options.range_noise_m * normal(rng_lidar)) * d_l).cast<float>();
      p.intensity = static_cast<float>(50.0 + 10.0 * std::fmod(g, 7.0));
      p.t_offset_ns = offset;
      p.ring = static_cast<uint8_t>(i % 4);
      scan.points.push_back(p);
    }
    timed.emplace_back(scan.t_ns + (n - 1) * point_dt_ns, std::move(scan));
  }
  std::stable_sort(timed.begin(), timed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<SensorMeasurement> stream;
  stream.reserve(timed.size());
  for (auto& [t, m] : timed) stream.push_back(std::move(m));
  return stream;
}

}  // namespace omnilivo::testing_lio
