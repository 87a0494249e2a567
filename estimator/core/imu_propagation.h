#pragma once
// Forward IMU propagation of the nominal state and the error-state covariance (FAST-LIO Sec.
// III-C; paper Alg. 1 line 1: x̂^-, P^-).
//
// Input model: over the interval between two consecutive samples the raw reading is held at
// their mean (FAST-LIO's "midpoint" of measurements, a zero-order hold of the mean). Before the
// first sample / after the last one the nearest sample is held (counted as extrapolation). With
// w = (gyro - b_g) dt, a = accel - b_a and the mid-step rotation R_m = R Exp(w / 2):
//   R' = R Exp(w),  a_w = R_m a + g,  v' = v + a_w dt,  p' = p + v dt + a_w dt^2 / 2,
//   b_g, b_a, g and every tau_c constant.
// R_m makes the step second-order accurate when the body rotates during dt (FAST-LIO's Euler
// step uses R). The error state is x = x̂ [+] dx (state.h, right perturbation of R), and
// dx' = F dx + G n with the blocks of transitionMatrix() (exposure blocks identity). Noise from
// Kalibr continuous-time densities: discrete white noise on the held reading with variance
// density^2 / dt (gyro, accel), random walks density^2 * dt (b_g, b_a, optionally tau_c,
// absolute or relative to tau_c).
// P <- F P F^T + Q, kept exactly symmetric.

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/imu_data.h"
#include "estimator/core/imu_trajectory.h"
#include "estimator/core/state.h"

namespace omnilivo {

/// Kalibr-style continuous-time noise densities (the names of rig.h's ImuCalib).
struct ImuNoise {
  double gyroscope_noise_density = 1.7e-4;      // rad/s/sqrt(Hz)
  double accelerometer_noise_density = 2.0e-3;  // m/s^2/sqrt(Hz)
  double gyroscope_random_walk = 2.0e-5;        // rad/s^2/sqrt(Hz)
  double accelerometer_random_walk = 3.0e-3;    // m/s^3/sqrt(Hz)
  double tau_random_walk = 0.0;  // per camera inverse exposure, 1/sqrt(s); 0: tau constant
  // true: tau_random_walk is relative (a random walk of log tau: Var(d tau) = (rw tau)^2 dt, at
  // the tau before the step); false: absolute (Var(d tau) = rw^2 dt).
  bool tau_random_walk_relative = false;
};

struct PropagationConfig {
  ImuNoise noise;
  int64_t max_step_ns = 10'000'000;       // longer intervals are integrated in equal sub-steps
  int64_t gap_threshold_ns = 50'000'000;  // intervals longer than this are counted as gaps
};

/// What one propagateTo() call did. ok == false: nothing was changed (see message).
struct PropagationReport {
  bool ok = false;
  std::string message;
  int steps = 0;                      // integration steps (each with its F and Q)
  int samples_used = 0;               // samples that defined the input of some step
  int samples_non_finite = 0;         // skipped: NaN/inf reading or stamp
  int samples_unordered = 0;          // skipped: stamp not after the previous accepted one
  int64_t extrapolated_start_ns = 0;  // time before the first sample (first sample held)
  int64_t extrapolated_end_ns = 0;    // time after the last sample (last sample held)
  int gaps = 0;                       // intervals longer than gap_threshold_ns
  int64_t max_interval_ns = 0;        // longest interval integrated with one held input
};

/// The nominal step over dt seconds with the raw reading (gyro_b, accel_b) held.
NavState propagateNominal(const NavState& x, const Eigen::Vector3d& gyro_b,
                          const Eigen::Vector3d& accel_b, double dt);

/// F = d dx' / d dx (layout.dim() square) of that step at x.
Eigen::MatrixXd transitionMatrix(const NavState& x, const Eigen::Vector3d& gyro_b,
                                 const Eigen::Vector3d& accel_b, double dt,
                                 const StateLayout& layout);

/// Q = G_g G_g^T sg^2/dt + G_a G_a^T sa^2/dt + random walks (layout.dim() square), with G_g,
/// G_a = d x' / d (gyro_b, accel_b) of the step (the reading noise enters like the biases).
Eigen::MatrixXd processNoise(const NavState& x, const Eigen::Vector3d& gyro_b,
                             const Eigen::Vector3d& accel_b, double dt, const StateLayout& layout,
                             const ImuNoise& noise);

/// One step: x <- propagateNominal, P <- F P F^T + Q (symmetrised), x.t_ns += dt_ns. `cross`
/// (layout.dim() rows, any columns), when given, is the covariance of the error state with
/// constant parameters (lidar/update/map_epochs.h's anchors): cross <- F cross.
void propagateStep(NavState& x, Eigen::MatrixXd& P, const Eigen::Vector3d& gyro_b,
                   const Eigen::Vector3d& accel_b, int64_t dt_ns, const StateLayout& layout,
                   const ImuNoise& noise, Eigen::MatrixXd* cross = nullptr);

/// Propagates (x, P) from x.t_ns to t_target_ns (e.g. the packet's trigger time) through the
/// samples (any order of stamps is tolerated: non-increasing and non-finite ones are skipped
/// and counted). The interval holding t_target_ns is split there; the next call, given the same
/// bracketing samples (as MeasurementPacket carries them), continues with the same held input.
/// If `trajectory` is given it receives the pose at x.t_ns, at every step boundary and at
/// t_target_ns, each with the input held after it (for undistortion). `cross` as in
/// propagateStep. Fails without touching x, P (and cross) when t_target_ns < x.t_ns, sizes do
/// not match the layout, or no sample is usable.
PropagationReport propagateTo(NavState& x, Eigen::MatrixXd& P, const std::vector<ImuData>& imu,
                              int64_t t_target_ns, const StateLayout& layout,
                              const PropagationConfig& config = {},
                              ImuTrajectory* trajectory = nullptr,
                              Eigen::MatrixXd* cross = nullptr);

/// The same for ImuSample (estimator/types/measurement.h) or any type with t_ns, gyro_b, accel_b.
template <typename Sample, typename = std::enable_if_t<!std::is_same_v<Sample, ImuData>>>
PropagationReport propagateTo(NavState& x, Eigen::MatrixXd& P, const std::vector<Sample>& imu,
                              int64_t t_target_ns, const StateLayout& layout,
                              const PropagationConfig& config = {},
                              ImuTrajectory* trajectory = nullptr,
                              Eigen::MatrixXd* cross = nullptr) {
  return propagateTo(x, P, toImuData(imu), t_target_ns, layout, config, trajectory, cross);
}

}  // namespace omnilivo
