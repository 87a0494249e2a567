// IMU forward propagation (estimator/core/imu_propagation.h): the error-state transition F and
// the noise mapping against numerics, the nominal integration against a closed-form motion, the
// splitting at arbitrary target times and the handling of bad input.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <limits>
#include <sstream>

#include "estimator/core/imu_propagation.h"
#include "tests/core/filter/filter_test_util.h"

namespace omnilivo {
namespace {

using test::checkClose;
using test::genUniform;
using test::genVector;

// F = d((x [+] d) propagated) [-] (x propagated) / dd, every block (rotation, position,
// velocity, both biases, gravity, exposures) against central differences.
RC_GTEST_PROP(ImuPropagation, TransitionMatrixMatchesNumericDifferentiation, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  const NavState x = test::genNavState(num_cameras);
  const Eigen::Vector3d gyro = genVector(-3, 3);
  const Eigen::Vector3d accel = genVector(-20, 20);
  const double dt = *genUniform(1e-3, 0.1);
  const NavState y = propagateNominal(x, gyro, accel, dt);
  const auto g = [&](const Eigen::VectorXd& d) {
    return boxminus(propagateNominal(boxplus(x, d, layout), gyro, accel, dt), y, layout);
  };
  const Eigen::MatrixXd F_num = test::numericJacobianDyn(g, layout.dim());
  const Eigen::MatrixXd F = transitionMatrix(x, gyro, accel, dt, layout);
  RC_ASSERT(F.rows() == layout.dim());
  checkClose(F, F_num, 1e-8, 1e-6, "F");
}

// Q = G_g (sg^2/dt) G_g^T + G_a (sa^2/dt) G_a^T + random walks, with G_* the numeric derivative
// of the step with respect to the readings.
RC_GTEST_PROP(ImuPropagation, ProcessNoiseMatchesNumericNoiseJacobians, ()) {
  const int num_cameras = *rc::gen::inRange(0, 3);
  const StateLayout layout(num_cameras);
  NavState x = test::genNavState(num_cameras);
  // G does not depend on p, v; zero them so that the numeric position rows (~dt^2) are not lost
  // in the rounding of |p| ~ 10 m.
  x.p_w.setZero();
  x.v_w.setZero();
  const Eigen::Vector3d gyro = genVector(-3, 3);
  const Eigen::Vector3d accel = genVector(-20, 20);
  const double dt = *genUniform(1e-3, 0.05);
  ImuNoise noise;
  noise.gyroscope_noise_density = *genUniform(1e-4, 1e-2);
  noise.accelerometer_noise_density = *genUniform(1e-3, 1e-1);
  noise.gyroscope_random_walk = *genUniform(1e-6, 1e-3);
  noise.accelerometer_random_walk = *genUniform(1e-5, 1e-2);
  noise.tau_random_walk = *genUniform(0, 0.1);
  noise.tau_random_walk_relative = *rc::gen::arbitrary<bool>();
  const NavState y = propagateNominal(x, gyro, accel, dt);
  const auto by_gyro = [&](const Eigen::VectorXd& d) {
    return boxminus(propagateNominal(x, gyro + d, accel, dt), y, layout);
  };
  const auto by_accel = [&](const Eigen::VectorXd& d) {
    return boxminus(propagateNominal(x, gyro, accel + d, dt), y, layout);
  };
  const Eigen::MatrixXd G_g = test::numericJacobianDyn(by_gyro, 3, 1e-5);
  const Eigen::MatrixXd G_a = test::numericJacobianDyn(by_accel, 3, 1e-5);
  Eigen::MatrixXd Q_expected =
      G_g * G_g.transpose() * (std::pow(noise.gyroscope_noise_density, 2) / dt) +
      G_a * G_a.transpose() * (std::pow(noise.accelerometer_noise_density, 2) / dt);
  for (int i = 0; i < 3; ++i) {
    Q_expected(layout.bg().offset + i, layout.bg().offset + i) +=
        std::pow(noise.gyroscope_random_walk, 2) * dt;
    Q_expected(layout.ba().offset + i, layout.ba().offset + i) +=
        std::pow(noise.accelerometer_random_walk, 2) * dt;
  }
  for (int c = 0; c < num_cameras; ++c) {
    // Relative: the random walk of log tau, d tau = tau d log tau.
    const double scale = noise.tau_random_walk_relative ? x.tau[static_cast<size_t>(c)] : 1.0;
    Q_expected(layout.tau(c).offset, layout.tau(c).offset) +=
        std::pow(noise.tau_random_walk * scale, 2) * dt;
  }
  // The numeric G carries ~1e-10 absolute rounding error (Log and boxminus at h = 1e-5), so
  // each entry is compared relative to the scale of its row and column: sqrt(Q_ii Q_jj).
  const Eigen::MatrixXd Q = processNoise(x, gyro, accel, dt, layout, noise);
  for (int i = 0; i < Q.rows(); ++i) {
    for (int j = 0; j < Q.cols(); ++j) {
      const double scale = std::sqrt(Q_expected(i, i) * Q_expected(j, j));
      if (std::abs(Q(i, j) - Q_expected(i, j)) > 1e-5 * scale + 1e-300) {
        std::ostringstream os;
        os.precision(17);
        os << "Q(" << layout.nameOf(i) << ", " << layout.nameOf(j) << ") = " << Q(i, j)
           << ", numeric " << Q_expected(i, j);
        RC_FAIL(os.str());
      }
    }
  }
}

// propagateStep is P <- F P F^T + Q on every block, exactly symmetric.
RC_GTEST_PROP(ImuPropagation, StepIsFPFtPlusQ, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  NavState x = test::genNavState(num_cameras);
  const Eigen::Vector3d gyro = genVector(-3, 3);
  const Eigen::Vector3d accel = genVector(-20, 20);
  const int64_t dt_ns = *rc::gen::inRange<int64_t>(100'000, 20'000'000);
  const double dt = 1e-9 * static_cast<double>(dt_ns);
  ImuNoise noise;
  noise.tau_random_walk = 0.01;
  Eigen::MatrixXd P = test::genSpd(layout.dim(), 1e-6, 1.0);
  const Eigen::MatrixXd F = transitionMatrix(x, gyro, accel, dt, layout);
  const Eigen::MatrixXd Q = processNoise(x, gyro, accel, dt, layout, noise);
  const Eigen::MatrixXd expected = F * P * F.transpose() + Q;
  const NavState x_expected = propagateNominal(x, gyro, accel, dt);
  const int64_t t0 = x.t_ns;
  propagateStep(x, P, gyro, accel, dt_ns, layout, noise);
  RC_ASSERT(P == P.transpose());
  checkClose(P, expected, 1e-13, 1e-10, "P");
  RC_ASSERT(x.t_ns == t0 + dt_ns);
  RC_ASSERT((x.p_w - x_expected.p_w).norm() < 1e-12);
}

// Noise-free readings of a constant body rate and specific force, integrated packet by packet
// to targets between samples, reach the closed-form state. The mid-step rotation makes the
// error O(dt^2); FAST-LIO's Euler step (R at the start of the step) misses the bound by far.
RC_GTEST_PROP(ImuPropagation, NoiseFreeConstantTwistReachesClosedForm, ()) {
  test::ConstantTwistMotion motion;
  motion.R0 = *test::genRotation();
  motion.p0 = genVector(-5, 5);
  motion.v0 = genVector(-3, 3);
  motion.omega_b = genVector(-1.2, 1.2);
  motion.f_b = genVector(-3, 3) + motion.R0.transpose() * Eigen::Vector3d(0, 0, 9.81);
  motion.t0_ns = *rc::gen::inRange<int64_t>(0, 1'000'000'000);
  const Eigen::Vector3d bg = genVector(-0.05, 0.05);
  const Eigen::Vector3d ba = genVector(-0.3, 0.3);
  const int64_t period = 5'000'000;  // 200 Hz
  const int64_t phase = *rc::gen::inRange<int64_t>(0, period);
  const auto imu =
      motion.samples(motion.t0_ns - phase, motion.t0_ns + 2'100'000'000, period, bg, ba);

  const StateLayout layout(2);
  NavState x = motion.at(motion.t0_ns);
  x.bg = bg;
  x.ba = ba;
  x.tau = {1.0, 1.0};
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim()) * 1e-4;
  // Ten "packets" ending at random times between samples, each given its bracketing samples.
  int64_t t = motion.t0_ns;
  for (int k = 1; k <= 10; ++k) {
    const int64_t target = motion.t0_ns + 200'000'000 * k - *rc::gen::inRange<int64_t>(0, period);
    std::vector<ImuData> packet;
    for (size_t i = 0; i < imu.size(); ++i) {
      const bool inside = imu[i].t_ns > t && imu[i].t_ns <= target;
      const bool before = i + 1 < imu.size() && imu[i].t_ns <= t && imu[i + 1].t_ns > t;
      const bool after = i > 0 && imu[i].t_ns >= target && imu[i - 1].t_ns < target;
      if (inside || before || after) packet.push_back(imu[i]);
    }
    const PropagationReport report = propagateTo(x, P, packet, target, layout);
    RC_ASSERT(report.ok);
    RC_ASSERT(report.extrapolated_start_ns == 0);
    RC_ASSERT(report.extrapolated_end_ns == 0);
    RC_ASSERT(x.t_ns == target);
    t = target;
  }
  const NavState truth = motion.at(t);
  const double rot_err = so3::boxminus(x.R_w_b, truth.R_w_b).norm();
  const double vel_err = (x.v_w - truth.v_w).norm();
  const double pos_err = (x.p_w - truth.p_w).norm();
  RC_ASSERT(rot_err < 1e-9);
  RC_ASSERT(vel_err < 5e-5);
  RC_ASSERT(pos_err < 5e-5);
  RC_ASSERT((x.bg - bg).norm() == 0.0);
  RC_ASSERT(P == P.transpose());
}

TEST(ImuPropagation, SplitsTheIntervalAtTheTargetAndRecordsTheTrajectory) {
  const StateLayout layout(0);
  NavState x;
  x.t_ns = 1'000'000;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  std::vector<ImuData> imu;
  for (int i = 0; i < 5; ++i) {
    imu.push_back(
        ImuData{i * 5'000'000, Eigen::Vector3d(0, 0, 0.1 * i), Eigen::Vector3d(0, 0, 9.81)});
  }
  ImuTrajectory trajectory;
  const int64_t target = 12'500'000;
  const PropagationReport report = propagateTo(x, P, imu, target, layout, {}, &trajectory);
  ASSERT_TRUE(report.ok) << report.message;
  EXPECT_EQ(x.t_ns, target);
  // Steps [1, 5], [5, 10], [10, 12.5] ms; poses at their starts and at the target.
  EXPECT_EQ(report.steps, 3);
  ASSERT_EQ(trajectory.poses.size(), 4u);
  EXPECT_EQ(trajectory.poses.front().t_ns, 1'000'000);
  EXPECT_EQ(trajectory.poses[1].t_ns, 5'000'000);
  EXPECT_EQ(trajectory.poses.back().t_ns, target);
  // The held input of the split interval is the mean of its two samples.
  EXPECT_NEAR(trajectory.poses.back().omega_b.z(), 0.25, 1e-12);
  EXPECT_NEAR(trajectory.poses[1].omega_b.z(), 0.15, 1e-12);
  EXPECT_EQ(report.samples_used, 4);
  EXPECT_EQ(report.extrapolated_start_ns, 0);
  EXPECT_EQ(report.extrapolated_end_ns, 0);
  // The poses reproduce each other: pose[j] moved to pose[j+1]'s time lands on it.
  for (size_t j = 0; j + 1 < trajectory.poses.size(); ++j) {
    const ImuPose& a = trajectory.poses[j];
    const ImuPose& b = trajectory.poses[j + 1];
    const Eigen::Isometry3d T = a.after(b.t_ns - a.t_ns);
    EXPECT_LT((T.translation() - b.p_w).norm(), 1e-12);
    EXPECT_LT(so3::boxminus(T.linear(), b.R_w_b).norm(), 1e-12);
  }
  // A level body at rest stays at rest: specific force cancels gravity.
  EXPECT_LT(x.v_w.norm(), 1e-12);
}

TEST(ImuPropagation, LongIntervalsAreSubdividedAndCountedAsGaps) {
  const StateLayout layout(0);
  NavState x;
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(layout.dim(), layout.dim());
  const std::vector<ImuData> imu = {
      {0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)},
      {100'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)}};
  PropagationConfig config;
  config.max_step_ns = 10'000'000;
  config.gap_threshold_ns = 50'000'000;
  const PropagationReport report = propagateTo(x, P, imu, 100'000'000, layout, config);
  ASSERT_TRUE(report.ok);
  EXPECT_EQ(report.steps, 10);
  EXPECT_EQ(report.gaps, 1);
  EXPECT_EQ(report.max_interval_ns, 100'000'000);
  EXPECT_GT(P(layout.vel().offset, layout.vel().offset), 0.0);
}

TEST(ImuPropagation, ExtrapolatesBeyondTheSamplesAndCountsIt) {
  const StateLayout layout(1);
  NavState x;
  x.t_ns = 0;
  x.tau = {1.0};
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim()) * 1e-3;
  const std::vector<ImuData> imu = {
      {2'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)},
      {7'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)}};
  const PropagationReport report = propagateTo(x, P, imu, 10'000'000, layout);
  ASSERT_TRUE(report.ok);
  EXPECT_EQ(report.extrapolated_start_ns, 2'000'000);
  EXPECT_EQ(report.extrapolated_end_ns, 3'000'000);
  EXPECT_EQ(x.t_ns, 10'000'000);
  // The exposure block is untouched without a tau random walk.
  EXPECT_DOUBLE_EQ(P(layout.tau(0).offset, layout.tau(0).offset), 1e-3);
}

TEST(ImuPropagation, BadInputIsSkippedOrRefusedWithoutChangingTheState) {
  const StateLayout layout(0);
  NavState x;
  x.t_ns = 10'000'000;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  const NavState x0 = x;
  const Eigen::MatrixXd P0 = P;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<ImuData> imu = {
      {5'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)},
      {15'000'000, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, 0, 9.81)},
      {12'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)},
      {11'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)},  // backwards
      {20'000'000, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81)}};

  PropagationReport r = propagateTo(x, P, imu, 5'000'000, layout);  // target in the past
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("before the state time"), std::string::npos);
  EXPECT_EQ(x.t_ns, x0.t_ns);
  EXPECT_EQ(P, P0);

  r = propagateTo(x, P, std::vector<ImuData>{}, 20'000'000, layout);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("no usable IMU sample"), std::string::npos);
  EXPECT_EQ(P, P0);

  Eigen::MatrixXd P_wrong = Eigen::MatrixXd::Identity(3, 3);
  r = propagateTo(x, P_wrong, imu, 20'000'000, layout);
  EXPECT_FALSE(r.ok);

  r = propagateTo(x, P, imu, 20'000'000, layout);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.samples_non_finite, 1);
  EXPECT_EQ(r.samples_unordered, 1);
  EXPECT_EQ(x.t_ns, 20'000'000);
  EXPECT_TRUE(x.p_w.allFinite());
  EXPECT_TRUE(P.allFinite());
}

}  // namespace
}  // namespace omnilivo
