// Backward propagation / undistortion (estimator/core/imu_undistort.h): points seen from a
// known moving trajectory at their own times return to the body frame at the packet time.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/imu_propagation.h"
#include "estimator/core/imu_undistort.h"
#include "tests/core/filter/filter_test_util.h"

namespace omnilivo {
namespace {

using test::genUniform;
using test::genVector;

Eigen::Isometry3d poseOf(const NavState& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = x.R_w_b;
  T.translation() = x.p_w;
  return T;
}

// A scan taken over [t0, t_k + 40 ms] (points after the trigger are extrapolated, the few
// before t0 too) by a LiDAR with a random extrinsic on a body turning at up to ~70 deg/s and
// accelerating: undistorted points equal T_bk_w p_w. The same points left distorted (each
// mapped by T_b_l only) are off by centimetres.
RC_GTEST_PROP(Undistort, PointsOnAKnownTrajectoryReturnToTheScanEndFrame, ()) {
  test::ConstantTwistMotion motion;
  motion.R0 = *test::genRotation();
  motion.p0 = genVector(-5, 5);
  motion.v0 = genVector(-2, 2);
  motion.omega_b = genVector(-0.7, 0.7);
  motion.f_b = genVector(-2, 2) + motion.R0.transpose() * Eigen::Vector3d(0, 0, 9.81);
  motion.t0_ns = 5'000'000'000;
  const Eigen::Vector3d bg = genVector(-0.02, 0.02), ba = genVector(-0.2, 0.2);
  const int64_t period = 5'000'000;
  const int64_t phase = *rc::gen::inRange<int64_t>(0, period);
  const int64_t t0 = motion.t0_ns;
  const int64_t t_k = t0 + 100'000'000 + *rc::gen::inRange<int64_t>(0, period);
  const auto imu = motion.samples(t0 - phase, t_k + period, period, bg, ba);

  const StateLayout layout(0);
  NavState x = motion.at(t0);
  x.bg = bg;
  x.ba = ba;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim()) * 1e-4;
  ImuTrajectory trajectory;
  const PropagationReport prop = propagateTo(x, P, imu, t_k, layout, {}, &trajectory);
  RC_ASSERT(prop.ok);
  RC_ASSERT(trajectory.startNs() == t0);
  RC_ASSERT(trajectory.endNs() == t_k);

  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.linear() = so3::exp(genVector(-3, 3));
  T_b_l.translation() = genVector(-0.3, 0.3);
  const Eigen::Isometry3d T_bk_w = poseOf(motion.at(t_k)).inverse();

  const int n = 60;
  std::vector<Eigen::Vector3d> p_l, expected;
  std::vector<int64_t> t_ns;
  int before = 0, after = 0;
  for (int i = 0; i < n; ++i) {
    const int64_t t = t0 - 10'000'000 + *rc::gen::inRange<int64_t>(0, 150'000'000);
    const Eigen::Vector3d p_w = motion.p0 + genVector(-20, 20);
    const Eigen::Isometry3d T_w_bi = poseOf(motion.at(t));
    p_l.push_back(T_b_l.inverse() * (T_w_bi.inverse() * p_w));
    t_ns.push_back(t);
    expected.push_back(T_bk_w * p_w);
    before += t < t0 ? 1 : 0;
    after += t > t_k ? 1 : 0;
  }
  UndistortReport report;
  const auto p_bk = undistortToBody(trajectory, t_k, p_l, t_ns, T_b_l, {}, &report);
  RC_ASSERT(p_bk.size() == static_cast<size_t>(n));
  RC_ASSERT(report.points == n);
  RC_ASSERT(report.extrapolated_before == before);
  RC_ASSERT(report.extrapolated_after == after);
  RC_ASSERT(report.inside == n - before - after);
  RC_ASSERT(report.clamped == 0);
  double max_err = 0.0, max_distorted = 0.0;
  for (int i = 0; i < n; ++i) {
    max_err = std::max(max_err, (p_bk[i] - expected[i]).norm());
    max_distorted = std::max(max_distorted, (T_b_l * p_l[i] - expected[i]).norm());
  }
  RC_ASSERT(max_err < 1e-4);
  RC_TAG(max_distorted > 1e-2 ? "motion visible" : "slow motion");
}

// The hinted interval search equals the search without a hint for any hint and query time
// (inside, at the pose stamps, before and after the poses, with repeated stamps), and
// pointAfter equals after() applied to the point.
RC_GTEST_PROP(Undistort, HintedIntervalAndPointAfterEqualThePose, ()) {
  ImuTrajectory trajectory;
  int64_t t = 1'000'000'000;
  const int count = *rc::gen::inRange(1, 12);
  for (int i = 0; i < count; ++i) {
    ImuPose pose;
    pose.t_ns = t;
    pose.R_w_b = *test::genRotation();
    pose.p_w = genVector(-5, 5);
    pose.v_w = genVector(-2, 2);
    pose.omega_b = genVector(-1.5, 1.5);
    pose.acc_b = genVector(-3, 3);
    pose.g_w = Eigen::Vector3d(0, 0, -9.81);
    trajectory.poses.push_back(pose);
    t += *rc::gen::element<int64_t>(0, 1, 5'000'000);  // repeated stamps too
  }
  const int64_t reach = *rc::gen::element<int64_t>(0, 10'000'000);
  const int64_t span = trajectory.endNs() - trajectory.startNs();
  for (int q = 0; q < 20; ++q) {
    const int64_t t_q =
        trajectory.startNs() + *rc::gen::inRange<int64_t>(-30'000'000, span + 30'000'001);
    size_t hint = static_cast<size_t>(*rc::gen::inRange(0, count + 2));
    int64_t dt_plain = 0, dt_hinted = 0;
    TrajectoryQuery where_plain, where_hinted;
    const size_t i = trajectory.intervalOf(t_q, reach, &dt_plain, &where_plain);
    const size_t j = trajectory.intervalOf(t_q, reach, &dt_hinted, &where_hinted, &hint);
    RC_ASSERT(i == j);
    RC_ASSERT(dt_plain == dt_hinted);
    RC_ASSERT(where_plain == where_hinted);
    if (where_plain == TrajectoryQuery::kInside) {
      RC_ASSERT(hint == i);
      RC_ASSERT(trajectory.poses[i].t_ns <= t_q);
      RC_ASSERT(i + 1 == trajectory.poses.size() || trajectory.poses[i + 1].t_ns > t_q);
    }
    const Eigen::Isometry3d T = trajectory.poseAt(t_q, reach);
    const Eigen::Isometry3d T_i = trajectory.poses[i].after(dt_plain);
    RC_ASSERT(T.matrix() == T_i.matrix());
    const Eigen::Vector3d p_b = genVector(-50, 50);
    const Eigen::Vector3d moved = trajectory.poses[i].pointAfter(dt_plain, p_b);
    RC_ASSERT((moved - T * p_b).norm() <= 1e-12 * (1.0 + (T * p_b).norm()));
  }
}

TEST(Undistort, FarOutsidePointsAreClampedAndCounted) {
  ImuTrajectory trajectory;
  ImuPose pose;
  pose.t_ns = 1'000'000'000;
  pose.v_w = Eigen::Vector3d(1, 0, 0);  // 1 m/s along x, no rotation, no acceleration
  trajectory.poses.push_back(pose);
  pose.t_ns = 1'100'000'000;
  pose.p_w = Eigen::Vector3d(0.1, 0, 0);
  trajectory.poses.push_back(pose);

  const std::vector<Eigen::Vector3d> p_l(4, Eigen::Vector3d(5, 0, 0));
  const std::vector<int64_t> t_ns = {1'050'000'000, 1'150'000'000, 3'000'000'000,
                                     std::numeric_limits<int64_t>::min()};
  UndistortConfig config;
  config.max_extrapolation_ns = 100'000'000;
  UndistortReport report;
  const auto p_bk = undistortToBody(trajectory, 1'100'000'000, p_l, t_ns,
                                    Eigen::Isometry3d::Identity(), config, &report);
  ASSERT_EQ(p_bk.size(), 4u);
  EXPECT_EQ(report.inside, 1);
  EXPECT_EQ(report.extrapolated_after, 1);
  EXPECT_EQ(report.clamped, 2);
  // Seen 50 ms before the reference the body was 5 cm behind.
  EXPECT_NEAR(p_bk[0].x(), 4.95, 1e-12);
  EXPECT_NEAR(p_bk[1].x(), 5.05, 1e-12);
  EXPECT_NEAR(p_bk[2].x(), 5.10, 1e-12);  // held at +100 ms
  EXPECT_NEAR(p_bk[3].x(), 4.80, 1e-12);  // held at 100 ms before the start: body at -0.1 m
  for (const auto& p : p_bk) EXPECT_TRUE(p.allFinite());
}

TEST(Undistort, EmptyTrajectoryOnlyAppliesTheExtrinsic) {
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  UndistortReport report;
  const auto p_bk =
      undistortToBody(ImuTrajectory{}, 0, {Eigen::Vector3d(1, 1, 1)}, {5}, T_b_l, {}, &report);
  ASSERT_EQ(p_bk.size(), 1u);
  EXPECT_TRUE(report.no_trajectory);
  EXPECT_LT((p_bk[0] - Eigen::Vector3d(1.1, 1.2, 1.3)).norm(), 1e-15);
  // Mismatched lengths: nothing is done.
  EXPECT_TRUE(undistortToBody(ImuTrajectory{}, 0, {Eigen::Vector3d(1, 1, 1)}, {}, T_b_l).empty());
}

// The template entry point takes the packet's points (TimedPoint-shaped: point.p_l, t_ns).
struct FakeLidarPoint {
  Eigen::Vector3f p_l = Eigen::Vector3f::Zero();
};
struct FakeTimedPoint {
  FakeLidarPoint point;
  int64_t t_ns = 0;
};

TEST(Undistort, AcceptsPacketPoints) {
  ImuTrajectory trajectory;
  ImuPose pose;
  pose.omega_b = Eigen::Vector3d(0, 0, 1.0);  // 1 rad/s yaw
  trajectory.poses.push_back(pose);
  std::vector<FakeTimedPoint> points(1);
  points[0].point.p_l = Eigen::Vector3f(1, 0, 0);
  points[0].t_ns = 0;
  const auto p_bk =
      undistortTimedPoints(trajectory, 100'000'000, points, Eigen::Isometry3d::Identity());
  ASSERT_EQ(p_bk.size(), 1u);
  // At t_k the body has yawed by 0.1 rad: the point is seen rotated by -0.1 rad.
  EXPECT_NEAR(p_bk[0].x(), std::cos(0.1), 1e-9);
  EXPECT_NEAR(p_bk[0].y(), -std::sin(0.1), 1e-9);
}

}  // namespace
}  // namespace omnilivo
