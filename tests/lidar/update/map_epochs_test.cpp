// The tracked map error (lidar/update/map_epochs.h): on a linear-Gaussian model, any sequence of
// epoch creations, propagations, updates and merges must leave the tracker's (P, Cov(δx, a),
// Cov(a)) equal to the explicit joint covariance of [δx; a_1 .. a_K] under the Schmidt (consider)
// filter that never corrects a, and the state's increment equal to that filter's.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <random>

#include "estimator/core/imu_propagation.h"
#include "estimator/core/so3.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/update/map_epochs.h"
#include "tests/lidar/lidar_test_util.h"

namespace omnilivo {
namespace {

using test::randomSpd;
using test::relativeError;

Eigen::MatrixXd randomMatrix(std::mt19937_64& rng, int rows, int cols, double scale) {
  std::normal_distribution<double> g(0.0, scale);
  Eigen::MatrixXd A(rows, cols);
  for (int i = 0; i < A.size(); ++i) A.data()[i] = g(rng);
  return A;
}

/// A state with `cams` exposures at a random pose (and velocity).
NavState randomState(std::mt19937_64& rng, int cams) {
  std::normal_distribution<double> g(0.0, 1.0);
  NavState x;
  x.tau.assign(static_cast<size_t>(cams), 1.0);
  x.R_w_b = so3::exp(Eigen::Vector3d(g(rng), g(rng), g(rng)));
  x.p_w = Eigen::Vector3d(g(rng), g(rng), g(rng));
  x.v_w = Eigen::Vector3d(g(rng), g(rng), g(rng));
  return x;
}

/// The explicit joint filter of z = [δx; a_1 .. a_K] (epochs in creation order).
struct Joint {
  Eigen::MatrixXd Sz;
  int n = 0;
  int k() const { return static_cast<int>((Sz.rows() - n) / 6); }
};

Eigen::MatrixXd poseSelector(const StateLayout& layout) {  // E (n x 6)
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(layout.dim(), 6);
  const std::array<int, 6> idx = poseIndices(layout);
  for (int i = 0; i < 6; ++i) E(idx[i], i) = 1.0;
  return E;
}

void jointAddEpoch(const StateLayout& layout, const NavState& x, Joint* j) {
  // a_new = J_ins E^T δx: z' = T z with T = [I; J_ins E^T 0].
  const int m = static_cast<int>(j->Sz.rows());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(m + 6, m);
  T.topRows(m).setIdentity();
  T.block(m, 0, 6, j->n) = worldAnchorJacobian(x.R_w_b, x.p_w) * poseSelector(layout).transpose();
  j->Sz = T * j->Sz * T.transpose();
}

void jointPropagate(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q, Joint* j) {
  const int m = static_cast<int>(j->Sz.rows());
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(m, m);
  Phi.topLeftCorner(j->n, j->n) = F;
  j->Sz = Phi * j->Sz * Phi.transpose();
  j->Sz.topLeftCorner(j->n, j->n) += Q;
}

/// r = H (E^T δx - m) + v, m = Σ_e M_e a_e + f: the consider update, δx's increment in *dx.
void jointUpdate(const StateLayout& layout, const MapErrorModel& model, const MapEpochs& tracker,
                 const Eigen::MatrixXd& H, const Eigen::MatrixXd& R, const Eigen::VectorXd& r,
                 Joint* j, Eigen::VectorXd* dx) {
  const int m = static_cast<int>(j->Sz.rows());
  Eigen::MatrixXd Hz = Eigen::MatrixXd::Zero(H.rows(), m);
  Hz.leftCols(j->n) = H * poseSelector(layout).transpose();
  for (const EpochMixing& mix : model.mixing) {
    const int s = tracker.slotOf(mix.epoch);
    if (s >= 0) Hz.middleCols(j->n + 6 * s, 6) -= H * mix.M;
  }
  const Eigen::MatrixXd Rz = R + H * model.sigma_fit * H.transpose();
  const Eigen::MatrixXd S = Hz * j->Sz * Hz.transpose() + Rz;
  const Eigen::MatrixXd S_inv = S.ldlt().solve(Eigen::MatrixXd::Identity(S.rows(), S.cols()));
  const Eigen::MatrixXd K_x = j->Sz.topRows(j->n) * Hz.transpose() * S_inv;  // the x rows only
  *dx = K_x * r;
  const Eigen::MatrixXd KHS = K_x * Hz * j->Sz;  // n x m
  j->Sz.topRows(j->n) -= KHS;
  j->Sz.leftCols(j->n) -= KHS.transpose();
  j->Sz.topLeftCorner(j->n, j->n) += K_x * S * K_x.transpose();
  j->Sz = 0.5 * (j->Sz + j->Sz.transpose());
}

void jointDrop(int slot, Joint* j) {
  const int m = static_cast<int>(j->Sz.rows());
  std::vector<int> keep;
  for (int i = 0; i < m; ++i) {
    if (i < j->n + 6 * slot || i >= j->n + 6 * slot + 6) keep.push_back(i);
  }
  Eigen::MatrixXd S(keep.size(), keep.size());
  for (size_t a = 0; a < keep.size(); ++a) {
    for (size_t b = 0; b < keep.size(); ++b) S(a, b) = j->Sz(keep[a], keep[b]);
  }
  j->Sz = S;
}

/// The tracker's P, Cov(δx, a), Cov(a) equal the joint's.
void assertMatches(const Eigen::MatrixXd& P, const MapEpochs& tracker, const Joint& j) {
  RC_ASSERT(tracker.numEpochs() == j.k());
  RC_ASSERT(relativeError(P, j.Sz.topLeftCorner(j.n, j.n)) < 1e-7);
  if (j.k() == 0) return;
  RC_ASSERT(relativeError(tracker.crossCovariance(), j.Sz.topRightCorner(j.n, 6 * j.k())) < 1e-7);
  RC_ASSERT(relativeError(tracker.anchorCovariance(),
                          j.Sz.bottomRightCorner(6 * j.k(), 6 * j.k())) < 1e-7);
}

RC_GTEST_PROP(MapEpochs, AreTheJointConsiderFilterUnderAnySequence, ()) {
  const int cams = *rc::gen::inRange(0, 3);
  const StateLayout layout(cams);
  const int n = layout.dim();
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  NavState x = randomState(rng, cams);
  Eigen::MatrixXd P = randomSpd(rng, n, 0.1);
  MapEpochs tracker;
  Joint joint{P, n};
  int64_t t_ns = 0;
  const int ops = *rc::gen::inRange(1, 12);
  for (int op = 0; op < ops; ++op) {
    const int kind = op == 0 ? 0 : *rc::gen::inRange(0, 4);
    if (kind == 0) {  // a new epoch at the current pose
      tracker.addEpoch(x, P, layout, t_ns);
      jointAddEpoch(layout, x, &joint);
    } else if (kind == 1) {  // propagation: δx' = F δx + w (F changes the IMU rows only)
      Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n, n);
      F.topRows(layout.imuDim()) += randomMatrix(rng, layout.imuDim(), n, 0.2);
      const Eigen::MatrixXd Q = randomSpd(rng, n, 0.02);
      P = F * P * F.transpose() + Q;
      *tracker.mutableCrossCovariance() = F * tracker.crossCovariance();
      jointPropagate(F, Q, &joint);
      t_ns += 100'000'000;
    } else if (kind == 2 && tracker.numEpochs() > 0) {  // an update against some epochs
      MapErrorModel model;
      for (int id : tracker.ids()) {
        if (*rc::gen::inRange(0, 3) > 0) {
          model.mixing.push_back(EpochMixing{id, Matrix6d(randomMatrix(rng, 6, 6, 0.5))});
        }
      }
      model.sigma_fit = randomSpd(rng, 6, 0.01);
      const int rows = *rc::gen::inRange(1, 12);
      const Eigen::MatrixXd H = randomMatrix(rng, rows, 6, 1.0);
      Eigen::MatrixXd R = Eigen::MatrixXd::Zero(rows, rows);
      for (int i = 0; i < rows; ++i) R(i, i) = 1e-4 * std::exp(2.0 * g(rng));
      const Eigen::VectorXd r = randomMatrix(rng, rows, 1, 0.1);

      const NavState x_prior = x;
      const EpochRelativeUpdate u = tracker.enter(model, layout, x, &P);
      // The Kalman update of y (as the ESIKF gives it): r = H E^T y + v on prior Cov(y) = P.
      const Eigen::MatrixXd Hy = H * poseSelector(layout).transpose();
      const Eigen::MatrixXd S = Hy * P * Hy.transpose() + R;
      const Eigen::MatrixXd K =
          P * Hy.transpose() * S.ldlt().solve(Eigen::MatrixXd::Identity(rows, rows));
      NavState x_post = boxplus(x, K * r, layout);
      P = P - K * S * K.transpose();
      tracker.leave(u, layout, &x_post, &P);
      // No tracked epoch named: the plain update, which still changes Cov(δx, a).
      RC_ASSERT(u.active == !model.mixing.empty());
      Eigen::VectorXd dx_joint;
      jointUpdate(layout, u.active ? model : MapErrorModel{}, tracker, H, R, r, &joint, &dx_joint);
      RC_ASSERT(relativeError(boxminus(x_post, x_prior, layout), dx_joint) < 1e-6);
      x = x_post;
    } else if (kind == 3 && tracker.numEpochs() >= 2) {  // the cap: one merge
      const auto [from, into] = tracker.mergeCandidate(tracker.numEpochs() - 1);
      RC_ASSERT(from >= 0);
      RC_ASSERT(from != tracker.currentEpoch());
      const int slot = tracker.slotOf(from);
      RC_ASSERT(std::abs(slot - tracker.slotOf(into)) == 1);
      tracker.merge(from, into);
      jointDrop(slot, &joint);
    }
    assertMatches(P, tracker, joint);
  }
  // The joint covariance the tracker implies is a covariance.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(joint.Sz);
  RC_ASSERT(es.eigenvalues().minCoeff() > -1e-9 * joint.Sz.norm());
}

/// The propagation rule: Cov(δx, a) <- F Cov(δx, a), F the step's transition (a is constant).
RC_GTEST_PROP(MapEpochs, CrossCovariancePropagatesWithTheTransition, ()) {
  const int cams = *rc::gen::inRange(0, 3);
  const StateLayout layout(cams);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  std::normal_distribution<double> g(0.0, 1.0);
  NavState x = randomState(rng, cams);
  const Eigen::Vector3d gyro(g(rng), g(rng), g(rng));
  const Eigen::Vector3d accel(g(rng), g(rng), 9.8 + g(rng));
  const int64_t dt_ns = *rc::gen::inRange<int64_t>(1'000'000, 20'000'000);
  const Eigen::MatrixXd F =
      transitionMatrix(x, gyro, accel, 1e-9 * static_cast<double>(dt_ns), layout);
  Eigen::MatrixXd P = randomSpd(rng, layout.dim(), 0.1);
  const Eigen::MatrixXd cross0 = randomMatrix(rng, layout.dim(), 6 * *rc::gen::inRange(1, 4), 0.1);
  Eigen::MatrixXd cross = cross0;
  propagateStep(x, P, gyro, accel, dt_ns, layout, ImuNoise{}, &cross);
  RC_ASSERT(relativeError(cross, F * cross0) < 1e-12);
}

/// An epoch's anchor is the pose error at creation: Cov(a) = worldAnchorCovariance(pose block),
/// Cov(δx, a) = P E J_ins^T; retain() keeps exactly the epochs with voxels.
TEST(MapEpochs, AnchorIsThePoseErrorAtCreationAndRetainDropsEmptyEpochs) {
  const StateLayout layout(1);
  std::mt19937_64 rng(7);
  NavState x;
  x.tau.assign(1, 1.0);
  x.R_w_b = so3::exp(Eigen::Vector3d(0.3, -0.2, 1.0));
  x.p_w = Eigen::Vector3d(4.0, -2.0, 1.0);
  const Eigen::MatrixXd P = randomSpd(rng, layout.dim(), 0.1);
  MapEpochs tracker;
  EXPECT_EQ(tracker.currentEpoch(), -1);
  const int e0 = tracker.addEpoch(x, P, layout, 0);
  const int e1 = tracker.addEpoch(x, P, layout, 1'000'000'000);
  EXPECT_EQ(tracker.currentEpoch(), e1);
  EXPECT_EQ(tracker.currentEpochStartNs(), 1'000'000'000);
  const Matrix6d cov_pose = poseCovariance(P, layout);
  const Matrix6d expected = worldAnchorCovariance(x.R_w_b, x.p_w, cov_pose);
  EXPECT_LT(relativeError(tracker.anchorCovariance().block(0, 0, 6, 6), expected), 1e-12);
  // Two epochs at the same pose error are the same random variable.
  EXPECT_LT(relativeError(tracker.anchorCovariance().block(0, 6, 6, 6), expected), 1e-12);
  const Eigen::MatrixXd E = poseSelector(layout);
  EXPECT_LT(relativeError(tracker.crossCovariance().leftCols(6),
                          P * E * worldAnchorJacobian(x.R_w_b, x.p_w).transpose()),
            1e-12);
  tracker.retain({{e0, 0}, {e1, 3}});
  ASSERT_EQ(tracker.numEpochs(), 1);
  EXPECT_EQ(tracker.ids()[0], e1);
  EXPECT_EQ(tracker.currentEpoch(), e1);
  tracker.retain({});
  EXPECT_EQ(tracker.numEpochs(), 0);
  EXPECT_EQ(tracker.currentEpoch(), -1);
  EXPECT_EQ(tracker.crossCovariance().rows(), layout.dim());
  EXPECT_EQ(tracker.crossCovariance().cols(), 0);
}

}  // namespace
}  // namespace omnilivo
