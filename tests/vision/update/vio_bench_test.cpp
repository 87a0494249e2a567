// Timing of the VIO update (vio_update.h) for 1, 2, 3 and 4 cameras sharing 150 visual points
// per frame (150 / N per camera), 320x240 images of the analytic room, prior perturbed as after a
// LiDAR update (~5 mm, ~0.1 deg). The camera counts are interleaved (one frame of each per round,
// the order rotated every round) so that a change of the machine's load hits all of them alike,
// and times are thread CPU time (other processes on the machine do not count). Prints, per camera
// count, mean / median / p95 ms per frame and their ratio to the 1-camera figure of the same run.
// Asserts only behaviour (every frame updated), never time.
//   ./tests/test_vision_update --gtest_filter=VioBench.*
//   OMNILIVO_BENCH_ROUNDS=200 (default 40) for tighter figures.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <random>
#include <vector>

#include "estimator/vision/update/vio_update.h"
#include "tests/vision/update/vio_test_world.h"

namespace omnilivo {
namespace {

using vio_test::pose;
using vio_test::rotZ;

/// CPU time of this thread (robust to other processes sharing the cores), ms.
double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

/// The bench's cameras: 320x240, 90 deg, vignetting beta = (0.2, 0.02).
CameraCalib benchCalib() {
  CameraCalib calib = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 320, 0.75, 90.0, 0.5,
                                             0.5, 1.0, {0, 0, 0, 0});
  calib.vignetting_beta = {0.2, 0.02, 0.0};
  return calib;
}

/// One rig of n cameras looking out of the room's centre, with its points and current images.
class BenchWorld {
 public:
  BenchWorld(int n_cams, int total_points)
      : n_(n_cams), layout_(n_cams), rng_(42 + n_cams), rig_(n_cams, benchCalib()) {
    vio_test::Room room;
    T_true_ = pose(rotZ(0.2), Eigen::Vector3d(0.1, -0.2, 0.05));
    const Eigen::Isometry3d T_ref = T_true_ * pose(rotZ(0.05), Eigen::Vector3d(0.1, 0.05, 0.0));
    const int per_cam = total_points / n_;
    for (int c = 0; c < n_; ++c) {
      const CameraModel& cam = *rig_.ptrs[c];
      auto ref = vio_test::renderPyramid(room, cam, rig_.T_w_c(T_ref, c), 1.0);
      std::vector<VisualPoint> pts =
          vio_test::makePoints(room, cam, c, rig_.T_w_c(T_ref, c), 1.0, ref, 16);
      const double stride = std::max(1.0, static_cast<double>(pts.size()) / per_cam);
      for (int k = 0; k < per_cam && static_cast<size_t>(k * stride) < pts.size(); ++k) {
        points_.push_back(std::move(pts[static_cast<size_t>(k * stride)]));
        point_cam_.push_back(c);
      }
      cur_.push_back(vio_test::renderPyramid(room, cam, rig_.T_w_c(T_true_, c), 1.0));
      cams_.push_back(VioCamera{c, rig_.ptrs[c], cur_.back().get(), rig_.T_b_c[c], 100.0});
    }
  }

  int numPoints() const { return static_cast<int>(points_.size()); }

  /// One frame from a fresh perturbed prior: CPU and wall ms, ESIKF iterations (all levels).
  struct Frame {
    double cpu_ms = 0, wall_ms = 0;
    int iterations = 0;
    bool updated = false;
    int points = 0;
  };
  Frame run() {
    std::normal_distribution<double> normal(0.0, 1.0);
    NavState x = vio_test::stateAt(T_true_, n_);
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout_.dim());
    for (int i = 0; i < 3; ++i) {
      layout_.rot().of(dx)(i) = 0.1 * 3.14159265358979 / 180.0 / std::sqrt(3.0) * normal(rng_);
      layout_.pos().of(dx)(i) = 0.005 / std::sqrt(3.0) * normal(rng_);
    }
    x = boxplus(x, dx, layout_);
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(layout_.dim(), layout_.dim()) * 1e-4;
    std::vector<VioTrack> tracks = vio_test::intraTracks(points_, point_cam_);
    Frame f;
    const auto wall0 = std::chrono::steady_clock::now();
    const double cpu0 = threadCpuMs();
    const VioUpdateResult r = vioUpdate(x, P, layout_, cams_, tracks, rig_.ptrs, VioUpdateConfig{});
    f.cpu_ms = threadCpuMs() - cpu0;
    f.wall_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall0).count();
    f.updated = r.updated;
    f.points = r.points;
    for (const EsikfReport& lr : r.levels) f.iterations += lr.iterations;
    return f;
  }

 private:
  int n_;
  StateLayout layout_;
  std::mt19937_64 rng_;
  vio_test::TestRig rig_;
  Eigen::Isometry3d T_true_ = Eigen::Isometry3d::Identity();
  std::vector<VisualPoint> points_;
  std::vector<int> point_cam_;
  std::vector<std::shared_ptr<const ImagePyramid>> cur_;
  std::vector<VioCamera> cams_;
};

struct Summary {
  double mean = 0, median = 0, p95 = 0, wall_mean = 0, iterations = 0;
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, k > 0 ? k - 1 : 0)];
}

Summary summarise(const std::vector<BenchWorld::Frame>& frames) {
  Summary s;
  std::vector<double> cpu;
  for (const auto& f : frames) {
    cpu.push_back(f.cpu_ms);
    s.mean += f.cpu_ms / frames.size();
    s.wall_mean += f.wall_ms / frames.size();
    s.iterations += static_cast<double>(f.iterations) / frames.size();
  }
  s.median = percentile(cpu, 0.5);
  s.p95 = percentile(cpu, 0.95);
  return s;
}

TEST(VioBench, UpdateTimeFor1To4Cameras) {
  constexpr int kPoints = 150, kCounts = 4, kWarmupRounds = 3;
  int rounds = 40;
  if (const char* env = std::getenv("OMNILIVO_BENCH_ROUNDS")) rounds = std::max(1, std::atoi(env));
  std::vector<std::unique_ptr<BenchWorld>> worlds;
  for (int n = 1; n <= kCounts; ++n) worlds.push_back(std::make_unique<BenchWorld>(n, kPoints));
  std::vector<std::vector<BenchWorld::Frame>> frames(kCounts);
  for (int round = 0; round < kWarmupRounds + rounds; ++round) {
    for (int k = 0; k < kCounts; ++k) {
      const int w = (round + k) % kCounts;  // rotated order: no count always runs first
      const BenchWorld::Frame f = worlds[static_cast<size_t>(w)]->run();
      EXPECT_TRUE(f.updated);
      EXPECT_GT(f.points, worlds[static_cast<size_t>(w)]->numPoints() * 8 / 10);
      if (round >= kWarmupRounds) frames[static_cast<size_t>(w)].push_back(f);
    }
  }
  std::vector<Summary> s;
  for (const auto& f : frames) s.push_back(summarise(f));
  std::printf(
      "[ vio bench ] %d rounds, interleaved; thread CPU ms per frame (wall mean for "
      "reference)\n",
      rounds);
  std::printf(
      "[ vio bench ] cams points   mean  median    p95  | ratio to 1 cam: mean median  "
      "p95 | wall mean  iter/frame\n");
  for (int k = 0; k < kCounts; ++k) {
    std::printf(
        "[ vio bench ] %4d %6d %6.2f  %6.2f %6.2f  |                 %5.2f  %5.2f %5.2f "
        "| %9.2f  %5.1f\n",
        k + 1, worlds[static_cast<size_t>(k)]->numPoints(), s[k].mean, s[k].median, s[k].p95,
        s[k].mean / s[0].mean, s[k].median / s[0].median, s[k].p95 / s[0].p95, s[k].wall_mean,
        s[k].iterations);
  }
}

}  // namespace
}  // namespace omnilivo
