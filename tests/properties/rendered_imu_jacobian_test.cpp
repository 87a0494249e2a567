// IMU propagation's transition matrix F (imu_propagation.h transitionMatrix) along a drawn
// trajectory: at every IMU sample of the first half second of walking, with the TRUE state there
// (pose, velocity, the simulated biases) and the reading held over the interval as propagation
// holds it (the mean of the two samples), F's columns equal central differences of the discrete
// step propagateNominal at x [+] h e_k, measured by boxminus from the step at x.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "estimator/core/imu_propagation.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_frames.h"
#include "tests/drawn/drawn_gen.h"

namespace omnilivo::drawn {
namespace rendered_imu {
namespace {

constexpr double kStep = 1e-6;
constexpr double kWindowS = 0.5;  // seconds of walking checked
// Relative error |num - an| / |an| of a column (measured: up to 1.1e-9 over 12 drawn cases,
// round-off of the step's positions at metres).
constexpr double kMaxColumnError = 5e-9;

DRAWN_PROP(RenderedJacobian, ImuTransitionEqualsCentralDifferences, kDefaultDrawnCases) {
  const DrawnCase c = *genDrawnCase(DrawnParams{});
  const double walk_s = c.scenario.trajectory.walk.static_start_s;
  const DrawnFrames frames = simulateFrames(c.scenario, c.run, walk_s + kWindowS, false);
  RC_ASSERT(frames.ok());
  const StateLayout layout(frames.numCameras());
  double worst = 0.0;
  int worst_col = 0, steps = 0;
  double worst_t = 0.0;
  for (size_t i = 0; i + 1 < frames.imu.size(); ++i) {
    if (frames.seconds(frames.imu[i].t_ns) < walk_s) continue;
    const ImuTruth& truth = frames.imu_truth[i];
    NavState x;
    x.t_ns = truth.t_ns;
    x.R_w_b = truth.T_w_b.linear();
    x.p_w = truth.T_w_b.translation();
    x.v_w = truth.v_w;
    x.bg = truth.gyro_bias;
    x.ba = truth.accel_bias;
    x.tau.assign(static_cast<size_t>(frames.numCameras()), 1.0);
    const Eigen::Vector3d gyro = 0.5 * (frames.imu[i].gyro_b + frames.imu[i + 1].gyro_b);
    const Eigen::Vector3d accel = 0.5 * (frames.imu[i].accel_b + frames.imu[i + 1].accel_b);
    const double dt = 1e-9 * static_cast<double>(frames.imu[i + 1].t_ns - frames.imu[i].t_ns);
    const Eigen::MatrixXd F = transitionMatrix(x, gyro, accel, dt, layout);
    const NavState y = propagateNominal(x, gyro, accel, dt);
    for (int k = 0; k < layout.dim(); ++k) {
      Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
      dx(k) = kStep;
      const Eigen::VectorXd d_plus =
          boxminus(propagateNominal(boxplus(x, dx, layout), gyro, accel, dt), y, layout);
      const Eigen::VectorXd d_minus =
          boxminus(propagateNominal(boxplus(x, -dx, layout), gyro, accel, dt), y, layout);
      const Eigen::VectorXd num = (d_plus - d_minus) / (2.0 * kStep);
      const double rel = (num - F.col(k)).norm() / F.col(k).norm();
      if (rel > worst) {
        worst = rel;
        worst_col = k;
        worst_t = frames.seconds(x.t_ns);
      }
    }
    ++steps;
  }
  std::printf(
      "[ rendered ] %s\n  %d IMU steps of %.1f s walking; worst column %s relative error %.2e "
      "(at t = %.3f s; at most %.0e), step %.0e; simulated in %.1f s\n",
      describe(c).c_str(), steps, kWindowS, layout.nameOf(worst_col).c_str(), worst, worst_t,
      kMaxColumnError, kStep, frames.wall_s);
  std::fflush(stdout);
  RC_ASSERT(steps > 0);
  if (worst > kMaxColumnError) {
    RC_FAIL("column " + layout.nameOf(worst_col) + " at t = " + std::to_string(worst_t) +
            " s differs from central differences by " + std::to_string(worst) + " relative");
  }
}

}  // namespace
}  // namespace rendered_imu
}  // namespace omnilivo::drawn
