// IMU initialisation (estimator/core/imu_init.h) on synthetic static and moving starts.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Cholesky>

#include "estimator/core/imu_init.h"
#include "tests/core/filter/filter_test_util.h"

namespace omnilivo {
namespace {

using test::genUniform;

constexpr int64_t kPeriodNs = 5'000'000;  // 200 Hz
constexpr double kGravity = 9.81;

struct Noise {
  double gyro_density = 1.7e-4;   // rad/s/sqrt(Hz)
  double accel_density = 2.0e-3;  // m/s^2/sqrt(Hz)
};

/// A static IMU with attitude R_w_b and gyro bias bg, white noise at 200 Hz, from t0 on.
std::vector<ImuData> staticSamples(const Eigen::Matrix3d& R_w_b, const Eigen::Vector3d& bg,
                                   int64_t t0_ns, int count, const Noise& noise, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double rate = 1e9 / kPeriodNs;
  const double sg = noise.gyro_density * std::sqrt(rate);
  const double sa = noise.accel_density * std::sqrt(rate);
  const Eigen::Vector3d f_b = R_w_b.transpose() * Eigen::Vector3d(0, 0, kGravity);
  std::vector<ImuData> out;
  for (int i = 0; i < count; ++i) {
    ImuData d;
    d.t_ns = t0_ns + i * kPeriodNs;
    d.gyro_b = bg + sg * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    d.accel_b = f_b + sa * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
    out.push_back(d);
  }
  return out;
}

/// A handheld-like start: the static readings plus a swaying acceleration and rotation.
std::vector<ImuData> movingSamples(int64_t t0_ns, int count, uint64_t seed) {
  std::vector<ImuData> out =
      staticSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), t0_ns, count, {}, seed);
  for (size_t i = 0; i < out.size(); ++i) {
    const double t = 1e-9 * static_cast<double>(out[i].t_ns - t0_ns);
    out[i].accel_b += Eigen::Vector3d(0.8 * std::sin(2 * M_PI * 1.3 * t), 0.0,
                                      0.6 * std::sin(2 * M_PI * 0.7 * t));
    out[i].gyro_b += Eigen::Vector3d(0.0, 0.3 * std::sin(2 * M_PI * 0.9 * t), 0.0);
  }
  return out;
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

// Gravity direction (in the body frame) and magnitude and the gyro bias are recovered from a
// noisy static window at any attitude (upside down included); yaw is 0; the accel bias is 0.
RC_GTEST_PROP(ImuInit, RecoversGravityAndGyroBiasFromAStaticWindow, ()) {
  const Eigen::Matrix3d R_true = *test::genRotation();
  const Eigen::Vector3d bg = test::genVector(-0.02, 0.02);
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  const auto samples = staticSamples(R_true, bg, 1'000'000'000, 240, {}, seed);
  ImuInitConfig config;
  ImuInitializer init(config);
  ImuInitializer::State state = ImuInitializer::State::kCollecting;
  int64_t t_done = 0;
  for (const ImuData& s : samples) {
    if (state == ImuInitializer::State::kCollecting) t_done = s.t_ns;
    state = init.push(s);
  }
  RC_ASSERT(state == ImuInitializer::State::kInitialized);
  // The first full window (>= window_s) was used.
  RC_ASSERT(t_done == samples.front().t_ns + static_cast<int64_t>(config.window_s * 1e9));
  const ImuInitResult& r = *init.result();
  RC_ASSERT(!r.used_fallback);
  // The world z axis seen from the body agrees with the true one.
  const Eigen::Vector3d up_b_true = R_true.transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d up_b = r.R_w_b.transpose() * Eigen::Vector3d::UnitZ();
  RC_ASSERT(std::acos(std::min(1.0, up_b.dot(up_b_true))) < 1e-3);
  RC_ASSERT(std::abs(r.g_w.norm() - kGravity) < 1e-2);
  RC_ASSERT(r.g_w.head<2>().norm() == 0.0);
  RC_ASSERT(r.g_w.z() < 0.0);
  RC_ASSERT((r.bg - bg).norm() < 1e-3);
  RC_ASSERT(r.ba.norm() == 0.0);
  RC_ASSERT(std::abs(yawOf(r.R_w_b)) < 1e-9 || std::abs(r.R_w_b(2, 0)) > 1.0 - 1e-9);
  RC_ASSERT((r.R_w_b.transpose() * r.R_w_b - Eigen::Matrix3d::Identity()).norm() < 1e-12);
  // The mean specific force maps to +z.
  const Eigen::Vector3d f_w = r.R_w_b * r.stillness.accel_mean;
  RC_ASSERT(f_w.head<2>().norm() < 1e-9 * f_w.norm());
  RC_ASSERT(f_w.z() > 0.0);
  // The state and its covariance.
  const StateLayout layout(2);
  const NavState x = r.toState(2);
  RC_ASSERT(x.t_ns == t_done);
  RC_ASSERT(x.tau.size() == 2u);
  const Eigen::MatrixXd P = r.covariance(layout, config.prior);
  RC_ASSERT(P.rows() == layout.dim());
  RC_ASSERT((P - P.transpose()).norm() < 1e-15);
  RC_ASSERT(test::minEigenvalue(P) > 0.0);
  // The yaw variance (about the world z) is the prior's.
  const Eigen::Matrix3d P_rot_w =
      r.R_w_b * P.block<3, 3>(layout.rot().offset, layout.rot().offset) * r.R_w_b.transpose();
  RC_ASSERT(std::abs(P_rot_w(2, 2) - std::pow(config.prior.yaw_std_rad, 2)) < 1e-15);
}

TEST(ImuInit, LevelRotationHasZeroYawAndMapsTheForceUp) {
  for (const Eigen::Vector3d& f : {Eigen::Vector3d(0, 0, 9.81), Eigen::Vector3d(0, 0, -9.81),
                                   Eigen::Vector3d(9.81, 0, 0), Eigen::Vector3d(1, -2, 3)}) {
    const Eigen::Matrix3d R = levelRotationFromSpecificForce(f);
    EXPECT_LT((R * f.normalized() - Eigen::Vector3d::UnitZ()).norm(), 1e-12) << f.transpose();
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
  }
  EXPECT_EQ(levelRotationFromSpecificForce(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}

TEST(ImuInit, RejectsAMovingStartWithAClearMessage) {
  ImuInitConfig config;
  config.fallback = ImuInitFallback::kFail;
  ImuInitializer init(config);
  for (const ImuData& s : movingSamples(0, 400, 7)) init.push(s);
  ASSERT_EQ(init.state(), ImuInitializer::State::kFailed);
  EXPECT_FALSE(init.result().has_value());
  const std::string& m = init.message();
  EXPECT_NE(m.find("not static enough"), std::string::npos) << m;
  EXPECT_NE(m.find("std of |accel|"), std::string::npos) << m;
  EXPECT_NE(m.find("max_accel_norm_std"), std::string::npos) << m;
  EXPECT_NE(m.find("assume_level"), std::string::npos) << m;
  // The pure function says the same.
  const Result<ImuInitResult> r = initializeFromStaticWindow(movingSamples(0, 200, 7), config);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("not static enough"), std::string::npos);
}

TEST(ImuInit, RejectsAShortJoltThatTheStdAloneWouldPass) {
  std::vector<ImuData> samples =
      staticSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 0, 240, {}, 29);
  samples[100].gyro_b += Eigen::Vector3d(0.25, 0, 0);
  samples[101].gyro_b += Eigen::Vector3d(0.25, 0, 0);
  const ImuStillness s = computeStillness(samples);
  ASSERT_LT(s.gyro_norm_std, ImuInitConfig{}.max_gyro_norm_std);
  const Result<ImuInitResult> r = initializeFromStaticWindow(samples, ImuInitConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("a sample's gyro"), std::string::npos) << r.error();
}

TEST(ImuInit, RejectsAConstantRotationThatAStdCheckAloneWouldMiss) {
  std::vector<ImuData> samples =
      staticSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0, 0, 0.5), 0, 240, {}, 3);
  const Result<ImuInitResult> r = initializeFromStaticWindow(samples, ImuInitConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("rotating"), std::string::npos) << r.error();
}

TEST(ImuInit, NamesAccelerationsReportedInG) {
  std::vector<ImuData> samples =
      staticSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 0, 240, {}, 5);
  for (ImuData& s : samples) s.accel_b /= kGravity;
  const Result<ImuInitResult> r = initializeFromStaticWindow(samples, ImuInitConfig{});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("accel_scale"), std::string::npos) << r.error();
}

TEST(ImuInit, AssumeLevelFallbackUsesNominalGravity) {
  ImuInitConfig config;
  config.fallback = ImuInitFallback::kAssumeLevel;
  ImuInitializer init(config);
  for (const ImuData& s : movingSamples(0, 400, 11)) {
    if (init.push(s) != ImuInitializer::State::kCollecting) break;
  }
  ASSERT_EQ(init.state(), ImuInitializer::State::kInitialized);
  const ImuInitResult& r = *init.result();
  EXPECT_TRUE(r.used_fallback);
  EXPECT_EQ(r.R_w_b, Eigen::Matrix3d::Identity());
  EXPECT_EQ(r.g_w, Eigen::Vector3d(0, 0, -config.nominal_gravity));
  EXPECT_EQ(r.bg, Eigen::Vector3d::Zero());
  EXPECT_NE(r.note.find("not static enough"), std::string::npos);
  EXPECT_NE(r.note.find("Fallback"), std::string::npos);
  // The level fallback widens the roll/pitch prior.
  const StateLayout layout(0);
  const Eigen::MatrixXd P = r.covariance(layout, config.prior);
  EXPECT_NEAR(P(0, 0), std::pow(config.prior.fallback_roll_pitch_std_rad, 2), 1e-15);
}

// TiltGauge::kInitialFrame: the static window's tilt uncertainty is in g_w, correlated with b_a
// as the accelerometer dictates. With a true accel bias b_a, the true gravity expressed in the
// estimator's world (R_w_b from the window) is g_w + R_w_b b_a, i.e. the error the prior's
// correlation describes (dg = R_w_b db_a); the tilt of R_w_b itself is a gauge (yaw_std_rad).
RC_GTEST_PROP(ImuInit, InitialFrameGaugePutsTheTiltIntoGravity, ()) {
  const Eigen::Matrix3d R_true = so3::exp(
      Eigen::Vector3d(*genUniform(-0.3, 0.3), *genUniform(-0.3, 0.3), *genUniform(-3.0, 3.0)));
  const Eigen::Vector3d ba(*genUniform(-0.2, 0.2), *genUniform(-0.2, 0.2), *genUniform(-0.2, 0.2));
  std::vector<ImuData> samples =
      staticSamples(R_true, Eigen::Vector3d::Zero(), 0, 240, Noise{0.0, 0.0}, 1);
  for (ImuData& d : samples) d.accel_b += ba;
  ImuInitConfig config;
  config.nominal_gravity = kGravity;
  config.prior.tilt_gauge = TiltGauge::kInitialFrame;
  const Result<ImuInitResult> r = initializeFromStaticWindow(samples, config);
  RC_ASSERT(r.ok());
  const Eigen::Matrix3d& R = r->R_w_b;
  RC_ASSERT(std::abs(r->g_w.norm() - kGravity) < 1e-12);
  // The truth in the estimator's world: W' = the levelled first body frame. Its error is
  // dg = R db_a, and the bias error has no first-order part along gravity (|g| is nominal).
  const Eigen::Vector3d g_true = R * R_true.transpose() * Eigen::Vector3d(0, 0, -kGravity);
  const Eigen::Vector3d dba = ba - r->ba;
  RC_ASSERT((g_true - (r->g_w + R * dba)).norm() < 1e-9);
  RC_ASSERT(std::abs((R * dba).z()) <= dba.squaredNorm() / kGravity + 1e-12);  // 2nd order

  const ImuInitPrior& prior = config.prior;
  const StateLayout layout(2);
  const Eigen::MatrixXd P = r->covariance(layout, prior);
  RC_ASSERT((P - P.transpose()).norm() < 1e-15);
  RC_ASSERT(Eigen::LLT<Eigen::MatrixXd>(P).info() == Eigen::Success);
  const int rot = layout.rot().offset, g = layout.grav().offset, a = layout.ba().offset;
  const double y2 = prior.yaw_std_rad * prior.yaw_std_rad;
  RC_ASSERT((P.block<3, 3>(rot, rot) - y2 * Eigen::Matrix3d::Identity()).norm() < 1e-15);
  // Var(dg - R db_a): what the window measures is known up to gravity_std.
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(3, layout.dim());
  C.block<3, 3>(0, g) = Eigen::Matrix3d::Identity();
  C.block<3, 3>(0, a) = -R;
  const Eigen::Matrix3d V = C * P * C.transpose();
  const double s2 = prior.gravity_std * prior.gravity_std;
  RC_ASSERT((V - s2 * Eigen::Matrix3d::Identity()).norm() < 1e-12);
  // ... while g_w alone is as uncertain as the horizontal bias (the tilt against gravity), and
  // the world-vertical bias is fixed by |g|.
  const double b2 = prior.accel_bias_std * prior.accel_bias_std;
  RC_ASSERT(std::abs(P.block<3, 3>(g, g).trace() - (2 * b2 + 4 * s2)) < 1e-12);
  const Eigen::Matrix3d P_bw = R * P.block<3, 3>(a, a) * R.transpose();
  RC_ASSERT(std::abs(P_bw(2, 2) - s2) < 1e-12);
  RC_ASSERT(std::abs(P_bw(0, 0) - b2) < 1e-12);

  // The gravity gauge keeps the plain prior: tilt in R_w_b, no correlation.
  ImuInitPrior gravity = prior;
  gravity.tilt_gauge = TiltGauge::kGravity;
  RC_ASSERT(ImuInitPrior{}.tilt_gauge == TiltGauge::kGravity);
  const Eigen::MatrixXd Q = r->covariance(layout, gravity);
  RC_ASSERT((Q.block<3, 3>(g, a).norm() == 0.0));
  const double rp2 = gravity.roll_pitch_std_rad * gravity.roll_pitch_std_rad;
  RC_ASSERT(std::abs(Q.block<3, 3>(rot, rot).trace() - (2 * rp2 + y2)) < 1e-15);
}

TEST(ImuInit, WaitsForAStaticWindowAfterAMovingStart) {
  const Eigen::Vector3d bg(0.01, -0.005, 0.003);
  std::vector<ImuData> samples = movingSamples(0, 600, 13);  // 3 s moving
  const int64_t t_still = samples.back().t_ns + kPeriodNs;
  const Eigen::Matrix3d R = so3::exp(Eigen::Vector3d(0.2, -0.1, 0.7));
  for (const ImuData& s : staticSamples(R, bg, t_still, 400, {}, 17)) samples.push_back(s);
  ImuInitConfig config;
  config.fallback = ImuInitFallback::kWaitForStatic;
  ImuInitializer init(config);
  for (const ImuData& s : samples) {
    if (init.push(s) != ImuInitializer::State::kCollecting) break;
  }
  ASSERT_EQ(init.state(), ImuInitializer::State::kInitialized) << init.message();
  const ImuInitResult& r = *init.result();
  EXPECT_FALSE(r.used_fallback);
  EXPECT_GT(init.rejectedWindows(), 0);
  EXPECT_GE(r.t_ns - t_still, static_cast<int64_t>(config.window_s * 1e9) - kPeriodNs);
  EXPECT_LT((r.bg - bg).norm(), 1e-3);
  const Eigen::Vector3d up_b = r.R_w_b.transpose() * Eigen::Vector3d::UnitZ();
  EXPECT_LT((up_b - R.transpose() * Eigen::Vector3d::UnitZ()).norm(), 1e-3);
}

TEST(ImuInit, WaitingGivesUpAfterTheTimeout) {
  ImuInitConfig config;
  config.fallback = ImuInitFallback::kWaitForStatic;
  config.wait_timeout_s = 2.0;
  ImuInitializer init(config);
  for (const ImuData& s : movingSamples(0, 1000, 19)) {
    if (init.push(s) != ImuInitializer::State::kCollecting) break;
  }
  ASSERT_EQ(init.state(), ImuInitializer::State::kFailed);
  EXPECT_NE(init.message().find("no static window within 2.00 s"), std::string::npos)
      << init.message();
  EXPECT_NE(init.message().find("not static enough"), std::string::npos);

  config.assume_level_after_timeout = true;
  ImuInitializer level(config);
  for (const ImuData& s : movingSamples(0, 1000, 19)) {
    if (level.push(s) != ImuInitializer::State::kCollecting) break;
  }
  ASSERT_EQ(level.state(), ImuInitializer::State::kInitialized);
  EXPECT_TRUE(level.result()->used_fallback);
}

TEST(ImuInit, SkipsNonFiniteAndBackwardSamples) {
  std::vector<ImuData> samples =
      staticSamples(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), 0, 240, {}, 23);
  ImuInitializer init;
  int pushed_bad = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    init.push(samples[i]);
    if (i == 10) {
      ImuData nan = samples[i];
      nan.t_ns += 1;
      nan.accel_b.x() = std::numeric_limits<double>::quiet_NaN();
      init.push(nan);
      init.push(samples[i - 3]);  // backwards
      pushed_bad += 2;
    }
  }
  EXPECT_EQ(init.skippedSamples(), pushed_bad);
  EXPECT_EQ(init.state(), ImuInitializer::State::kInitialized);
  EXPECT_TRUE(init.result()->R_w_b.allFinite());
}

}  // namespace
}  // namespace omnilivo
