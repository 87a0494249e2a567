// Synthetic IMU: noise-free samples integrate back to the trajectory; white noise and bias
// random walk have the Kalibr discrete standard deviations; same seed gives identical samples.
#include <cmath>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>
#include <Eigen/Dense>  // so3::normalize uses determinant()

#include "estimator/core/so3.h"
#include "sim/motion/imu_sim.h"
#include "sim/motion/trajectory_walk.h"
#include "tests/sim/motion/motion_gen.h"

namespace omnilivo {
namespace {

using motion_test::real;

/// A few seconds of walking with fast yaw turns and shake, from a random seed.
SplineTrajectory shakyTurningWalk(uint64_t seed, double duration_s) {
  WalkParams w;
  w.path_xy = {{0, 0}, {6, 0}, {6, 4}, {0, 4}};
  w.closed = true;
  w.static_start_s = 0.2;
  w.ramp_s = 0.5;
  w.turns = {90.0, 0.8, 1.5};
  w.shake = {0.02, 2.0, 0.02, 1.8, 0.7, 3.5};
  w.sample_dt_s = 0.05;
  return SplineTrajectory::fromWaypoints(generateWalk(w, duration_s, seed).value(), 0.05).value();
}

struct NavState {
  Eigen::Matrix3d R;
  Eigen::Vector3d v, p;
};

/// d/dt of (R, v, p) given body rate and specific force (R as a matrix; re-orthonormalised).
struct Deriv {
  Eigen::Matrix3d dR;
  Eigen::Vector3d dv, dp;
};

Deriv dynamics(const NavState& x, const ImuSample& m, const Eigen::Vector3d& g) {
  return {x.R * so3::hat(m.gyro_b), x.R * m.accel_b + g, x.v};
}

NavState add(const NavState& x, const Deriv& d, double h) {
  return {x.R + h * d.dR, x.v + h * d.dv, x.p + h * d.dp};
}

// RK4 with step h = 2 / rate: the stage values at t, t + h/2 and t + h are exact samples.
RC_GTEST_PROP(ImuSimulator, NoiseFreeSamplesIntegrateBackToTheTrajectory, ()) {
  const uint64_t seed = *rc::gen::inRange<uint64_t>(0, 1000);
  const SplineTrajectory traj = shakyTurningWalk(seed, 4.0);
  ImuSimConfig cfg;
  cfg.rate_hz = 400.0;
  cfg.noise_enabled = false;
  ImuSimulator imu(traj, cfg, seed);
  const std::vector<ImuSimSample> s = imu.generateUntil(traj.t_end());
  RC_ASSERT(s.size() >= 1000u);
  const Eigen::Vector3d g = cfg.gravity_w;
  const PoseDerivatives x0 = traj.State(0.0);
  NavState x{x0.R_w_b, x0.v_w, x0.p_w};
  const double h = 2.0 / cfg.rate_hz;
  size_t k = 0;
  for (; k + 2 < s.size(); k += 2) {
    const Deriv k1 = dynamics(x, s[k].sample, g);
    const Deriv k2 = dynamics(add(x, k1, h / 2), s[k + 1].sample, g);
    const Deriv k3 = dynamics(add(x, k2, h / 2), s[k + 1].sample, g);
    const Deriv k4 = dynamics(add(x, k3, h), s[k + 2].sample, g);
    x.R += h / 6 * (k1.dR + 2 * k2.dR + 2 * k3.dR + k4.dR);
    x.v += h / 6 * (k1.dv + 2 * k2.dv + 2 * k3.dv + k4.dv);
    x.p += h / 6 * (k1.dp + 2 * k2.dp + 2 * k3.dp + k4.dp);
    x.R = so3::normalize(x.R);
  }
  const PoseDerivatives truth = traj.State(static_cast<double>(s[k].sample.t_ns) * 1e-9);
  // After ~4 s of 90-deg turns and shake; the bounds leave a wide margin over RK4's error.
  RC_ASSERT((x.p - truth.p_w).norm() < 1e-6);
  RC_ASSERT((x.v - truth.v_w).norm() < 1e-6);
  RC_ASSERT(so3::log(x.R.transpose() * truth.R_w_b).norm() < 1e-8);
}

TEST(ImuSimulator, TrueSignalAtRestIsMinusGravityInTheBody) {
  const std::vector<Waypoint> w = {waypointFromYpr(0.0, Eigen::Vector3d::Zero(), 0.4, 0.3, -0.2),
                                   waypointFromYpr(2.0, Eigen::Vector3d::Zero(), 0.4, 0.3, -0.2)};
  const SplineTrajectory traj = SplineTrajectory::fromWaypoints(w, 0.1).value();
  const PoseDerivatives x = traj.State(1.0);
  const ImuSample m = trueImuSignal(x, Eigen::Vector3d(0, 0, -9.81), 0);
  EXPECT_LT((m.accel_b - x.R_w_b.transpose() * Eigen::Vector3d(0, 0, 9.81)).norm(), 1e-9);
  EXPECT_LT(m.gyro_b.norm(), 1e-9);
}

/// White noise is measured minus truth minus the reported bias.
RC_GTEST_PROP(ImuSimulator, WhiteNoiseStdMatchesDensityOverSqrtDt, ()) {
  ImuSimConfig cfg;
  cfg.rate_hz = real(50.0, 1000.0);
  cfg.gyroscope_noise_density = real(1e-4, 1e-2);
  cfg.accelerometer_noise_density = real(1e-3, 1e-1);
  cfg.gyroscope_random_walk = real(0.0, 1e-3);
  cfg.accelerometer_random_walk = real(0.0, 1e-2);
  const int n = 4000;
  const double span = n / cfg.rate_hz;
  const SplineTrajectory traj = SplineTrajectory::fromWaypoints(
                                    {waypointFromYpr(0, Eigen::Vector3d::Zero(), 0.3, 0.1, 0),
                                     waypointFromYpr(span, Eigen::Vector3d(1, 2, 0), 0.6, 0, 0.1)},
                                    1.0)
                                    .value();
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  ImuSimulator imu(traj, cfg, seed);
  Eigen::Array3d sum_g = Eigen::Array3d::Zero(), sum_a = sum_g, sq_g = sum_g, sq_a = sum_g;
  Eigen::Array3d sq_bg = sum_g, sq_ba = sum_g;
  std::optional<ImuSimSample> prev;
  int count = 0, walk_count = 0;
  for (std::optional<ImuSimSample> s = imu.next(); s && count < n; s = imu.next(), ++count) {
    const ImuSample truth = trueImuSignal(traj.stateAtNs(s->sample.t_ns), cfg.gravity_w, 0);
    const Eigen::Array3d eg = (s->sample.gyro_b - truth.gyro_b - s->gyro_bias).array();
    const Eigen::Array3d ea = (s->sample.accel_b - truth.accel_b - s->accel_bias).array();
    sum_g += eg;
    sq_g += eg * eg;
    sum_a += ea;
    sq_a += ea * ea;
    if (prev) {
      sq_bg += (s->gyro_bias - prev->gyro_bias).array().square();
      sq_ba += (s->accel_bias - prev->accel_bias).array().square();
      ++walk_count;
    }
    prev = s;
  }
  RC_ASSERT(count >= n - 1);
  const double dt = 1.0 / cfg.rate_hz;
  const double sg = cfg.gyroscope_noise_density / std::sqrt(dt);
  const double sa = cfg.accelerometer_noise_density / std::sqrt(dt);
  // Sample std of n Gaussians has relative standard error 1/sqrt(2n) = 1.1%; allow 5 sigma.
  const double tol = 5.0 / std::sqrt(2.0 * count);
  for (int i = 0; i < 3; ++i) {
    const double std_g = std::sqrt(sq_g[i] / count - std::pow(sum_g[i] / count, 2));
    const double std_a = std::sqrt(sq_a[i] / count - std::pow(sum_a[i] / count, 2));
    RC_ASSERT(std::abs(std_g / sg - 1.0) < tol);
    RC_ASSERT(std::abs(std_a / sa - 1.0) < tol);
    // Bias increments: zero-mean with std rw * sqrt(dt) (RMS checked, same tolerance).
    const double wg = cfg.gyroscope_random_walk * std::sqrt(dt);
    const double wa = cfg.accelerometer_random_walk * std::sqrt(dt);
    RC_ASSERT(std::abs(std::sqrt(sq_bg[i] / walk_count) - wg) <= tol * wg + 1e-15);
    RC_ASSERT(std::abs(std::sqrt(sq_ba[i] / walk_count) - wa) <= tol * wa + 1e-15);
  }
}

RC_GTEST_PROP(ImuSimulator, SameSeedGivesIdenticalSamples, ()) {
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  const SplineTrajectory traj = shakyTurningWalk(3, 2.0);
  ImuSimConfig cfg;
  cfg.initial_gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.003);
  ImuSimulator a(traj, cfg, seed), b(traj, cfg, seed), c(traj, cfg, seed + 1);
  const std::vector<ImuSimSample> sa = a.generateUntil(2.0), sb = b.generateUntil(2.0);
  const std::vector<ImuSimSample> sc = c.generateUntil(2.0);
  RC_ASSERT(sa.size() == sb.size());
  RC_ASSERT(sa.size() == 401u);  // 200 Hz on [0, 2] s
  bool any_different = false;
  for (size_t i = 0; i < sa.size(); ++i) {
    RC_ASSERT(sa[i].sample.t_ns == sb[i].sample.t_ns);
    RC_ASSERT(sa[i].sample.gyro_b == sb[i].sample.gyro_b);
    RC_ASSERT(sa[i].sample.accel_b == sb[i].sample.accel_b);
    RC_ASSERT(sa[i].gyro_bias == sb[i].gyro_bias);
    RC_ASSERT(sa[i].accel_bias == sb[i].accel_bias);
    any_different = any_different || sa[i].sample.gyro_b != sc[i].sample.gyro_b;
  }
  RC_ASSERT(any_different);
  RC_ASSERT(sa.front().gyro_bias == cfg.initial_gyro_bias);
}

TEST(ImuSimulator, StampsFollowTheRateAndOffset) {
  const SplineTrajectory traj = shakyTurningWalk(1, 1.0);
  ImuSimConfig cfg;
  ImuSimulator imu(traj, cfg, 5, 1'000'000'000);
  const std::vector<ImuSimSample> s = imu.generateUntil(1.0);
  ASSERT_EQ(s.size(), 201u);
  EXPECT_EQ(s[0].sample.t_ns, 1'000'000'000);
  EXPECT_EQ(s[200].sample.t_ns, 2'000'000'000);
  EXPECT_EQ(s[1].sample.t_ns - s[0].sample.t_ns, 5'000'000);
  EXPECT_FALSE(imu.next().has_value());
}

}  // namespace
}  // namespace omnilivo
