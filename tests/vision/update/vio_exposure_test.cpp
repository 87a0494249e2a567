// The exposure gauge of the VIO update: Eq. (9) with the stored tau_ref (Eq. 18) follows a
// camera's exposure change over time, the map scale m (VioTrack::ref_tau_scale) rescales a
// camera's references at once, the Cross-View gains measure the scale between two cameras, and
// the scale filter (exposure_scale.h) keeps the gauge camera fixed and converges to the truth.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/vision/map/migration.h"
#include "estimator/vision/update/exposure_scale.h"
#include "estimator/vision/update/track_selection.h"
#include "estimator/vision/update/vio_update.h"
#include "tests/vision/update/vio_test_world.h"

namespace omnilivo {
namespace {

using vio_test::pose;
using vio_test::Room;
using vio_test::rotZ;

Eigen::MatrixXd prior(const StateLayout& L, double tau_std) {
  Eigen::VectorXd d = Eigen::VectorXd::Constant(L.dim(), 1e-6);  // pose: at the truth
  for (int c = 0; c < L.numCameras(); ++c) d(L.tau(c).offset) = tau_std * tau_std;
  return d.asDiagonal();
}

/// Camera 0 observed the room at exposure 1 (stored tau 1); now its exposure is t_now. Returns
/// tau_0 after the update with the kStored intra rows, gauge `gauge_camera`, map scale m.
double intraTauAfter(double t_now, double m, int gauge_camera,
                     double max_intensity = std::numeric_limits<double>::infinity()) {
  Room room;
  vio_test::TestRig rig(2);
  const Eigen::Isometry3d T_ref = pose(rotZ(0.02), Eigen::Vector3d(0.05, 0.02, 0.0));
  const Eigen::Isometry3d T_now = pose(rotZ(0.0), Eigen::Vector3d(0.1, 0.0, 0.0));
  auto ref = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T_ref, 0), 1.0);
  std::vector<VisualPoint> points =
      vio_test::makePoints(room, *rig.ptrs[0], 0, rig.T_w_c(T_ref, 0), 1.0, ref, 16);
  auto cur = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T_now, 0), t_now);
  std::vector<VioCamera> cams{VioCamera{0, rig.ptrs[0], cur.get(), rig.T_b_c[0], 100.0}};
  std::vector<VioTrack> tracks;
  for (VisualPoint& p : points) {
    VioTrack t;
    t.point = &p;
    t.cam_cur = 0;
    t.ref_index = 0;
    t.ref_tau_scale = m;
    tracks.push_back(t);
  }
  const StateLayout L(2);
  NavState x = vio_test::stateAt(T_now, 2);
  Eigen::MatrixXd P = prior(L, 0.5);
  VioUpdateConfig config;
  config.intra_reference_tau = VioUpdateConfig::IntraReferenceTau::kStored;
  config.gauge_camera = gauge_camera;
  config.max_intensity = max_intensity;
  const VioUpdateResult r = vioUpdate(x, P, L, cams, tracks, rig.ptrs, config);
  if (!std::isfinite(max_intensity)) {
    EXPECT_TRUE(r.updated) << r.esikf.message;
    EXPECT_GT(r.points, 20);
  } else {
    // Every patch of the room has a sample above the gate: no rows, nothing changes.
    EXPECT_FALSE(r.updated);
    EXPECT_EQ(r.points, 0);
    return x.tau[0];
  }
  // No pinned camera: the stored references observe tau_0 itself, so its variance collapses
  // from the prior (0.25) instead of growing with the random walk.
  const int k = L.tau(0).offset;
  if (gauge_camera != 0) {
    EXPECT_LT(P(k, k), 1e-3);
  }
  return x.tau[0];
}

// Eq. (9) with tau_ref stored: r = tau_c I_c - tau_ref W observes tau_c(now) / tau_ref, so a
// doubled exposure (image twice as bright) halves tau_c; the map scale multiplies tau_ref.
TEST(VioExposure, StoredIntraRowsFollowTheExposureOverTime) {
  const double halved = intraTauAfter(2.0, 1.0, /*gauge_camera=*/-1);
  const double scaled = intraTauAfter(2.0, 2.0, -1);
  const double pinned = intraTauAfter(2.0, 1.0, /*gauge_camera=*/0);
  std::printf(
      "[ vio exposure ] tau_0 for exposure 1 -> 2: %.4f (m = 1), %.4f (m = 2), %.4f "
      "(camera 0 the fixed gauge)\n",
      halved, scaled, pinned);
  EXPECT_NEAR(halved, 0.5, 0.01);
  EXPECT_NEAR(scaled, 1.0, 0.02);
  EXPECT_EQ(pinned, 1.0);
  // A patch with a sample at or above max_intensity (a clipped pixel) gives no rows.
  EXPECT_EQ(intraTauAfter(2.0, 1.0, -1, /*max_intensity=*/1.0), 1.0);
}

// Cross-View tracks 0 -> 1 with camera 1's exposure twice camera 0's: every gain is 1/2 (camera
// 1's tau must halve), and the scale filter fed with them sets m_1 (and so tau_1) to 1/2.
TEST(VioExposure, CrossViewGainsMeasureTheScaleBetweenCameras) {
  Room room;
  vio_test::TestRig rig(2);
  const Eigen::Isometry3d T_ref = pose(rotZ(0.0), Eigen::Vector3d(0.1, 0.0, 0.0));
  const Eigen::Isometry3d T_now = pose(rotZ(-kPi / 2), Eigen::Vector3d(0.15, 0.05, 0.0));
  auto ref0 = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T_ref, 0), 1.0);
  std::vector<VisualPoint> points =
      vio_test::makePoints(room, *rig.ptrs[0], 0, rig.T_w_c(T_ref, 0), 1.0, ref0, 14, 0);
  std::vector<std::shared_ptr<const ImagePyramid>> cur(2);
  std::vector<VioCamera> cams(2);
  std::vector<Eigen::Isometry3d> T_c_w(2);
  for (int c = 0; c < 2; ++c) {
    cur[c] = vio_test::renderPyramid(room, *rig.ptrs[c], rig.T_w_c(T_now, c), c == 0 ? 1.0 : 2.0);
    cams[c] = VioCamera{c, rig.ptrs[c], cur[c].get(), rig.T_b_c[c], 100.0};
    T_c_w[c] = rig.T_w_c(T_now, c).inverse();
  }
  std::vector<VioTrack> tracks;
  for (VisualPoint& p : points) {
    const std::vector<bool> vis = visibleCameras(rig.ptrs, T_c_w, p.position_w(), 20.0);
    if (!vis[1] || vis[0]) continue;
    VioTrack t;
    t.point = &p;
    t.cam_cur = 1;
    t.ref_index = 0;
    tracks.push_back(t);
  }
  const StateLayout L(2);
  const NavState x = vio_test::stateAt(T_now, 2);
  VioUpdateConfig config;
  config.cross_reference_tau = VioUpdateConfig::CrossReferenceTau::kStored;
  const std::vector<ScaleMeasurement> gains =
      crossViewLogGains(x, L, cams, tracks, rig.ptrs, config);
  ASSERT_GT(gains.size(), 10u);
  double worst = 0.0;
  for (const ScaleMeasurement& g : gains) {
    EXPECT_EQ(g.cam_ref, 0);
    EXPECT_EQ(g.cam_cur, 1);
    worst = std::max(worst, std::abs(g.log_gain - std::log(0.5)));
  }
  EXPECT_LT(worst, 0.05);
  ExposureScale scale(2, /*gauge=*/0, ExposureScaleConfig{});
  scale.update(gains);
  std::printf("[ vio exposure ] %zu Cross-View gains, worst |log g - log 0.5| %.4f, m_1 %.4f\n",
              gains.size(), worst, scale.scale(1));
  EXPECT_EQ(scale.scale(0), 1.0);
  EXPECT_NEAR(scale.scale(1), 0.5, 0.025);  // within 5 %
}

/// Feeds `frames` updates of noiseless gains between pairs of cameras, each computed from
/// the remaining error log(m_true / m), and returns the filter.
ExposureScale runScaleFilter(const std::vector<double>& log_true, int gauge, int frames,
                             std::vector<std::vector<double>>* variances) {
  const int n = static_cast<int>(log_true.size());
  ExposureScale s(n, gauge, ExposureScaleConfig{});
  for (int f = 0; f < frames; ++f) {
    std::vector<ScaleMeasurement> ms;
    for (int k = 0; k < 3; ++k) {
      // i cycles over the cameras and j != i, so that every camera is linked to the gauge.
      const int i = (f + k) % n;
      const int j = (i + *rc::gen::inRange(1, n)) % n;
      const double d_i = log_true[i] - std::log(s.scale(i));
      const double d_j = log_true[j] - std::log(s.scale(j));
      ms.push_back(ScaleMeasurement{i, j, d_j - d_i});
    }
    s.update(ms);
    std::vector<double> v;
    for (int c = 0; c < n; ++c) v.push_back(s.logVariance(c));
    variances->push_back(v);
  }
  return s;
}

// The gauge camera's scale stays exactly 1 with variance 0; no variance ever grows; with enough
// consistent gains every scale reaches the truth relative to the gauge.
RC_GTEST_PROP(ExposureScaleProperty, GaugeFixedVariancesShrinkScalesConverge, ()) {
  const int n = *rc::gen::inRange(2, 5);
  const int gauge = *rc::gen::inRange(0, n);
  std::vector<double> log_true(static_cast<size_t>(n), 0.0);
  for (int c = 0; c < n; ++c) {
    if (c != gauge) log_true[c] = *rc::gen::inRange(-80, 81) * 0.01;
  }
  std::vector<std::vector<double>> var;
  const ExposureScale s = runScaleFilter(log_true, gauge, 60, &var);
  RC_ASSERT(s.scale(gauge) == 1.0);
  RC_ASSERT(s.logVariance(gauge) == 0.0);
  for (size_t f = 1; f < var.size(); ++f) {
    for (int c = 0; c < n; ++c) RC_ASSERT(var[f][c] <= var[f - 1][c] + 1e-15);
  }
  for (int c = 0; c < n; ++c) {
    RC_ASSERT(std::abs(std::log(s.scale(c)) - log_true[c]) < 0.02);
  }
}

// Unusable measurements (same camera, unknown camera, non-finite or too large a gain) change
// nothing; a disabled filter never changes a scale.
RC_GTEST_PROP(ExposureScaleProperty, UnusableMeasurementsAreIgnored, ()) {
  ExposureScale s(3, 0, ExposureScaleConfig{});
  const double big = ExposureScaleConfig{}.max_abs_log_gain * (1.0 + *rc::gen::inRange(1, 100));
  const std::vector<double> f = s.update(
      {{1, 1, 0.3}, {0, 3, 0.3}, {-1, 2, 0.3}, {0, 1, std::nan("")}, {0, 2, big}, {2, 0, -big}});
  RC_ASSERT(s.usedMeasurements() == 0);
  for (int c = 0; c < 3; ++c) RC_ASSERT(f[c] == 1.0 && s.scale(c) == 1.0);
  ExposureScaleConfig off;
  off.enabled = false;
  ExposureScale d(2, 0, off);
  d.update({{0, 1, *rc::gen::inRange(-50, 50) * 0.01}});
  RC_ASSERT(d.scale(1) == 1.0);
}

// tauRatioLogStd is the delta method of log(tau_c / tau_gauge): the numeric gradient of the log
// ratio with respect to the error state (tau additive), through the filter's covariance, plus
// the map scale's Var(log m_c - log m_gauge). The gauge camera gets 0; before any Cross-View
// gain a camera's ratio is as unknown as its map scale's prior (unobservable).
RC_GTEST_PROP(ExposureScaleProperty, RatioStdIsTheDeltaMethodOfTheLogRatio, ()) {
  const int n = *rc::gen::inRange(2, 5);
  const int gauge = *rc::gen::inRange(0, n);
  const StateLayout L(n);
  std::vector<double> tau;
  for (int c = 0; c < n; ++c) tau.push_back(*rc::gen::inRange(20, 500) * 0.01);
  Eigen::MatrixXd A(L.dim(), L.dim());
  for (int i = 0; i < A.rows(); ++i) {
    for (int j = 0; j < A.cols(); ++j) A(i, j) = *rc::gen::inRange(-100, 101) * 1e-3;
  }
  const Eigen::MatrixXd P = A * A.transpose() + 1e-6 * Eigen::MatrixXd::Identity(L.dim(), L.dim());
  ExposureScale scale(n, gauge, ExposureScaleConfig{});
  const std::vector<double> before = tauRatioLogStd(tau, P, L, scale, gauge);
  const int links = *rc::gen::inRange(0, 6);
  for (int k = 0; k < links; ++k) {
    const int i = *rc::gen::inRange(0, n);
    const int j = (i + *rc::gen::inRange(1, n)) % n;
    scale.update({{i, j, *rc::gen::inRange(-30, 31) * 0.01}});
  }
  const std::vector<double> got = tauRatioLogStd(tau, P, L, scale, gauge);
  RC_ASSERT(static_cast<int>(got.size()) == n);
  RC_ASSERT(got[static_cast<size_t>(gauge)] == 0.0);
  for (int c = 0; c < n; ++c) {
    if (c == gauge) continue;
    RC_ASSERT(before[static_cast<size_t>(c)] >= ExposureScaleConfig{}.prior_log_std);
    const auto log_ratio = [&](const Eigen::VectorXd& dx) {
      const double t_c = tau[static_cast<size_t>(c)] + dx(L.tau(c).offset);
      const double t_g = tau[static_cast<size_t>(gauge)] + dx(L.tau(gauge).offset);
      return std::log(t_c) - std::log(t_g);
    };
    Eigen::VectorXd grad(L.dim());
    const double h = 1e-6;
    for (int i = 0; i < L.dim(); ++i) {
      Eigen::VectorXd e = Eigen::VectorXd::Zero(L.dim());
      e(i) = h;
      grad(i) = (log_ratio(e) - log_ratio(-e)) / (2.0 * h);
    }
    const double expected = std::sqrt(grad.dot(P * grad) + scale.logDifferenceVariance(c, gauge));
    RC_ASSERT(std::abs(got[static_cast<size_t>(c)] - expected) <= 1e-6 * expected + 1e-12);
  }
  // No gauge, or a tau that is not positive: NaN, not a number that looks valid.
  RC_ASSERT(std::isnan(tauRatioLogStd(tau, P, L, scale, n)[0]));
  std::vector<double> bad = tau;
  bad[static_cast<size_t>(*rc::gen::inRange(0, n))] = 0.0;
  RC_ASSERT(std::isnan(tauRatioLogStd(bad, P, L, scale, gauge)[0]));
}

// The map scale's random walk: propagate(dt) adds random_walk^2 dt to every camera's
// Var(log m_c) but the gauge's (which stays 0); with random_walk 0 or dt <= 0 nothing changes.
// After a random walk, the same Cross-View gain moves the scale further (more gain).
RC_GTEST_PROP(ExposureScaleProperty, RandomWalkGrowsVarianceAndKeepsTheGauge, ()) {
  const int n = *rc::gen::inRange(2, 5);
  const int gauge = *rc::gen::inRange(0, n);
  ExposureScaleConfig config;
  config.random_walk = *rc::gen::inRange(1, 100) * 0.01;
  const double dt = *rc::gen::inRange(1, 1000) * 1e-3;
  ExposureScale walked(n, gauge, config), still(n, gauge, config);
  const int i = gauge, j = (gauge + *rc::gen::inRange(1, n)) % n;
  const double z = *rc::gen::inRange(5, 50) * 0.01;
  for (int k = 0; k < 20; ++k) {  // both converge first
    walked.update({{i, j, 0.0}});
    still.update({{i, j, 0.0}});
  }
  const double var_before = walked.logVariance(j);
  walked.propagate(dt);
  RC_ASSERT(std::abs(walked.logVariance(j) - var_before -
                     config.random_walk * config.random_walk * dt) < 1e-15);
  RC_ASSERT(walked.logVariance(gauge) == 0.0);
  walked.propagate(0.0);
  walked.propagate(-1.0);
  RC_ASSERT(std::abs(walked.logVariance(j) - var_before -
                     config.random_walk * config.random_walk * dt) < 1e-15);
  ExposureScaleConfig zero = config;
  zero.random_walk = 0.0;
  ExposureScale fixed(n, gauge, zero);
  const double var_fixed = fixed.logVariance(j);
  fixed.propagate(dt);
  RC_ASSERT(fixed.logVariance(j) == var_fixed);
  walked.update({{i, j, z}});
  still.update({{i, j, z}});
  RC_ASSERT(std::abs(std::log(walked.scale(j))) > std::abs(std::log(still.scale(j))));
  RC_ASSERT(walked.scale(gauge) == 1.0);
}

}  // namespace
}  // namespace omnilivo
