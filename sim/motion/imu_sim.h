#pragma once
// Synthetic IMU on a SplineTrajectory. True signals (body = IMU frame B):
//   gyro_b  = omega_b
//   accel_b = R_w_b^T (a_w - g_w),  g_w = (0, 0, -9.81)
// Kalibr's discrete noise model at sample period dt = 1 / rate_hz:
//   measurement = truth + bias + sigma_d * n,  sigma_d = noise_density / sqrt(dt)
//   bias_{k+1}  = bias_k + random_walk * sqrt(dt) * n'          (n, n' ~ N(0, I))
// One seeded std::mt19937_64 per simulator: the same seed gives identical samples.

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "estimator/types/measurement.h"
#include "sim/motion/trajectory.h"

namespace omnilivo {

struct ImuSimConfig {
  double rate_hz = 200.0;
  // Kalibr names and units (continuous-time densities), as in ImuCalib (estimator/types/rig.h).
  double gyroscope_noise_density = 1.7e-4;                       // rad/s/sqrt(Hz)
  double gyroscope_random_walk = 2.0e-5;                         // rad/s^2/sqrt(Hz)
  double accelerometer_noise_density = 2.0e-3;                   // m/s^2/sqrt(Hz)
  double accelerometer_random_walk = 3.0e-3;                     // m/s^3/sqrt(Hz)
  Eigen::Vector3d initial_gyro_bias = Eigen::Vector3d::Zero();   // rad/s
  Eigen::Vector3d initial_accel_bias = Eigen::Vector3d::Zero();  // m/s^2
  Eigen::Vector3d gravity_w = Eigen::Vector3d(0.0, 0.0, -9.81);
  bool noise_enabled = true;  // false: truth + (constant) initial biases only
};

/// Noise-free specific force and angular rate of a trajectory state.
ImuSample trueImuSignal(const PoseDerivatives& state, const Eigen::Vector3d& gravity_w,
                        int64_t t_ns);

/// One emitted sample with the biases that were added to it.
struct ImuSimSample {
  ImuSample sample;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();
};

/// Streams samples at t_k = t_begin + k / rate_hz over the trajectory's valid range. Sample
/// stamps are t_ns = round(t_k * 1e9) + time_offset_ns. Keeps a reference to the trajectory,
/// which must outlive it. A non-positive rate gives no samples.
class ImuSimulator {
 public:
  ImuSimulator(const SplineTrajectory& trajectory, const ImuSimConfig& config, uint64_t seed,
               int64_t time_offset_ns = 0);

  /// The next sample, or nullopt past the trajectory's end.
  std::optional<ImuSimSample> next();
  /// All remaining samples with t_k <= t_end_s (trajectory seconds).
  std::vector<ImuSimSample> generateUntil(double t_end_s);

 private:
  const SplineTrajectory& trajectory_;
  ImuSimConfig config_;
  int64_t time_offset_ns_;
  std::mt19937_64 rng_;
  int64_t k_ = 0;
  Eigen::Vector3d bg_, ba_;
};

}  // namespace omnilivo
