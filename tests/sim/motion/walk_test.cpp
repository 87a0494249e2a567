// The walking-trajectory generator: speed, static start, end turns, look-around turn rates,
// determinism; and the `turning` scenario's yaw-rate peaks.
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/math_constants.h"
#include "sim/motion/trajectory_walk.h"
#include "sim/scenario/scenario_yaml.h"
#include "tests/sim/motion/motion_gen.h"

namespace omnilivo {
namespace {

using motion_test::real;

SplineTrajectory fit(const WalkParams& w, double duration, uint64_t seed) {
  const Result<std::vector<Waypoint>> wp = generateWalk(w, duration, seed);
  EXPECT_TRUE(wp.ok()) << wp.error();
  return SplineTrajectory::fromWaypoints(wp.value(), w.sample_dt_s).value();
}

/// Local maxima of |yaw rate| (world z component of the body rate) above `threshold_dps`,
/// at least min_gap_s apart.
std::vector<double> yawRatePeaks(const SplineTrajectory& traj, double t0, double t1,
                                 double threshold_dps, double min_gap_s) {
  std::vector<double> peaks;
  double last_t = -1e9;
  double prev2 = 0, prev1 = 0;
  const double dt = 0.01;
  for (double t = t0; t <= t1; t += dt) {
    const PoseDerivatives x = traj.State(t);
    const double rate = std::abs((x.R_w_b * x.omega_b).z()) * kRadToDeg;
    if (prev1 > prev2 && prev1 >= rate && prev1 >= threshold_dps && t - dt - last_t > min_gap_s) {
      peaks.push_back(prev1);
      last_t = t - dt;
    }
    prev2 = prev1;
    prev1 = rate;
  }
  return peaks;
}

TEST(Walk, TurningScenarioHasRepeatedYawRatePeaksOfAtLeast90DegPerSecond) {
  const std::filesystem::path file =
      std::filesystem::path(OMNILIVO_SOURCE_DIR) / "scenes/scenarios/turning.yaml";
  for (const ScenarioSize size : {ScenarioSize::kCi, ScenarioSize::kFull}) {
    const Result<Scenario> s = loadScenarioYaml(file.string(), size);
    ASSERT_TRUE(s.ok()) << s.error();
    const SplineTrajectory traj = buildTrajectory(*s).value();
    const std::vector<double> peaks = yawRatePeaks(traj, 0.0, s->duration_s(), 90.0, 0.5);
    // A turn every 2.5 s once walking (static 1 s + ramp 1.5 s): >= 4 peaks in the 15-s CI run.
    EXPECT_GE(peaks.size(), size == ScenarioSize::kCi ? 4u : 30u);
    for (double p : peaks) EXPECT_GE(p, 90.0);
    EXPECT_GE(*std::max_element(peaks.begin(), peaks.end()), 130.0);  // design peak 141 deg/s
  }
}

RC_GTEST_PROP(Walk, LookAroundTurnPeakRateIsAnglePiOverTwoDuration, ()) {
  WalkParams w;
  w.path_xy = {{0, 0}, {200, 0}};
  w.turns.angle_deg = real(30.0, 120.0);
  w.turns.duration_s = real(0.6, 2.0);
  w.turns.interval_s = w.turns.duration_s + real(0.5, 2.0);
  const SplineTrajectory traj = fit(w, 12.0, 1);
  const double expected = w.turns.angle_deg * kPi / (2.0 * w.turns.duration_s);
  const double t_walk = w.static_start_s + w.ramp_s;
  const std::vector<double> peaks =
      yawRatePeaks(traj, t_walk, traj.t_end() - 1.0, 0.5 * expected, 0.3);
  RC_ASSERT(!peaks.empty());
  for (double p : peaks) RC_ASSERT(std::abs(p - expected) < 0.03 * expected + 1.0);
}

RC_GTEST_PROP(Walk, CruisesAtTheGivenSpeedAndStartsAtRest, ()) {
  WalkParams w;
  w.path_xy = {{0, 0}, {8, 0}, {8, 6}, {0, 6}};
  w.closed = true;
  w.speed_mps = real(0.3, 2.0);
  w.corner_radius_m = real(0.5, 2.0);
  w.static_start_s = real(0.5, 2.0);
  w.shake.pos_m = 0.0;
  const SplineTrajectory traj = fit(w, 15.0, 2);
  // At rest, no rotation (up to the interpolating spline's ringing, which decays by 0.27 per
  // knot away from the start of the motion).
  for (double t = 0.0; t < w.static_start_s - 0.1; t += 0.05) {
    const PoseDerivatives x = traj.State(t);
    RC_ASSERT(x.v_w.norm() < 1e-4);
    RC_ASSERT(x.omega_b.norm() < 1e-4);
  }
  for (double t = w.static_start_s + w.ramp_s + 0.2; t < 14.5; t += 0.1) {
    const double v = traj.State(t).v_w.head<2>().norm();
    RC_ASSERT(std::abs(v - w.speed_mps) < 0.02 * w.speed_mps);
  }
}

TEST(Walk, OpenPathsTurnRoundAtTheEndsAndFaceTheWalkingDirection) {
  WalkParams w;
  w.path_xy = {{0, 0}, {6, 0}};
  w.ramp_s = 1.0;
  const SplineTrajectory traj = fit(w, 20.0, 3);
  double max_x = -1, min_x_after = 1e9;
  for (double t = 0.0; t < 20.0; t += 0.05) {
    const PoseDerivatives x = traj.State(t);
    EXPECT_GT(x.p_w.x(), -0.01);
    EXPECT_LT(x.p_w.x(), 6.01);
    max_x = std::max(max_x, x.p_w.x());
    if (t > 10.0) min_x_after = std::min(min_x_after, x.p_w.x());
    const Eigen::Vector3d forward = x.R_w_b.col(0);
    if (x.v_w.norm() > 0.3) {
      EXPECT_GT(forward.dot(x.v_w.normalized()), 0.99) << "t = " << t;
    }
  }
  EXPECT_GT(max_x, 5.99);
  EXPECT_LT(min_x_after, 0.01);  // came back
}

TEST(Walk, SameSeedSameShakeOtherSeedOtherShake) {
  WalkParams w;
  w.path_xy = {{0, 0}, {10, 0}};
  w.shake = {0.02, 2.0, 0.02, 1.8, 0.7, 3.5};
  const std::vector<Waypoint> a = generateWalk(w, 5.0, 9).value();
  const std::vector<Waypoint> b = generateWalk(w, 5.0, 9).value();
  const std::vector<Waypoint> c = generateWalk(w, 5.0, 10).value();
  ASSERT_EQ(a.size(), b.size());
  double diff = 0.0;
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].p_w, b[i].p_w);
    EXPECT_EQ(a[i].R_w_b, b[i].R_w_b);
    diff = std::max(diff, (a[i].p_w - c[i].p_w).norm());
  }
  EXPECT_GT(diff, 1e-3);
}

TEST(Walk, RejectsBadParametersNamingThem) {
  WalkParams w;
  w.path_xy = {{0, 0}};
  EXPECT_FALSE(generateWalk(w, 5.0, 1).ok());
  w.path_xy = {{0, 0}, {0, 0}};
  EXPECT_FALSE(generateWalk(w, 5.0, 1).ok());
  w.path_xy = {{0, 0}, {1, 0}};
  w.speed_mps = 0.0;
  Result<std::vector<Waypoint>> r = generateWalk(w, 5.0, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("speed_mps"), std::string::npos) << r.error();
  w.speed_mps = 1.0;
  w.ramp_s = 3.0;  // path 1 m, shorter than speed * ramp
  r = generateWalk(w, 5.0, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("ramp_s"), std::string::npos) << r.error();
  w.ramp_s = 0.5;
  w.turns = {90.0, 2.0, 1.0};  // interval shorter than the turn
  EXPECT_FALSE(generateWalk(w, 5.0, 1).ok());
  EXPECT_FALSE(generateWalk(WalkParams{}, -1.0, 1).ok());
}

}  // namespace
}  // namespace omnilivo
