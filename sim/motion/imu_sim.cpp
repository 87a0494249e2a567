#include "sim/motion/imu_sim.h"

#include <cmath>

namespace omnilivo {
namespace {

Eigen::Vector3d gaussian3(std::mt19937_64* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double x = n(*rng), y = n(*rng), z = n(*rng);  // fixed evaluation order
  return Eigen::Vector3d(x, y, z);
}

}  // namespace

ImuSample trueImuSignal(const PoseDerivatives& state, const Eigen::Vector3d& gravity_w,
                        int64_t t_ns) {
  ImuSample s;
  s.t_ns = t_ns;
  s.gyro_b = state.omega_b;
  s.accel_b = state.R_w_b.transpose() * (state.a_w - gravity_w);
  return s;
}

ImuSimulator::ImuSimulator(const SplineTrajectory& trajectory, const ImuSimConfig& config,
                           uint64_t seed, int64_t time_offset_ns)
    : trajectory_(trajectory),
      config_(config),
      time_offset_ns_(time_offset_ns),
      rng_(seed),
      bg_(config.initial_gyro_bias),
      ba_(config.initial_accel_bias) {}

std::optional<ImuSimSample> ImuSimulator::next() {
  if (!(config_.rate_hz > 0.0)) return std::nullopt;
  const double dt = 1.0 / config_.rate_hz;
  const double t = trajectory_.t_begin() + static_cast<double>(k_) * dt;
  if (t > trajectory_.t_end() + 1e-12) return std::nullopt;
  ++k_;
  const int64_t t_ns = static_cast<int64_t>(std::llround(t * 1e9)) + time_offset_ns_;
  ImuSimSample out;
  out.sample = trueImuSignal(trajectory_.State(t), config_.gravity_w, t_ns);
  out.gyro_bias = bg_;
  out.accel_bias = ba_;
  out.sample.gyro_b += bg_;
  out.sample.accel_b += ba_;
  if (config_.noise_enabled) {
    const double sqrt_dt = std::sqrt(dt);
    // Draw order is fixed (gyro white, accel white, gyro walk, accel walk) for determinism.
    out.sample.gyro_b += config_.gyroscope_noise_density / sqrt_dt * gaussian3(&rng_);
    out.sample.accel_b += config_.accelerometer_noise_density / sqrt_dt * gaussian3(&rng_);
    bg_ += config_.gyroscope_random_walk * sqrt_dt * gaussian3(&rng_);
    ba_ += config_.accelerometer_random_walk * sqrt_dt * gaussian3(&rng_);
  }
  return out;
}

std::vector<ImuSimSample> ImuSimulator::generateUntil(double t_end_s) {
  std::vector<ImuSimSample> out;
  if (!(config_.rate_hz > 0.0)) return out;
  const double dt = 1.0 / config_.rate_hz;
  while (trajectory_.t_begin() + static_cast<double>(k_) * dt <= t_end_s + 1e-12) {
    std::optional<ImuSimSample> s = next();
    if (!s) break;
    out.push_back(*s);
  }
  return out;
}

}  // namespace omnilivo
