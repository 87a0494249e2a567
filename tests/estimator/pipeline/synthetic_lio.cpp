#include "synthetic_lio.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <random>

namespace omnilivo::testing_lio {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kGravity_w(0.0, 0.0, -9.81);
const Eigen::Vector3d kStart_w(0.0, 0.0, 1.2);  // body position while static

struct Box {
  Eigen::Vector3d lo, hi;
};
// The room (seen from inside) and two boxes standing in it (seen from outside).
const Box kRoom{{-4.0, -4.0, 0.0}, {6.0, 4.0, 3.0}};
const Box kBoxes[] = {{{3.5, 1.5, 0.0}, {4.2, 2.2, 3.0}}, {{-2.0, -3.0, 0.0}, {-1.0, -2.0, 0.8}}};

/// Quintic smoothstep from 0 (tau <= 0) to 1 (tau >= T) with its first two derivatives.
void envelope(double tau, double T, double* e, double* de, double* dde) {
  if (tau <= 0.0) {
    *e = *de = *dde = 0.0;
    return;
  }
  if (tau >= T) {
    *e = 1.0;
    *de = *dde = 0.0;
    return;
  }
  const double u = tau / T;
  *e = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  *de = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
  *dde = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
}

Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }

/// Entry distance of a ray into an axis-aligned box from outside (slab test); inf if missed.
double hitBoxOutside(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d(a)) < 1e-12) {
      if (o(a) < b.lo(a) || o(a) > b.hi(a)) return std::numeric_limits<double>::infinity();
      continue;
    }
    double t1 = (b.lo(a) - o(a)) / d(a);
    double t2 = (b.hi(a) - o(a)) / d(a);
    if (t1 > t2) std::swap(t1, t2);
    t_near = std::max(t_near, t1);
    t_far = std::min(t_far, t2);
  }
  if (t_near > t_far || t_near <= 0.0) return std::numeric_limits<double>::infinity();
  return t_near;
}

/// Exit distance of a ray from inside a box.
double hitBoxInside(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (d(a) > 1e-12) t = std::min(t, (b.hi(a) - o(a)) / d(a));
    if (d(a) < -1e-12) t = std::min(t, (b.lo(a) - o(a)) / d(a));
  }
  return t;
}

}  // namespace

double SyntheticLio::castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w) {
  double t = hitBoxInside(kRoom, o_w, d_w);
  for (const Box& b : kBoxes) t = std::min(t, hitBoxOutside(b, o_w, d_w));
  return std::isfinite(t) && t > 0.0 ? t : -1.0;
}

MotionSample SyntheticLio::motionAtSeconds(double t) const {
  const double tau = t - options_.static_s;
  double e, de, dde;
  envelope(tau, 1.5, &e, &de, &dde);
  // Translation: p = p0 + e(tau) q(tau).
  const Eigen::Vector3d A(1.5, 1.0, 0.2), w(0.8, 1.1, 1.7);
  const double tt = std::max(tau, 0.0);
  const Eigen::Vector3d q(A.x() * (1.0 - std::cos(w.x() * tt)), A.y() * std::sin(w.y() * tt),
                          A.z() * std::sin(w.z() * tt));
  const Eigen::Vector3d dq(A.x() * w.x() * std::sin(w.x() * tt),
                           A.y() * w.y() * std::cos(w.y() * tt),
                           A.z() * w.z() * std::cos(w.z() * tt));
  const Eigen::Vector3d ddq(A.x() * w.x() * w.x() * std::cos(w.x() * tt),
                            -A.y() * w.y() * w.y() * std::sin(w.y() * tt),
                            -A.z() * w.z() * w.z() * std::sin(w.z() * tt));
  MotionSample m;
  m.p_w = kStart_w + e * q;
  m.v_w = de * q + e * dq;
  m.a_w = dde * q + 2.0 * de * dq + e * ddq;
  // Rotation: R = Rz(yaw) Ry(pitch) Rx(roll), each angle e(tau) * amp * sin(freq tau).
  auto angle = [&](double amp, double freq, double* a, double* da) {
    *a = e * amp * std::sin(freq * tt);
    *da = de * amp * std::sin(freq * tt) + e * amp * freq * std::cos(freq * tt);
  };
  double yaw, dyaw, pitch, dpitch, roll, droll;
  angle(0.6, 0.9, &yaw, &dyaw);
  angle(0.15, 1.3, &pitch, &dpitch);
  angle(0.1, 1.6, &roll, &droll);
  m.R_w_b = rotZ(yaw) * rotY(pitch) * rotX(roll);
  // Body rate of ZYX Euler angles.
  m.omega_b = Eigen::Vector3d(droll - dyaw * std::sin(pitch),
                              dpitch * std::cos(roll) + dyaw * std::sin(roll) * std::cos(pitch),
                              -dpitch * std::sin(roll) + dyaw * std::cos(roll) * std::cos(pitch));
  return m;
}

MotionSample SyntheticLio::motionAt(int64_t t_ns) const {
  return motionAtSeconds(static_cast<double>(t_ns - options_.t0_ns) * 1e-9);
}

Eigen::Isometry3d SyntheticLio::poseAt(int64_t t_ns, bool relative_to_start) const {
  const MotionSample m = motionAt(t_ns);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m.R_w_b;
  T.translation() = relative_to_start ? Eigen::Vector3d(m.p_w - kStart_w) : m.p_w;
  return T;
}

Trajectory SyntheticLio::truthAt(const Trajectory& est) const {
  Trajectory gt;
  for (const StampedPose& p : est) gt.push_back(StampedPose{p.t_ns, poseAt(p.t_ns)});
  return gt;
}

SyntheticLio::SyntheticLio(const SyntheticLioOptions& options) : options_(options) {
  // Rig: LiDAR 10 cm above the IMU, slightly rotated; Kalibr densities matching the noise.
  rig_.lidar.type = LidarType::kLivoxCustom;
  rig_.lidar.T_b_l = Eigen::Isometry3d::Identity();
  rig_.lidar.T_b_l.linear() = rotZ(3.0 * kPi / 180.0) * rotY(-2.0 * kPi / 180.0);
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
    const MotionSample m = motionAt(t);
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
  const double sin_lo = std::sin(-50.0 * kPi / 180.0), sin_hi = std::sin(60.0 * kPi / 180.0);
  for (int64_t k = 0; (k + 1) * scan_ns <= duration_ns; ++k) {
    LidarScan scan;
    scan.t_ns = options.t0_ns + k * scan_ns;
    scan.points.reserve(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const int64_t offset = i * point_dt_ns;
      // A non-repetitive pattern (two golden-ratio sequences) over elevation [-50, 60] deg.
      const double g = static_cast<double>(k * n + i);
      const double az = 2.0 * kPi * std::fmod(g * 0.6180339887498949, 1.0);
      const double sin_el = sin_lo + (sin_hi - sin_lo) * std::fmod(g * 0.7548776662466927, 1.0);
      const double cos_el = std::sqrt(1.0 - sin_el * sin_el);
      const Eigen::Vector3d d_l(cos_el * std::cos(az), cos_el * std::sin(az), sin_el);
      const Eigen::Isometry3d T_w_b = poseAt(scan.t_ns + offset, /*relative_to_start=*/false);
      const Eigen::Isometry3d T_w_l = T_w_b * T_b_l;
      const double range = castRay(T_w_l.translation(), T_w_l.linear() * d_l);
      if (range <= 0.0) continue;
      LidarPoint p;
      p.p_l = ((range + options.range_noise_m * normal(rng_lidar)) * d_l).cast<float>();
      p.intensity = static_cast<float>(50.0 + 10.0 * std::fmod(g, 7.0));
      p.t_offset_ns = offset;
      p.ring = static_cast<uint8_t>(i % 4);
      scan.points.push_back(p);
    }
    const int64_t arrival = scan.t_ns + (n - 1) * point_dt_ns;
    timed.emplace_back(arrival, std::move(scan));
  }
  std::stable_sort(timed.begin(), timed.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  stream_.reserve(timed.size());
  for (auto& [t, m] : timed) stream_.push_back(std::move(m));
}

std::vector<LidarScan> SyntheticLio::scans() const {
  std::vector<LidarScan> out;
  for (const SensorMeasurement& m : stream_) {
    if (const auto* s = std::get_if<LidarScan>(&m)) out.push_back(*s);
  }
  return out;
}

std::vector<ImuSample> SyntheticLio::imu() const {
  std::vector<ImuSample> out;
  for (const SensorMeasurement& m : stream_) {
    if (const auto* s = std::get_if<ImuSample>(&m)) out.push_back(*s);
  }
  return out;
}

MeasurementSource sourceOf(const std::vector<SensorMeasurement>& stream) {
  auto next = std::make_shared<size_t>(0);
  return [&stream, next](SensorMeasurement& m) {
    if (*next >= stream.size()) return false;
    m = stream[(*next)++];
    return true;
  };
}

}  // namespace omnilivo::testing_lio
