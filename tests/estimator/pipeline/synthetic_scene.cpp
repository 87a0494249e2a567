#include "synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "estimator/core/so3.h"

namespace omnilivo::testing_lio {
namespace {

constexpr double kPi = 3.14159265358979323846;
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

struct Kinematics {
  Eigen::Matrix3d R_w_b;
  Eigen::Vector3d a_w, omega_b;
};

Kinematics kinematicsAt(const PoseFunction& f, double t) {
  constexpr double h = 1e-4;
  const Eigen::Isometry3d a = f(t - h), m = f(t), b = f(t + h);
  Kinematics k;
  k.R_w_b = m.linear();
  k.a_w = (b.translation() - 2.0 * m.translation() + a.translation()) / (h * h);
  k.omega_b = so3::log(a.linear().transpose() * b.linear()) / (2.0 * h);
  return k;
}

}  // namespace

double smoothstep(double tau, double T) {
  if (tau <= 0.0) return 0.0;
  if (tau >= T) return 1.0;
  const double u = tau / T;
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

double smoothstepIntegral(double tau, double T) {
  if (tau <= 0.0) return 0.0;
  if (tau >= T) return 0.5 * T + (tau - T);
  const double u = tau / T;
  return T * u * u * u * u * (2.5 + u * (-3.0 + u));
}

std::vector<SceneBox> corridorScene(double length_m, double width_m, double height_m,
                                    double pillar_spacing_m) {
  const double w = 0.5 * width_m;
  std::vector<SceneBox> boxes;
  boxes.push_back({{-5.0, -w, 0.0}, {length_m, w, height_m}, true});
  int k = 0;
  for (double x = 0.0; x < length_m - 1.0; x += pillar_spacing_m, ++k) {
    const double side = (k % 2 == 0) ? 1.0 : -1.0;
    const double depth = 0.3 + 0.1 * (k % 3);  // a little variety
    if (side > 0) {
      boxes.push_back({{x, w - depth, 0.0}, {x + 0.4, w, height_m}, false});
    } else {
      boxes.push_back({{x, -w, 0.0}, {x + 0.4, -w + depth, height_m}, false});
    }
    // A low box on the floor every third pillar, in the middle of the corridor's other half.
    if (k % 3 == 0)
      boxes.push_back(
          {{x + 1.0, -0.3 * side - 0.3, 0.0}, {x + 1.6, -0.3 * side + 0.3, 0.6}, false});
  }
  return boxes;
}

std::vector<SceneBox> boxRoomScene() {
  return {{{-4.0, -4.0, 0.0}, {6.0, 4.0, 3.0}, true},
          {{3.5, 1.5, 0.0}, {4.2, 2.2, 3.0}, false},
          {{-2.0, -3.0, 0.0}, {-1.0, -2.0, 0.8}, false}};
}

double SyntheticScene::castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w) const {
  double t = kInf;
  for (const SceneBox& b : boxes_)
    t = std::min(t, b.inside ? hitInside(b, o_w, d_w) : hitOutside(b, o_w, d_w));
  return std::isfinite(t) && t > 0.0 ? t : -1.0;
}

SyntheticScene::SyntheticScene(std::vector<SceneBox> boxes, PoseFunction T_w_b_at,
                               const SyntheticSceneOptions& options)
    : boxes_(std::move(boxes)), T_w_b_at_(std::move(T_w_b_at)), options_(options) {
  start_w_ = T_w_b_at_(0.0).translation();
  rig_.lidar.type = LidarType::kLivoxCustom;
  rig_.lidar.T_b_l = Eigen::Isometry3d::Identity();
  rig_.lidar.T_b_l.linear() = (Eigen::AngleAxisd(3.0 * kPi / 180.0, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-2.0 * kPi / 180.0, Eigen::Vector3d::UnitY()))
                                  .matrix();
  rig_.lidar.T_b_l.translation() = Eigen::Vector3d(0.05, -0.02, 0.10);
  rig_.lidar.min_range_m = 0.1;
  rig_.lidar.max_range_m = 100.0;
  rig_.imu.rate_hz = options.imu_rate_hz;
  const double sqrt_rate = std::sqrt(options.imu_rate_hz);
  rig_.imu.gyroscope_noise_density = std::max(options.gyro_noise_std / sqrt_rate, 1e-5);
  rig_.imu.accelerometer_noise_density = std::max(options.accel_noise_std / sqrt_rate, 1e-4);
  rig_.imu.gyroscope_random_walk = 1e-6;
  rig_.imu.accelerometer_random_walk = 1e-5;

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
    const Kinematics m = kinematicsAt(T_w_b_at_, secondsOf(t));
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
  const Eigen::Isometry3d& T_b_l = rig_.lidar.T_b_l;
  const double sin_lo = std::sin(-7.0 * kPi / 180.0), sin_hi = std::sin(52.0 * kPi / 180.0);
  for (int64_t k = 0; (k + 1) * scan_ns <= duration_ns; ++k) {
    LidarScan scan;
    scan.t_ns = options.t0_ns + k * scan_ns;
    scan.points.reserve(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int64_t offset = i * point_dt_ns;
      // MID360-like field of view (-7..52 deg), a non-repetitive golden-ratio pattern.
      const double g = static_cast<double>(k * n + i);
      const double az = 2.0 * kPi * std::fmod(g * 0.6180339887498949, 1.0);
      const double sin_el = sin_lo + (sin_hi - sin_lo) * std::fmod(g * 0.7548776662466927, 1.0);
      const double cos_el = std::sqrt(1.0 - sin_el * sin_el);
      const Eigen::Vector3d d_l(cos_el * std::cos(az), cos_el * std::sin(az), sin_el);
      const double t_s = secondsOf(scan.t_ns + offset);
      if (t_s >= options.blank_from_s && t_s < options.blank_to_s) continue;
      const Eigen::Isometry3d T_w_l = T_w_b_at_(t_s) * T_b_l;
      Eigen::Vector3d o_w = T_w_l.translation();
      if (options.shift_at_s >= 0.0 && t_s >= options.shift_at_s) o_w -= options.shift_w;
      const double range = castRay(o_w, T_w_l.linear() * d_l);
      if (range <= 0.0 || range > options.max_range_m) continue;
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
  stream_.reserve(timed.size());
  for (auto& [t, m] : timed) stream_.push_back(std::move(m));
}

Eigen::Isometry3d SyntheticScene::poseAt(int64_t t_ns) const {
  Eigen::Isometry3d T = T_w_b_at_(secondsOf(t_ns));
  T.translation() -= start_w_;
  return T;
}

Trajectory SyntheticScene::truthAt(const Trajectory& est) const {
  Trajectory gt;
  gt.reserve(est.size());
  for (const StampedPose& p : est) gt.push_back(StampedPose{p.t_ns, poseAt(p.t_ns)});
  return gt;
}

}  // namespace omnilivo::testing_lio
