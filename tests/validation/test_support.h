#pragma once
// Helpers for the validation tests: deterministic random trajectories, RapidCheck generators for
// rigid/similarity transforms, a scratch directory per test, and the path of a ../shared/testdata
// file.

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <Eigen/Geometry>

#include "estimator/types/trajectory.h"
#include "tests/support/shared_data.h"

namespace omnilivo::test {

/// A fresh directory under testing::TempDir() (never the source tree), removed with its files
/// when the object goes away.
class ScratchDir {
 public:
  ScratchDir() {
    std::string templ = testing::TempDir() + "omnilivo_validation_XXXXXX";
    const char* dir = mkdtemp(templ.data());
    EXPECT_NE(dir, nullptr);
    dir_ = dir == nullptr ? testing::TempDir() : std::string(dir);
    owned_ = dir != nullptr;
  }
  ~ScratchDir() {
    std::error_code ec;
    if (owned_) {
      std::filesystem::remove_all(dir_, ec);
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  std::string file(const std::string& name) const { return dir_ + "/" + name; }
  const std::string& path() const { return dir_; }

 private:
  std::string dir_;
  bool owned_ = false;
};

inline void writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
}

/// A smooth, well spread 3D trajectory with irregular stamps (10-40 ms apart) and rotations of
/// up to ~pi, fully determined by `seed`.
inline Trajectory makeRandomTrajectory(uint64_t seed, size_t n) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto uni = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
  double amp[3][3], freq[3][3], phase[3][3], wamp[3], wfreq[3], wphase[3];
  for (int a = 0; a < 3; ++a) {
    for (int k = 0; k < 3; ++k) {
      amp[a][k] = uni(0.3, 3.0);
      freq[a][k] = uni(0.05, 0.6);
      phase[a][k] = uni(0.0, 2 * M_PI);
    }
    wamp[a] = uni(0.2, 1.8);
    wfreq[a] = uni(0.05, 0.4);
    wphase[a] = uni(0.0, 2 * M_PI);
  }
  Trajectory traj;
  int64_t t_ns = static_cast<int64_t>(uni(0.0, 1000.0) * 1e9);
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * 0.025;
    Eigen::Vector3d p, w;
    for (int a = 0; a < 3; ++a) {
      p(a) = 0.0;
      for (int k = 0; k < 3; ++k) {
        p(a) += amp[a][k] * std::sin(2 * M_PI * freq[a][k] * t + phase[a][k]);
      }
      w(a) = wamp[a] * std::sin(2 * M_PI * wfreq[a] * t + wphase[a]);
    }
    StampedPose pose;
    pose.t_ns = t_ns;
    pose.T_w_b.translation() = p;
    pose.T_w_b.linear() = w.norm() > 0
                              ? Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix()
                              : Eigen::Matrix3d::Identity();
    traj.push_back(pose);
    t_ns += static_cast<int64_t>(uni(0.010, 0.040) * 1e9);
  }
  return traj;
}

/// Uniform real in [lo, hi] on a grid of 1e6 steps (shrinks towards lo).
inline double genReal(double lo, double hi) {
  const int64_t k = *rc::gen::inRange<int64_t>(0, 1'000'001);
  return lo + (hi - lo) * static_cast<double>(k) * 1e-6;
}

/// A rotation with a random axis; the angle includes the edge cases 0, ~1e-9 and pi.
inline Eigen::Matrix3d genRotation() {
  Eigen::Vector3d axis(genReal(-1, 1), genReal(-1, 1), genReal(-1, 1));
  if (axis.norm() < 1e-3) {
    axis = Eigen::Vector3d::UnitX();
  }
  const int kind = *rc::gen::inRange(0, 5);
  const double angle = kind == 0 ? 0.0 : kind == 1 ? 1e-9 : kind == 2 ? M_PI : genReal(0.0, M_PI);
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

inline Eigen::Vector3d genTranslation(double max_abs) {
  return Eigen::Vector3d(genReal(-max_abs, max_abs), genReal(-max_abs, max_abs),
                         genReal(-max_abs, max_abs));
}

/// Moves every pose into another world frame: T_new = A * T with A = (R, t), positions scaled.
inline Trajectory transformTrajectory(const Trajectory& in, const Eigen::Matrix3d& R,
                                      const Eigen::Vector3d& t, double scale = 1.0) {
  Trajectory out = in;
  for (StampedPose& p : out) {
    p.T_w_b.translation() = scale * (R * p.T_w_b.translation()) + t;
    p.T_w_b.linear() = R * p.T_w_b.linear();
  }
  return out;
}

/// ../shared/testdata/<name> (tests/support/shared_data.h); check test_shared::present first.
inline std::string sharedFile(const std::string& name) { return test_shared::path(name); }

}  // namespace omnilivo::test
