#pragma once
// RapidCheck generators for SO(3)/SE(3) test inputs (random values mixed with the edge cases
// theta ~ 0 and theta ~ pi) and central-difference Jacobians on the manifold.

#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/core/se3.h"
#include "estimator/core/so3.h"

namespace omnilivo::test {

using ::omnilivo::kPi;  // estimator/core/math_constants.h

/// Uniform double in [lo, hi] on a grid of 2^30 steps (shrinks towards lo).
inline rc::Gen<double> genUniform(double lo, double hi) {
  constexpr int64_t kSteps = int64_t{1} << 30;
  return rc::gen::map(rc::gen::inRange<int64_t>(0, kSteps + 1), [lo, hi](int64_t i) {
    return lo + (hi - lo) * (static_cast<double>(i) / static_cast<double>(kSteps));
  });
}

/// Unit vector: coordinate axes and diagonals (exact special cases of the near-pi Log) or random.
inline rc::Gen<Eigen::Vector3d> genAxis() {
  const std::vector<Eigen::Vector3d> special = {Eigen::Vector3d::UnitX(),
                                                Eigen::Vector3d::UnitY(),
                                                Eigen::Vector3d::UnitZ(),
                                                -Eigen::Vector3d::UnitX(),
                                                Eigen::Vector3d(1, 1, 0).normalized(),
                                                Eigen::Vector3d(1, -1, 1).normalized()};
  auto random =
      rc::gen::map(rc::gen::tuple(genUniform(-1, 1), genUniform(-1, 1), genUniform(-1, 1)),
                   [](const std::tuple<double, double, double>& t) {
                     const Eigen::Vector3d v(std::get<0>(t), std::get<1>(t), std::get<2>(t));
                     return v.norm() < 1e-3 ? Eigen::Vector3d(Eigen::Vector3d::UnitX())
                                            : Eigen::Vector3d(v.normalized());
                   });
  return rc::gen::weightedOneOf<Eigen::Vector3d>(
      {{1, rc::gen::elementOf(special)}, {3, std::move(random)}});
}

/// Rotation angle in [0, max_angle] mixing tiny angles, angles near pi (pi - eps for the given
/// eps list, when <= max_angle) and uniform ones.
inline rc::Gen<double> genAngle(double max_angle = kPi,
                                std::vector<double> pi_eps = {0.0, 1e-10, 1e-6, 1e-3}) {
  std::vector<double> near_pi;
  for (double eps : pi_eps) {
    if (kPi - eps <= max_angle) near_pi.push_back(kPi - eps);
  }
  const std::vector<double> tiny = {0.0, 1e-12, 1e-8, 1e-6, 1e-3};
  if (near_pi.empty()) near_pi.push_back(max_angle);
  return rc::gen::weightedOneOf<double>({{1, rc::gen::elementOf(tiny)},
                                         {2, genUniform(0.0, max_angle)},
                                         {1, rc::gen::elementOf(near_pi)}});
}

/// Angles for checks that perturb Log by +-h = 1e-6 and must not cross theta = pi.
inline rc::Gen<double> genAngleForLog() { return genAngle(kPi, {1e-3, 1e-4, 1e-5}); }

inline rc::Gen<Eigen::Vector3d> genRotationVector(rc::Gen<double> angle) {
  return rc::gen::map(rc::gen::tuple(genAxis(), std::move(angle)),
                      [](const std::tuple<Eigen::Vector3d, double>& t) {
                        return Eigen::Vector3d(std::get<0>(t) * std::get<1>(t));
                      });
}
inline rc::Gen<Eigen::Vector3d> genRotationVector() { return genRotationVector(genAngle()); }

/// Rotation matrices: Exp of generated vectors, plus exact half turns (2 a a^T - I).
inline rc::Gen<Eigen::Matrix3d> genRotation() {
  auto from_exp =
      rc::gen::map(genRotationVector(), [](const Eigen::Vector3d& w) { return so3::exp(w); });
  auto half_turn = rc::gen::map(genAxis(), [](const Eigen::Vector3d& a) {
    return Eigen::Matrix3d(2.0 * a * a.transpose() - Eigen::Matrix3d::Identity());
  });
  return rc::gen::weightedOneOf<Eigen::Matrix3d>(
      {{4, std::move(from_exp)}, {1, std::move(half_turn)}});
}

/// Translation: zero, tiny or uniform in [-10, 10]^3 m.
inline rc::Gen<Eigen::Vector3d> genTranslation() {
  auto uniform =
      rc::gen::map(rc::gen::tuple(genUniform(-10, 10), genUniform(-10, 10), genUniform(-10, 10)),
                   [](const std::tuple<double, double, double>& t) {
                     return Eigen::Vector3d(std::get<0>(t), std::get<1>(t), std::get<2>(t));
                   });
  return rc::gen::weightedOneOf<Eigen::Vector3d>(
      {{1, rc::gen::element(Eigen::Vector3d(Eigen::Vector3d::Zero()),
                            Eigen::Vector3d(1e-9, -2e-9, 3e-9))},
       {4, std::move(uniform)}});
}

inline rc::Gen<se3::Vector6d> genTangent(rc::Gen<double> angle) {
  return rc::gen::map(rc::gen::tuple(genRotationVector(std::move(angle)), genTranslation()),
                      [](const std::tuple<Eigen::Vector3d, Eigen::Vector3d>& t) {
                        se3::Vector6d xi;
                        xi << std::get<0>(t), std::get<1>(t);
                        return xi;
                      });
}
inline rc::Gen<se3::Vector6d> genTangent() { return genTangent(genAngle()); }

inline rc::Gen<Eigen::Isometry3d> genPose() {
  return rc::gen::map(rc::gen::tuple(genRotation(), genTranslation()),
                      [](const std::tuple<Eigen::Matrix3d, Eigen::Vector3d>& t) {
                        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
                        T.linear() = std::get<0>(t);
                        T.translation() = std::get<1>(t);
                        return T;
                      });
}

/// Names the regime of a rotation angle, for the case distribution RapidCheck prints.
inline std::string angleRegime(double theta) {
  if (theta == 0.0) return "theta = 0";
  if (theta <= 1e-3) return "tiny theta";
  if (std::abs(theta - kPi) < 1e-14) return "theta = pi";
  if (std::abs(theta - kPi) <= 1e-3) return "theta near pi";
  return theta < kPi ? "random theta < pi" : "random theta > pi";
}
/// Tags the current RapidCheck case with angleRegime(theta).
inline void tagAngle(double theta) { RC_TAG(angleRegime(theta)); }

/// Central differences: column i = (g(h e_i) - g(-h e_i)) / 2h, g: R^N -> R^M with g(0) = 0.
template <int M, int N, typename G>
Eigen::Matrix<double, M, N> numericJacobian(const G& g, double h = 1e-6) {
  Eigen::Matrix<double, M, N> J;
  for (int i = 0; i < N; ++i) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    d(i) = h;
    const Eigen::Matrix<double, M, 1> plus = g(d);
    d(i) = -h;
    const Eigen::Matrix<double, M, 1> minus = g(d);
    J.col(i) = (plus - minus) / (2.0 * h);
  }
  return J;
}

/// Fails the current RapidCheck case unless |a - b| <= atol + rtol |b| element by element.
template <typename A, typename B>
void checkClose(const Eigen::MatrixBase<A>& actual, const Eigen::MatrixBase<B>& expected,
                double atol, double rtol, const std::string& what) {
  const auto diff = (actual - expected).array().abs().eval();
  const auto bound = (atol + rtol * expected.array().abs()).eval();
  if ((diff <= bound).all() && actual.allFinite()) return;
  std::ostringstream os;
  os.precision(17);
  os << what << ": max |diff| = " << diff.maxCoeff() << "\nactual:\n"
     << actual << "\nexpected:\n"
     << expected;
  RC_FAIL(os.str());
}

/// Tolerances for central differences with h = 1e-6 on quantities of size <= ~30.
inline constexpr double kJacAtol = 1e-6;
inline constexpr double kJacRtol = 1e-6;

}  // namespace omnilivo::test

namespace Eigen {
// Found by argument-dependent lookup: RapidCheck prints poses in counterexamples with it.
inline void showValue(const Isometry3d& T, std::ostream& os) {
  os.precision(17);
  os << "\n" << T.matrix();
}
}  // namespace Eigen
