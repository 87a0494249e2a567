// SplineTrajectory from waypoints: passes through on-grid waypoints, stays near off-grid ones,
// rejects bad input with a message naming the waypoint.
#include <cmath>
#include <iostream>
#include <random>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"
#include "sim/motion/trajectory.h"
#include "tests/sim/motion/motion_gen.h"

namespace omnilivo {
namespace {

using motion_test::real;

/// Walking-like random waypoints: spacing dt_min..dt_max s, steps up to 1 m and 45 deg yaw,
/// pitch/roll within +-20 deg.
std::vector<Waypoint> randomWaypoints(int n, double dt_min, double dt_max, bool on_grid,
                                      double grid) {
  std::vector<Waypoint> w;
  double t = real(0.0, 2.0);
  Eigen::Vector3d p = motion_test::vec(-5.0, 5.0);
  double yaw = real(-kPi, kPi);
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const double step = real(dt_min, dt_max);
      t += on_grid ? grid * std::max(1.0, std::round(step / grid)) : step;
      p += motion_test::vec(-1.0, 1.0);
      yaw += real(-kPi / 4, kPi / 4);
    }
    w.push_back(waypointFromYpr(t, p, yaw, real(-0.35, 0.35), real(-0.35, 0.35)));
  }
  return w;
}

RC_GTEST_PROP(SplineTrajectory, PassesThroughWaypointsOnTheKnotGrid, ()) {
  const double dt = real(0.02, 0.2);
  const std::vector<Waypoint> w = randomWaypoints(*rc::gen::inRange(2, 20), 0.1, 1.5, true, dt);
  const Result<SplineTrajectory> traj = SplineTrajectory::fromWaypoints(w, dt);
  RC_ASSERT(traj.ok());
  RC_ASSERT(std::abs(traj->t_begin() - w.front().t_s) < 1e-12);
  RC_ASSERT(traj->t_end() >= w.back().t_s - 1e-9);
  for (const Waypoint& wp : w) {
    const PoseDerivatives x = traj->State(wp.t_s);
    RC_ASSERT((x.p_w - wp.p_w).norm() < 1e-9);
    RC_ASSERT(so3::log(x.R_w_b.transpose() * wp.R_w_b).norm() < 1e-9);
  }
}

// Off the knot grid the spline follows the C2 reference through the waypoints to O(dt^4):
// with walking-like waypoints 0.5-2 s apart and dt = 0.05 s the error stays below 1 mm / 0.05 deg.
RC_GTEST_PROP(SplineTrajectory, PassesNearWaypointsOffTheGrid, ()) {
  const std::vector<Waypoint> w = randomWaypoints(*rc::gen::inRange(2, 15), 0.5, 2.0, false, 0);
  const Result<SplineTrajectory> traj = SplineTrajectory::fromWaypoints(w, 0.05);
  RC_ASSERT(traj.ok());
  for (const Waypoint& wp : w) {
    const PoseDerivatives x = traj->State(wp.t_s);
    RC_ASSERT((x.p_w - wp.p_w).norm() < 1e-3);
    RC_ASSERT(so3::log(x.R_w_b.transpose() * wp.R_w_b).norm() < 0.05 * kPi / 180.0);
  }
}

TEST(SplineTrajectory, StatesTheOffGridWaypointError) {
  // Not a check: prints the observed error for the report and the header's contract.
  double worst_p = 0.0, worst_r = 0.0;
  for (int trial = 0; trial < 50; ++trial) {
    std::mt19937_64 rng(trial);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<Waypoint> w;
    double t = 0.0, yaw = 0.0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < 10; ++i) {
      if (i > 0) {
        t += 0.5 + 1.5 * u(rng);
        p += Eigen::Vector3d(2 * u(rng) - 1, 2 * u(rng) - 1, 2 * u(rng) - 1);
        yaw += (u(rng) - 0.5) * kPi / 2;
      }
      w.push_back(waypointFromYpr(t, p, yaw, 0.7 * (u(rng) - 0.5), 0.7 * (u(rng) - 0.5)));
    }
    const SplineTrajectory traj = SplineTrajectory::fromWaypoints(w, 0.05).value();
    for (const Waypoint& wp : w) {
      const PoseDerivatives x = traj.State(wp.t_s);
      worst_p = std::max(worst_p, (x.p_w - wp.p_w).norm());
      worst_r = std::max(worst_r, so3::log(x.R_w_b.transpose() * wp.R_w_b).norm());
    }
  }
  std::cout << "off-grid waypoint error (dt 0.05 s, waypoints 0.5-2 s apart): position "
            << worst_p * 1e3 << " mm, rotation " << worst_r * 180.0 / kPi << " deg\n";
  EXPECT_LT(worst_p, 1e-3);
}

TEST(SplineTrajectory, YprRoundTrip) {
  const Eigen::Matrix3d R = rotationFromYpr(2.5, -0.4, 0.3);
  const Eigen::Vector3d ypr = yprFromRotation(R);
  EXPECT_NEAR(ypr.x(), 2.5, 1e-12);
  EXPECT_NEAR(ypr.y(), -0.4, 1e-12);
  EXPECT_NEAR(ypr.z(), 0.3, 1e-12);
  // Positive pitch is nose down: body x gets a negative z component.
  EXPECT_LT((rotationFromYpr(0, 0.3, 0) * Eigen::Vector3d::UnitX()).z(), 0.0);
}

TEST(SplineTrajectory, RejectsBadWaypointsNamingThem) {
  std::vector<Waypoint> w = {waypointFromYpr(0, Eigen::Vector3d::Zero(), 0, 0, 0),
                             waypointFromYpr(1, Eigen::Vector3d::Ones(), 0, 0, 0),
                             waypointFromYpr(1, Eigen::Vector3d::Ones(), 0, 0, 0)};
  Result<SplineTrajectory> r = SplineTrajectory::fromWaypoints(w, 0.05);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("waypoint 2"), std::string::npos) << r.error();

  EXPECT_FALSE(SplineTrajectory::fromWaypoints({w[0]}, 0.05).ok());
  EXPECT_FALSE(SplineTrajectory::fromWaypoints({w[0], w[1]}, 0.0).ok());
  w.pop_back();
  w[1].p_w.x() = std::nan("");
  EXPECT_FALSE(SplineTrajectory::fromWaypoints(w, 0.05).ok());
  w[1] = waypointFromYpr(1, Eigen::Vector3d::Ones(), 0, 1.55, 0);  // pitch 89 deg
  r = SplineTrajectory::fromWaypoints(w, 0.05);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("pitch"), std::string::npos) << r.error();
  w[1].R_w_b *= 2.0;
  EXPECT_FALSE(SplineTrajectory::fromWaypoints(w, 0.05).ok());
}

TEST(SplineTrajectory, YawUnwrapsAcrossPlusMinusPi) {
  // Yaw 170 deg -> -170 deg is a 20-deg turn, not a 340-deg one.
  const std::vector<Waypoint> w = {
      waypointFromYpr(0.0, Eigen::Vector3d::Zero(), 170.0 * kPi / 180, 0, 0),
      waypointFromYpr(1.0, Eigen::Vector3d::Zero(), -170.0 * kPi / 180, 0, 0)};
  const SplineTrajectory traj = SplineTrajectory::fromWaypoints(w, 0.05).value();
  double max_rate = 0.0;
  for (double t = 0.0; t <= 1.0; t += 0.01) {
    max_rate = std::max(max_rate, traj.State(t).omega_b.norm());
  }
  EXPECT_LT(max_rate, 0.5);  // 20 deg/s mean; a 340-deg turn would need ~6 rad/s
}

}  // namespace
}  // namespace omnilivo
