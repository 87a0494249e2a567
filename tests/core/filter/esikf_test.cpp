// The iterated update (estimator/core/esikf.h): equals the closed-form Kalman update for linear
// measurements, never increases the covariance, keeps it symmetric PSD through any sequence of
// propagations and updates, converges on a non-linear pose measurement, and reports skips.
#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/QR>

#include "estimator/core/esikf.h"
#include "estimator/core/esikf_covariance.h"
#include "estimator/core/imu_propagation.h"
#include "tests/core/filter/filter_test_util.h"

namespace omnilivo {
namespace {

using test::checkClose;
using test::genUniform;
using test::genVector;

/// A random non-empty subset of the layout's blocks, in layout order.
std::vector<StateBlock> genBlocks(const StateLayout& layout, bool allow_rotation) {
  std::vector<StateBlock> all = {layout.pos(), layout.vel(), layout.bg(), layout.ba(),
                                 layout.grav()};
  if (allow_rotation) all.insert(all.begin(), layout.rot());
  for (int c = 0; c < layout.numCameras(); ++c) all.push_back(layout.tau(c));
  std::vector<StateBlock> chosen;
  for (const StateBlock& b : all) {
    if (*rc::gen::inRange(0, 2) == 1) chosen.push_back(b);
  }
  if (chosen.empty()) chosen.push_back(all[*rc::gen::inRange<size_t>(0, all.size())]);
  return chosen;
}

int widthOf(const std::vector<StateBlock>& blocks) {
  int s = 0;
  for (const StateBlock& b : blocks) s += b.size;
  return s;
}

/// Rows of the selection S^T (s x n) for the blocks.
Eigen::MatrixXd selection(const std::vector<StateBlock>& blocks, int n) {
  Eigen::MatrixXd St = Eigen::MatrixXd::Zero(widthOf(blocks), n);
  int c = 0;
  for (const StateBlock& b : blocks) {
    St.block(c, b.offset, b.size, b.size).setIdentity();
    c += b.size;
  }
  return St;
}

/// A linear-Gaussian measurement y = C S^T e + noise of the error e = x [-] x̂, as a residual
/// r(x̌) = C S^T (x̌ [-] x̂) - y with its exact Jacobian C S^T J at x̌.
struct LinearMeasurement {
  StateLayout layout;
  NavState x_hat;
  std::vector<StateBlock> blocks;
  Eigen::MatrixXd C;  // m x s
  Eigen::VectorXd y, var;

  bool operator()(const NavState& x_check, int /*iteration*/, LinearizedMeasurement& out) const {
    const Eigen::VectorXd e = boxminus(x_check, x_hat, layout);
    Eigen::MatrixXd J = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
    J.block<3, 3>(layout.rot().offset, layout.rot().offset) =
        so3::rightJacobianInverse(layout.rot().of(e));
    const Eigen::MatrixXd St = selection(blocks, layout.dim());
    const Eigen::VectorXd r = C * (St * e) - y;
    const Eigen::MatrixXd H = C * St * J * St.transpose();  // J is block diagonal
    out = LinearizedMeasurement(blocks);
    out.addRows(H, r, var);
    return true;
  }
};

LinearMeasurement genLinearMeasurement(const StateLayout& layout, const NavState& x_hat,
                                       bool allow_rotation) {
  LinearMeasurement m{layout, x_hat, genBlocks(layout, allow_rotation), {}, {}, {}};
  const int s = widthOf(m.blocks);
  const int rows = *rc::gen::inRange(1, 13);
  m.C.resize(rows, s);
  m.y.resize(rows);
  m.var.resize(rows);
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < s; ++j) m.C(i, j) = *genUniform(-2, 2);
    m.y(i) = *genUniform(-0.2, 0.2);
    m.var(i) = std::pow(10.0, *genUniform(-6, 0));
  }
  return m;
}

struct KalmanResult {
  Eigen::VectorXd dx;
  Eigen::MatrixXd P;
};

/// The closed-form posterior moved to the tangent at x (FAST-LIO2: P = J^-1 P̂ J^-T with
/// J^-1 = Jr(x [-] x̂ |rot)): what an iterated update reports once it relinearised away from x̂.
Eigen::MatrixXd transported(const Eigen::MatrixXd& P, const StateLayout& layout,
                            const Eigen::VectorXd& e) {
  Eigen::MatrixXd J_inv = Eigen::MatrixXd::Identity(P.rows(), P.cols());
  J_inv.block<3, 3>(layout.rot().offset, layout.rot().offset) =
      so3::rightJacobian(layout.rot().of(e));
  return J_inv * P * J_inv.transpose();
}

KalmanResult closedFormKalman(const Eigen::MatrixXd& P, const LinearMeasurement& m) {
  const Eigen::MatrixXd H = m.C * selection(m.blocks, static_cast<int>(P.rows()));
  const Eigen::MatrixXd S = H * P * H.transpose() + Eigen::MatrixXd(m.var.asDiagonal());
  const Eigen::MatrixXd K = P * H.transpose() * S.inverse();
  return {K * m.y, (Eigen::MatrixXd::Identity(P.rows(), P.cols()) - K * H) * P};
}

// One linearisation with a linear measurement over any blocks (rotation included) is exactly
// the Kalman update: x̂ [+] K y and (I - K H) P.
RC_GTEST_PROP(Esikf, OneIterationEqualsClosedFormKalmanUpdate, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  const NavState x_hat = test::genNavState(num_cameras);
  const Eigen::MatrixXd P_hat = test::genSpd(layout.dim(), 1e-4, 1.0);
  const LinearMeasurement m = genLinearMeasurement(layout, x_hat, true);
  NavState x = x_hat;
  Eigen::MatrixXd P = P_hat;
  EsikfConfig config;
  config.max_iterations = 1;
  const EsikfReport report = esikfUpdate(x, P, layout, m, config);
  RC_ASSERT(report.updated);
  RC_ASSERT(report.iterations == 1);
  RC_ASSERT(report.rows == m.y.size());
  const KalmanResult kf = closedFormKalman(P_hat, m);
  checkClose(boxminus(x, x_hat, layout), kf.dx, 1e-9, 1e-7, "dx");
  checkClose(P, kf.P, 1e-10, 1e-6, "P");
  RC_ASSERT(P == P.transpose());
}

// Iterating changes nothing for a measurement linear in the vector blocks: the second
// linearisation's step vanishes and the filter reports convergence. The covariance is the
// closed-form one expressed at the relinearised point (the first step moved the rotation too,
// through the prior correlations).
RC_GTEST_PROP(Esikf, IteratingALinearMeasurementConvergesToTheKalmanUpdate, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  const NavState x_hat = test::genNavState(num_cameras);
  const Eigen::MatrixXd P_hat = test::genSpd(layout.dim(), 1e-4, 1.0);
  const LinearMeasurement m = genLinearMeasurement(layout, x_hat, false);
  NavState x = x_hat;
  Eigen::MatrixXd P = P_hat;
  const EsikfReport report = esikfUpdate(x, P, layout, m);
  RC_ASSERT(report.converged);
  RC_ASSERT(report.iterations <= 2);
  const KalmanResult kf = closedFormKalman(P_hat, m);
  const Eigen::VectorXd e = boxminus(x, x_hat, layout);
  checkClose(e, kf.dx, 1e-9, 1e-7, "dx");
  checkClose(P, transported(kf.P, layout, e), 1e-10, 1e-6, "P");
}

// With the rotation block the cost is still quadratic in e = x [-] x̂, so the iterated
// estimate (with the J^-1 prior term of FAST-LIO2 Eq. 18) is the same minimiser K y. Without
// the prior term the iteration would drift to a different point.
RC_GTEST_PROP(Esikf, IteratedEstimateWithRotationIsTheLinearGaussianMinimiser, ()) {
  const int num_cameras = *rc::gen::inRange(0, 3);
  const StateLayout layout(num_cameras);
  const NavState x_hat = test::genNavState(num_cameras);
  const Eigen::MatrixXd P_hat = test::genSpd(layout.dim(), 1e-3, 1.0);
  LinearMeasurement m = genLinearMeasurement(layout, x_hat, false);
  m.blocks.insert(m.blocks.begin(), layout.rot());
  Eigen::MatrixXd C_rot(m.C.rows(), 3);
  for (int i = 0; i < C_rot.rows(); ++i)
    for (int j = 0; j < 3; ++j) C_rot(i, j) = *genUniform(-2, 2);
  Eigen::MatrixXd C(m.C.rows(), m.C.cols() + 3);
  C << C_rot, m.C;
  m.C = C;
  for (int i = 0; i < m.y.size(); ++i) m.y(i) = *genUniform(-0.5, 0.5);
  // The cost is quadratic in e only while Log stays smooth: a minimiser with a rotation near
  // pi (where x [-] x̂ wraps) is not what this property is about: there the iteration need
  // not converge at all.
  const KalmanResult kf = closedFormKalman(P_hat, m);
  RC_PRE(layout.rot().of(kf.dx).norm() < 1.5);
  NavState x = x_hat;
  Eigen::MatrixXd P = P_hat;
  EsikfConfig config;
  config.max_iterations = 20;
  const EsikfReport report = esikfUpdate(x, P, layout, m, config);
  RC_ASSERT(report.converged);
  const Eigen::VectorXd e = boxminus(x, x_hat, layout);
  checkClose(e, kf.dx, 1e-8, 1e-6, "dx");
  checkClose(P, transported(kf.P, layout, e), 1e-9, 1e-5, "P");
}

// The update never increases the covariance: P⁻ - P⁺ is PSD and the trace does not grow.
RC_GTEST_PROP(Esikf, UpdateNeverIncreasesTheCovariance, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  const NavState x_hat = test::genNavState(num_cameras);
  const Eigen::MatrixXd P_hat = test::genSpd(layout.dim(), 1e-8, 10.0);
  const LinearMeasurement m = genLinearMeasurement(layout, x_hat, true);
  NavState x = x_hat;
  Eigen::MatrixXd P = P_hat;
  EsikfConfig config;
  config.max_iterations = 1;
  const EsikfReport report = esikfUpdate(x, P, layout, m, config);
  RC_ASSERT(report.updated);
  // Tolerance: P̂ spans 9 decades and rows have variances down to 1e-6, so the gain is computed
  // with a condition number up to ~1e9 (the closed form has the same): ~1e-10 relative rounding.
  const double scale = test::maxEigenvalue(P_hat);
  RC_ASSERT(test::minEigenvalue(P_hat - P) >= -1e-8 * scale);
  RC_ASSERT(P.trace() <= P_hat.trace() * (1.0 + 1e-12));
}

// Any random sequence of propagations and updates (random H, r and per-row variances down to
// 1e-12, i.e. nearly exact measurements) keeps P exactly symmetric and PSD.
RC_GTEST_PROP(Esikf, CovarianceStaysSymmetricPsdUnderPropagationAndUpdates, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const StateLayout layout(num_cameras);
  NavState x = test::genNavState(num_cameras);
  Eigen::MatrixXd P = test::genSpd(layout.dim(), 1e-10, 1.0);
  ImuNoise noise;
  noise.tau_random_walk = *rc::gen::element(0.0, 1e-3);
  const int ops = *rc::gen::inRange(1, 25);
  for (int op = 0; op < ops; ++op) {
    if (*rc::gen::inRange(0, 2) == 0) {
      propagateStep(x, P, genVector(-3, 3), genVector(-20, 20),
                    *rc::gen::inRange<int64_t>(1'000'000, 50'000'000), layout, noise);
    } else {
      const std::vector<StateBlock> blocks = genBlocks(layout, true);
      const int s = widthOf(blocks);
      const int rows = *rc::gen::inRange(1, 40);
      Eigen::MatrixXd H(rows, s);
      Eigen::VectorXd r(rows), var(rows);
      for (int i = 0; i < rows; ++i) {
        for (int j = 0; j < s; ++j) H(i, j) = *genUniform(-100, 100);
        r(i) = *genUniform(-1, 1);
        var(i) = std::pow(10.0, *genUniform(-12, 0));
      }
      const auto measure = [&](const NavState&, int, LinearizedMeasurement& out) {
        out = LinearizedMeasurement(blocks);
        out.addRows(H, r, var);
        return true;
      };
      EsikfConfig config;
      config.max_iterations = *rc::gen::inRange(1, 5);
      const EsikfReport report = esikfUpdate(x, P, layout, measure, config);
      RC_ASSERT(report.updated);
    }
    RC_ASSERT(P.allFinite());
    RC_ASSERT(P == P.transpose());
    const double scale = std::max(1e-300, test::maxEigenvalue(P));
    RC_ASSERT(test::minEigenvalue(P) >= -1e-12 * scale);
  }
}

/// A pose measurement (R_meas, p_meas) with rows r = [Log(R_meas^T Ř); p̌ - p_meas]: non-linear
/// in the rotation, Jacobian [Jr^-1(r_rot), 0; 0, I] over the rot and pos blocks.
struct PoseMeasurement {
  StateLayout layout;
  Eigen::Matrix3d R_meas;
  Eigen::Vector3d p_meas;
  double var_rot = 1e-8, var_pos = 1e-8;

  bool operator()(const NavState& x, int, LinearizedMeasurement& out) const {
    out = LinearizedMeasurement({layout.rot(), layout.pos()});
    const Eigen::Vector3d r_rot = so3::boxminus(x.R_w_b, R_meas);
    const Eigen::Matrix3d J = so3::rightJacobianInverse(r_rot);
    for (int i = 0; i < 3; ++i) {
      Eigen::Matrix<double, 1, 6> h = Eigen::Matrix<double, 1, 6>::Zero();
      h.head<3>() = J.row(i);
      out.addRow(h, r_rot(i), var_rot);
      h.setZero();
      h(3 + i) = 1.0;
      out.addRow(h, x.p_w(i) - p_meas(i), var_pos);
    }
    return true;
  }
};

RC_GTEST_PROP(Esikf, NonLinearPoseMeasurementConvergesToTheMeasuredPose, ()) {
  const StateLayout layout(1);
  NavState truth = test::genNavState(1);
  NavState x = truth;
  x.R_w_b = truth.R_w_b * so3::exp(genVector(-0.3, 0.3));
  x.p_w = truth.p_w + genVector(-0.5, 0.5);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim()) * 0.1;
  const PoseMeasurement m{layout, truth.R_w_b, truth.p_w};
  EsikfConfig config;
  config.stop_on_cost_rise = *rc::gen::arbitrary<bool>();
  const EsikfReport report = esikfUpdate(x, P, layout, m, config);
  RC_ASSERT(report.updated);
  RC_ASSERT(report.iterations >= 2);
  RC_ASSERT(report.final_cost <= report.initial_cost);
  RC_ASSERT(so3::boxminus(x.R_w_b, truth.R_w_b).norm() < 1e-5);
  RC_ASSERT((x.p_w - truth.p_w).norm() < 1e-5);
  // The measured blocks end with about the measurement's variance.
  RC_ASSERT(P(layout.pos().offset, layout.pos().offset) < 2e-8);
}

TEST(Esikf, NoValidRowsSkipsTheUpdateAndLeavesTheStateAlone) {
  const StateLayout layout(2);
  NavState x;
  x.tau = {1.0, 2.0};
  x.p_w = Eigen::Vector3d(1, 2, 3);
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  const NavState x0 = x;
  const Eigen::MatrixXd P0 = P;
  EsikfReport report =
      esikfUpdate(x, P, layout, [](const NavState&, int, LinearizedMeasurement&) { return false; });
  EXPECT_FALSE(report.updated);
  EXPECT_EQ(report.outcome, EsikfOutcome::kSkippedNoRows);
  EXPECT_NE(report.message.find("no valid rows"), std::string::npos);
  EXPECT_EQ(P, P0);
  EXPECT_EQ(x.p_w, x0.p_w);

  // Rows that are all rejected (NaN, var <= 0) are "no rows" too.
  report = esikfUpdate(x, P, layout, [&](const NavState&, int, LinearizedMeasurement& out) {
    out = LinearizedMeasurement({layout.pos()});
    EXPECT_FALSE(out.addRow(Eigen::RowVector3d(1, 0, 0), std::nan(""), 1.0));
    EXPECT_FALSE(out.addRow(Eigen::RowVector3d(1, 0, 0), 0.1, 0.0));
    EXPECT_FALSE(out.addRow(Eigen::RowVector2d(1, 0), 0.1, 1.0));
    return true;
  });
  EXPECT_EQ(report.outcome, EsikfOutcome::kSkippedNoRows);
  EXPECT_EQ(P, P0);
}

TEST(Esikf, MalformedMeasurementsAreRejectedWithAMessage) {
  const StateLayout layout(1);
  NavState x;
  x.tau = {1.0};
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  const Eigen::MatrixXd P0 = P;
  // Overlapping blocks.
  EsikfReport report =
      esikfUpdate(x, P, layout, [&](const NavState&, int, LinearizedMeasurement& out) {
        out = LinearizedMeasurement({layout.pos(), StateBlock{layout.pos().offset + 1, 3}});
        out.addRow(Eigen::RowVectorXd::Ones(6), 0.1, 1.0);
        return true;
      });
  EXPECT_EQ(report.outcome, EsikfOutcome::kSkippedInvalid);
  EXPECT_NE(report.message.find("overlap"), std::string::npos);
  // A block outside the layout.
  report = esikfUpdate(x, P, layout, [&](const NavState&, int, LinearizedMeasurement& out) {
    out = LinearizedMeasurement({StateBlock{layout.dim(), 1}});
    out.addRow(Eigen::RowVectorXd::Ones(1), 0.1, 1.0);
    return true;
  });
  EXPECT_EQ(report.outcome, EsikfOutcome::kSkippedInvalid);
  EXPECT_NE(report.message.find("outside"), std::string::npos);
  EXPECT_EQ(P, P0);
  // Wrong covariance size.
  Eigen::MatrixXd P_small = Eigen::MatrixXd::Identity(3, 3);
  report = esikfUpdate(x, P_small, layout,
                       [](const NavState&, int, LinearizedMeasurement&) { return true; });
  EXPECT_EQ(report.outcome, EsikfOutcome::kSkippedInvalid);
}

TEST(Esikf, StopsWhenTheCostRisesAndKeepsTheLowerCostLinearisation) {
  const StateLayout layout(0);
  NavState x;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  // Iteration 1 sees a residual of 1 m on p.x; from iteration 2 on a much larger one.
  const auto measure = [&](const NavState&, int iteration, LinearizedMeasurement& out) {
    out = LinearizedMeasurement({layout.pos()});
    out.addRow(Eigen::RowVector3d(1, 0, 0), iteration == 1 ? 1.0 : 10.0, 0.01);
    return true;
  };
  EsikfConfig config;
  config.stop_on_cost_rise = true;
  NavState x1 = x;
  Eigen::MatrixXd P1 = P;
  const EsikfReport report = esikfUpdate(x1, P1, layout, measure, config);
  EXPECT_EQ(report.outcome, EsikfOutcome::kCostRose);
  EXPECT_EQ(report.iterations, 1);
  EXPECT_TRUE(report.updated);
  EXPECT_NE(report.message.find("cost rose"), std::string::npos);
  // FAST-LIVO2 / Alg. 1: the state of the accepted linearisation, its posterior covariance.
  EXPECT_EQ(x1.p_w, x.p_w);
  EXPECT_NEAR(P1(layout.pos().offset, layout.pos().offset), 0.01 / 1.01, 1e-12);
  // Without the flag the same measurement iterates on.
  NavState x2 = x;
  Eigen::MatrixXd P2 = P;
  const EsikfReport plain = esikfUpdate(x2, P2, layout, measure, EsikfConfig{});
  EXPECT_GT(plain.iterations, 1);
}

TEST(Esikf, RowsLostInALaterIterationKeepTheLastSolvedStep) {
  const StateLayout layout(0);
  NavState x;
  Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  const auto measure = [&](const NavState&, int iteration, LinearizedMeasurement& out) {
    if (iteration > 1) return false;
    out = LinearizedMeasurement({layout.pos()});
    out.addRow(Eigen::RowVector3d(1, 0, 0), -1.0, 1.0);
    return true;
  };
  const EsikfReport report = esikfUpdate(x, P, layout, measure);
  EXPECT_EQ(report.outcome, EsikfOutcome::kRowsLost);
  EXPECT_TRUE(report.updated);
  EXPECT_EQ(report.iterations, 1);
  EXPECT_NEAR(x.p_w.x(), 0.5, 1e-12);  // r + H dx = 0 halfway with equal prior and noise
  EXPECT_NEAR(P(layout.pos().offset, layout.pos().offset), 0.5, 1e-12);
}

TEST(EsikfCovariance, ClampsNegativeEigenvaluesAndSymmetrises) {
  Eigen::MatrixXd P(3, 3);
  P << 1.0, 0.0, 0.0,     //
      0.0, -1e-9, 1e-12,  //
      0.0, 0.0, 2.0;
  EXPECT_EQ(symmetrizeAndClampPsd(P, 0.0), 1);
  EXPECT_EQ(P, P.transpose());
  EXPECT_GE(test::minEigenvalue(P), -1e-15);
  Eigen::MatrixXd Q = Eigen::MatrixXd::Identity(2, 2);
  EXPECT_EQ(symmetrizeAndClampPsd(Q, 1e-14), 0);
  EXPECT_EQ(Q, Eigen::MatrixXd::Identity(2, 2));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Constant(2, 2, std::numeric_limits<double>::infinity());
  EXPECT_EQ(symmetrizeAndClampPsd(bad, 0.0), -1);
}

// The clamp's shortcut (a Cholesky test instead of the eigen-decomposition when no eigenvalue
// is near the floor) changes nothing: on random symmetric matrices whose eigenvalues are either
// well above or well below floor_rel * lambda_max, it raises exactly the ones below, and a matrix
// with none below is only symmetrised.
RC_GTEST_PROP(EsikfCovariance, ClampRaisesExactlyTheEigenvaluesBelowTheFloor, ()) {
  const int n = *rc::gen::inRange(2, 25);
  const double floor_rel = *rc::gen::element(0.0, 1e-14, 1e-9, 1e-4);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd V = qr.householderQ();
  Eigen::VectorXd lambda(n);
  lambda(0) = 1.0;  // lambda_max
  int below = 0;
  for (int i = 1; i < n; ++i) {
    const double log_ratio = std::uniform_real_distribution<double>(-16.0, 0.0)(rng);
    lambda(i) = std::pow(10.0, log_ratio) * (std::bernoulli_distribution(0.1)(rng) ? -1.0 : 1.0);
    const double floor = floor_rel;  // lambda_max = 1
    // Away from the floor by a factor 10 (and from 0 by 1e-13, the decomposition's rounding).
    if (std::abs(lambda(i)) < 1e-13 || (lambda(i) > 0.1 * floor && lambda(i) < 10.0 * floor)) {
      lambda(i) = 1e-3;
    }
    if (lambda(i) < floor) ++below;
  }
  const Eigen::MatrixXd P0 = V * lambda.asDiagonal() * V.transpose();
  Eigen::MatrixXd P = P0;
  RC_ASSERT(symmetrizeAndClampPsd(P, floor_rel) == below);
  if (below == 0) RC_ASSERT(P == Eigen::MatrixXd(0.5 * (P0 + P0.transpose())));
}

}  // namespace
}  // namespace omnilivo
