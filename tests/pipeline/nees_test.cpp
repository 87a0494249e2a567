// Consistency of the LIO estimator: position and orientation NEES averaged over seeds on a short
// synthetic box-room sequence (synthetic_lio.h), with the chi-square band for N runs; and the NEES
// / chi-square helpers of validation/ themselves.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <random>
#include <vector>

#include "estimator/core/so3.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/pipeline/synthetic_lio.h"
#include "validation/metrics/chi_square.h"
#include "validation/metrics/nees.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLio;
using testing_lio::SyntheticLioOptions;

// ---- chi-square helpers ---------------------------------------------------------------------

TEST(ChiSquare, QuantilesMatchTables) {
  // Reference values: mpmath 1.3 (regularised gammainc, 30 digits, findroot); chi2(1) and
  // chi2(2) also in closed form: (Phi^-1(0.75))^2 and -2 log(1 - p).
  struct Case {
    double p, dof, x;
  };
  const Case cases[] = {{0.025, 3, 0.2157952826},   {0.975, 3, 9.3484036045},
                        {0.5, 1, 0.4549364231},     {0.025, 30, 16.7907722656},
                        {0.975, 30, 46.9792422437}, {0.95, 6, 12.5915872437},
                        {0.001, 2, 0.0020010003},   {0.975, 3000, 3153.7034936}};
  for (const Case& c : cases) {
    EXPECT_NEAR(chiSquareQuantile(c.p, c.dof), c.x, 1e-6 * std::max(1.0, c.x))
        << "p " << c.p << " dof " << c.dof;
  }
  EXPECT_TRUE(std::isnan(chiSquareQuantile(0.0, 3)));
  EXPECT_TRUE(std::isnan(chiSquareQuantile(0.5, -1)));
  EXPECT_NEAR(chiSquareCdf(2.0, 2), 1.0 - std::exp(-1.0), 1e-12);  // chi2(2) is exponential
}

RC_GTEST_PROP(ChiSquare, QuantileInvertsTheCdf, ()) {
  const double p = *rc::gen::inRange(1, 999) / 1000.0;
  const double dof = *rc::gen::inRange(1, 5000);
  const double x = chiSquareQuantile(p, dof);
  RC_ASSERT(std::isfinite(x));
  RC_ASSERT(std::abs(chiSquareCdf(x, dof) - p) < 1e-9);
}

TEST(ChiSquare, AverageBandShrinksWithSamples) {
  const NeesBand one = averageNeesBand(1, 3);
  const NeesBand ten = averageNeesBand(10, 3);
  EXPECT_NEAR(one.lo, 0.2157952826, 1e-6);
  EXPECT_NEAR(one.hi, 9.3484036045, 1e-6);
  EXPECT_NEAR(ten.lo, 16.7907722656 / 10, 1e-8);
  EXPECT_NEAR(ten.hi, 46.9792422437 / 10, 1e-8);
}

// ---- NEES of one estimate --------------------------------------------------------------------

TEST(Nees, ErrorFramesFollowTheErrorState) {
  // truth = est ⊞ δ must give back δ (right perturbation of R, world-frame position).
  const StateLayout layout(2);
  NavState est;
  est.tau = {1.0, 1.0};
  est.R_w_b = so3::exp(Eigen::Vector3d(0.3, -0.2, 1.1));
  est.p_w = Eigen::Vector3d(1.0, 2.0, -0.5);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
  layout.rot().of(dx) = Eigen::Vector3d(0.01, -0.02, 0.03);
  layout.pos().of(dx) = Eigen::Vector3d(-0.1, 0.05, 0.2);
  const NavState truth = boxplus(est, dx, layout);
  const Eigen::Matrix<double, 6, 1> e = poseError(est, truth.R_w_b, truth.p_w);
  EXPECT_LT((e.head<3>() - layout.rot().of(dx)).norm(), 1e-12);
  EXPECT_LT((e.tail<3>() - layout.pos().of(dx)).norm(), 1e-12);
  // And matches boxminus(truth, est).
  const Eigen::VectorXd d = boxminus(truth, est, layout);
  EXPECT_LT((e.head<3>() - layout.rot().of(d)).norm(), 1e-12);
  EXPECT_LT((e.tail<3>() - layout.pos().of(d)).norm(), 1e-12);
}

/// Draws truth = est ⊞ δ with δ ~ N(0, P): the NEES must average to the dof.
RC_GTEST_PROP(Nees, AveragesToTheDofForConsistentDraws, ()) {
  const int cams = *rc::gen::inRange(0, 3);
  const StateLayout layout(cams);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(layout.dim(), layout.dim());
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  const Eigen::MatrixXd P = 1e-4 * (A * A.transpose() / layout.dim() +
                                    0.1 * Eigen::MatrixXd::Identity(layout.dim(), layout.dim()));
  const Eigen::MatrixXd L = P.llt().matrixL();
  NavState est;
  est.tau.assign(static_cast<size_t>(cams), 1.0);
  est.R_w_b = so3::exp(Eigen::Vector3d(g(rng), g(rng), g(rng)));
  constexpr int kDraws = 4000;
  double sum_pos = 0.0, sum_rot = 0.0, sum_pose = 0.0;
  for (int k = 0; k < kDraws; ++k) {
    Eigen::VectorXd z(layout.dim());
    for (int i = 0; i < z.size(); ++i) z(i) = g(rng);
    const NavState truth = boxplus(est, L * z, layout);
    const PoseNees n = computePoseNees(est, P, layout, truth.R_w_b, truth.p_w);
    sum_pos += n.position;
    sum_rot += n.orientation;
    sum_pose += n.pose;
  }
  // 4000 draws of chi2(3): the average leaves [2.78, 3.23] with probability 1e-8 (about 5.7
  // sigma), so 100 cases x 3 checks do not fail by chance; a wrong block or frame is far outside.
  const NeesBand b3 = averageNeesBand(kDraws, 3, 1.0 - 1e-8);
  const NeesBand b6 = averageNeesBand(kDraws, 6, 1.0 - 1e-8);
  RC_ASSERT(b3.contains(sum_pos / kDraws));
  RC_ASSERT(b3.contains(sum_rot / kDraws));
  RC_ASSERT(b6.contains(sum_pose / kDraws));
}

TEST(Nees, NonPositiveCovarianceGivesNaN) {
  const StateLayout layout(0);
  NavState est;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  P.block(layout.pos().offset, layout.pos().offset, 3, 3).setZero();
  const PoseNees n =
      computePoseNees(est, P, layout, Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, 0, 0));
  EXPECT_TRUE(std::isnan(n.position));
  EXPECT_TRUE(std::isnan(n.pose));
  EXPECT_NEAR(n.orientation, 0.0, 1e-15);
}

TEST(Nees, SummaryAveragesOverRunsThenSteps) {
  const std::vector<std::vector<double>> nees = {{1.0, 2.0, 3.0, 7.0}, {3.0, 4.0, NAN}};
  const NeesSummary s = summarizeNees(nees, 3);
  EXPECT_EQ(s.runs, 2);
  EXPECT_EQ(s.steps, 2);  // the third common step has a NaN, the fourth is not common
  EXPECT_EQ(s.steps_skipped, 1);
  ASSERT_EQ(s.average_by_step.size(), 2u);
  EXPECT_DOUBLE_EQ(s.average_by_step[0], 2.0);
  EXPECT_DOUBLE_EQ(s.average_by_step[1], 3.0);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.fraction_in_band, 1.0);
}

// ---- the estimator over seeds ------------------------------------------------------------------

struct RunNees {
  std::vector<double> position, orientation;
  std::vector<int64_t> t_ns;
};

/// NEES of every frame with a pose; the truth is the analytic motion in the estimator's world
/// (gravity tilt gauge), or, in the initial_frame gauge (the first pose is the origin of the
/// error, imu_init.h), that motion aligned 6-DoF to the estimate at the first pose, as the
/// suites do (validation/metrics/nees_series.h).
RunNees runOneSeed(const SyntheticLio& seq, const EstimatorConfig& config) {
  RunNees out;
  const StateLayout layout(static_cast<int>(seq.rig().cameras.size()));
  const bool align = config.imu_init.prior.tilt_gauge == TiltGauge::kInitialFrame;
  std::optional<Eigen::Isometry3d> T_est_gt;  // estimate world <- truth world
  const FrameCallback cb = [&](const FrameResult& f) {
    if (!f.hasPose()) return true;
    Eigen::Isometry3d T_gt = seq.poseAt(f.state.t_ns);
    if (align) {
      if (!T_est_gt) {
        Eigen::Isometry3d T_est = Eigen::Isometry3d::Identity();
        T_est.linear() = f.state.R_w_b;
        T_est.translation() = f.state.p_w;
        T_est_gt = T_est * T_gt.inverse();
      }
      T_gt = *T_est_gt * T_gt;
    }
    const PoseNees n =
        computePoseNees(f.state, f.covariance, layout, T_gt.linear(), T_gt.translation());
    out.position.push_back(n.position);
    out.orientation.push_back(n.orientation);
    out.t_ns.push_back(f.state.t_ns);
    return true;
  };
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config, cb);
  return out;
}

struct NeesOverSeeds {
  NeesSummary position, orientation;
};

/// The box room (synthetic_lio.h, 3.5 s) over 10 seeds with `config`'s map-error model.
NeesOverSeeds runNeesOverSeeds(const EstimatorConfig& base, const char* label) {
  constexpr int kSeeds = 10;
  EstimatorConfig config = base;
  config.imu_init.window_s = 0.5;
  config.imu_init.min_samples = 50;
  // The generator adds range noise only: the model says the same.
  config.lidar.noise.sigma_range_m = 0.01;
  config.lidar.noise.sigma_bearing_rad = 1e-5;
  std::vector<std::vector<double>> pos, rot;
  std::vector<int64_t> stamps;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SyntheticLioOptions o;
    o.duration_s = 3.5;
    o.range_noise_m = 0.01;
    o.gyro_noise_std = 2e-3;  // per sample at 200 Hz; the rig's densities say the same
    o.accel_noise_std = 2e-2;
    o.seed = static_cast<uint64_t>(seed);
    const SyntheticLio seq(o);
    RunNees r = runOneSeed(seq, config);
    EXPECT_GE(r.position.size(), 20u) << "seed " << seed;
    if (stamps.empty()) stamps = r.t_ns;
    // Same frames in every run (the generator's timing does not depend on the seed).
    EXPECT_EQ(r.t_ns, stamps) << "seed " << seed;
    pos.push_back(std::move(r.position));
    rot.push_back(std::move(r.orientation));
  }
  NeesOverSeeds out{summarizeNees(pos, 3), summarizeNees(rot, 3)};
  std::printf("[ NEES ] %s: %s\n", label,
              formatNeesSummary("position (3 dof, world)", out.position).c_str());
  std::printf("[ NEES ] %s: %s\n", label,
              formatNeesSummary("orientation (3 dof, body)", out.orientation).c_str());
  for (size_t k = 0; k < out.position.average_by_step.size() && !stamps.empty(); k += 5) {
    std::printf("[ NEES ] %s: step %2zu  t %.1f s  position %.2f  orientation %.2f\n", label, k,
                (stamps[k] - stamps.front()) * 1e-9, out.position.average_by_step[k],
                out.orientation.average_by_step[k]);
  }
  EXPECT_EQ(out.position.steps, static_cast<int>(stamps.size()));
  EXPECT_EQ(out.orientation.steps, static_cast<int>(stamps.size()));
  return out;
}

/// The filter's ANEES is not the consistent one (docs/results.md): the tests below hold it at its
/// measured level, inside [level / kLevelFactor, level * kLevelFactor], so that a change of the
/// filter's covariance (or of its errors) shows up either way. The level is printed beside the
/// chi-square band a consistent filter would meet.
constexpr double kLevelFactor = 2.0;

void expectAneesAtLevel(const char* what, const NeesSummary& s, double level) {
  std::printf(
      "[ NEES ] %s: ANEES %.3f, held in [%.3f, %.3f] (level %.2f x/÷ %.0f); consistent: "
      "per-step band [%.3f, %.3f], band of the mean if independent [%.3f, %.3f]\n",
      what, s.mean, level / kLevelFactor, level * kLevelFactor, level, kLevelFactor, s.step_band.lo,
      s.step_band.hi, s.mean_band_independent.lo, s.mean_band_independent.hi);
  EXPECT_GE(s.mean, level / kLevelFactor) << what;
  EXPECT_LE(s.mean, level * kLevelFactor) << what;
}

// The defaults (= estimator/config/default.yaml): the initial_frame tilt gauge (truth aligned
// 6-DoF at the first pose) and the tracked map epochs (lidar/update/map_epochs.h). With the map's
// own error modelled the orientation is near the dof, the position still overconfident by about
// an order of magnitude (the map is the first scan's, and its plane-fit error enters every scan as
// independent noise, map_epochs.h). The levels are the measured ANEES (docs/results.md).
TEST(LioConsistency, DefaultNeesStaysAtItsMeasuredLevel) {
  const NeesOverSeeds s = runNeesOverSeeds(EstimatorConfig{}, "built-in default");
  expectAneesAtLevel("built-in default, position", s.position, 35.3);
  expectAneesAtLevel("built-in default, orientation", s.orientation, 2.46);
}

// The first pose as the gauge (prior 1e-6: the 6-DoF alignment at the first pose is then exact)
// with the preset's 1 s map epochs: the voxels created within an epoch take its first scan's pose
// error while the young map's error changes scan by scan, so the filter is overconfident by one
// to two orders of magnitude.
EstimatorConfig firstPoseGauge() {
  EstimatorConfig config;
  config.imu_init.prior.yaw_std_rad = 1e-6;
  config.imu_init.prior.pos_std_m = 1e-6;
  return config;
}

TEST(LioConsistency, FirstPoseGaugeWithOneSecondEpochsIsOverconfident) {
  const NeesOverSeeds s = runNeesOverSeeds(firstPoseGauge(), "first-pose gauge, 1 s epochs");
  expectAneesAtLevel("first-pose gauge, 1 s epochs, position", s.position, 207.0);
  expectAneesAtLevel("first-pose gauge, 1 s epochs, orientation", s.orientation, 132.0);
}

// The same gauge with one epoch per scan and the simulated LiDAR's range noise (1 cm; the
// preset's 2 cm): orientation at the dof, position still overconfident (the plane-fit error
// enters every scan as independent noise, and points added to a voxel by later scans are taken at
// its creating scan's anchor, map_epochs.h). Not the default: it raises the ATE on turning.
TEST(LioConsistency, FirstPoseGaugeWithPerScanEpochsIsNearTheDof) {
  EstimatorConfig config = firstPoseGauge();
  config.map.map_error_epoch_s = 0.1;
  config.lidar.noise.sigma_range_m = 0.01;
  const NeesOverSeeds s = runNeesOverSeeds(config, "first-pose gauge, per-scan epochs");
  expectAneesAtLevel("first-pose gauge, per-scan epochs, position", s.position, 6.51);
  expectAneesAtLevel("first-pose gauge, per-scan epochs, orientation", s.orientation, 2.46);
}

// The map error held out of the update in the gravity-aligned world (VoxelMapConfig's own
// defaults, map_error_epochs off): less consistent in orientation, with a pose error made while
// the map is young written into the map and locked in while the covariance keeps shrinking.
TEST(LioConsistency, GravityGaugeHoldOutNeesStaysAtItsMeasuredLevel) {
  EstimatorConfig config;
  config.imu_init.prior.tilt_gauge = TiltGauge::kGravity;
  config.map.map_error_epochs = false;
  const NeesOverSeeds s = runNeesOverSeeds(config, "gravity gauge + hold-out");
  expectAneesAtLevel("gravity gauge + hold-out, position", s.position, 17.1);
  expectAneesAtLevel("gravity gauge + hold-out, orientation", s.orientation, 10.5);
}

// Diagnostic (OMNILIVO_NEES_TRACE=1): error and 1-sigma per frame of one seed.
TEST(LioConsistency, TraceOneSeed) {
  if (std::getenv("OMNILIVO_NEES_TRACE") == nullptr) GTEST_SKIP() << "OMNILIVO_NEES_TRACE unset";
  EstimatorConfig config;
  config.imu_init.window_s = 0.5;
  config.imu_init.min_samples = 50;
  config.lidar.noise.sigma_range_m = 0.01;
  config.lidar.noise.sigma_bearing_rad = 1e-5;
  SyntheticLioOptions o;
  o.duration_s = 3.5;
  o.range_noise_m = 0.01;
  o.gyro_noise_std = 2e-3;
  o.accel_noise_std = 2e-2;
  o.seed = static_cast<uint64_t>(std::atoi(std::getenv("OMNILIVO_NEES_TRACE")));
  const SyntheticLio seq(o);
  const StateLayout layout(static_cast<int>(seq.rig().cameras.size()));
  const FrameCallback cb = [&](const FrameResult& f) {
    if (!f.hasPose()) return true;
    const Eigen::Isometry3d T_gt = seq.poseAt(f.state.t_ns);
    const Eigen::Matrix<double, 6, 1> e = poseError(f.state, T_gt.linear(), T_gt.translation());
    const PoseNees n =
        computePoseNees(f.state, f.covariance, layout, T_gt.linear(), T_gt.translation());
    const auto sd = [&](const StateBlock& b, int i) {
      return std::sqrt(f.covariance(b.offset + i, b.offset + i));
    };
    std::printf(
        "f%3d rot err [%7.3f %7.3f %7.3f] sd [%6.3f %6.3f %6.3f] mrad | pos err [%6.2f %6.2f "
        "%6.2f] sd [%5.2f %5.2f %5.2f] mm | nees %6.1f %6.1f res %d\n",
        static_cast<int>(f.stats.frame), 1e3 * e(0), 1e3 * e(1), 1e3 * e(2),
        1e3 * sd(layout.rot(), 0), 1e3 * sd(layout.rot(), 1), 1e3 * sd(layout.rot(), 2), 1e3 * e(3),
        1e3 * e(4), 1e3 * e(5), 1e3 * sd(layout.pos(), 0), 1e3 * sd(layout.pos(), 1),
        1e3 * sd(layout.pos(), 2), n.position, n.orientation, f.stats.residuals);
    return true;
  };
  runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), config, cb);
}

}  // namespace
}  // namespace omnilivo
