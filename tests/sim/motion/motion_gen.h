#pragma once
// RapidCheck helpers shared by the motion tests: bounded doubles, rotations, random splines.

#include <cmath>
#include <vector>

#include <rapidcheck.h>
#include <Eigen/Core>

#include "estimator/core/so3.h"
#include "sim/motion/bspline_se3.h"
#include "sim/motion/trajectory.h"

namespace omnilivo::motion_test {

/// A double in [lo, hi] on a grid of 1e6 steps (shrinks towards lo).
inline double real(double lo, double hi) {
  const int64_t k = *rc::gen::inRange<int64_t>(0, 1000001);
  return lo + (hi - lo) * static_cast<double>(k) / 1e6;
}

inline Eigen::Vector3d vec(double lo, double hi) {
  return Eigen::Vector3d(real(lo, hi), real(lo, hi), real(lo, hi));
}

/// A random spline: N control points, neighbouring rotations at most max_step_rad apart.
inline BSplineSE3 randomSpline(int min_n, int max_n, double max_step_rad) {
  const int n = *rc::gen::inRange(min_n, max_n + 1);
  const double dt = real(0.05, 0.5);
  const double t0 = real(-5.0, 5.0);
  std::vector<Eigen::Matrix3d> R(n);
  std::vector<Eigen::Vector3d> p(n);
  R[0] = so3::exp(vec(-3.0, 3.0));
  p[0] = vec(-5.0, 5.0);
  for (int i = 1; i < n; ++i) {
    Eigen::Vector3d step = vec(-1.0, 1.0);
    if (step.norm() > 1.0) step.normalize();
    R[i] = R[i - 1] * so3::exp(max_step_rad * step);
    p[i] = p[i - 1] + vec(-1.0, 1.0);
  }
  return BSplineSE3::create(t0, dt, R, p).value();
}

}  // namespace omnilivo::motion_test
