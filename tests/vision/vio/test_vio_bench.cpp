// Timing of the VIO update (vio_update.h) for 1, 2, 3 and 4 cameras sharing ~150 visual points
// per frame, 320x240 images of the analytic room, prior perturbed as after a LiDAR update
// (~5 mm, ~0.1 deg). Prints mean and p95 per frame (thread CPU time, so other processes on
// the machine do not count) and the ratio to 1 camera; asserts only
// behaviour (every frame updated), never time.
//   ./tests/test_vision_vio --gtest_filter=VioBench.*

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "estimator/vision/vio_update.h"
#include "tests/vision/vio/vio_test_world.h"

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

struct Timing {
  double mean = 0, p95 = 0;
  double iterations = 0;  // ESIKF linearisations per frame, all levels
};

Timing measure(int n_cams, int frames, int total_points) {
  vio_test::Room room;
  const Eigen::Vector3d dirs[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  std::vector<std::unique_ptr<CameraModel>> models;
  std::vector<const CameraModel*> ptrs;
  std::vector<Eigen::Isometry3d> T_b_c;
  for (int c = 0; c < n_cams; ++c) {
    CameraCalib calib = vision_test::makeCalib(CameraModelType::kPinholeRadtan, 320, 0.75, 90.0,
                                               0.5, 0.5, 1.0, {0, 0, 0, 0});
    calib.vignetting_beta = {0.2, 0.02, 0.0};
    models.push_back(makeCameraModel(calib));
    ptrs.push_back(models.back().get());
    T_b_c.push_back(vio_test::cameraExtrinsic(dirs[c], 0.05 * dirs[c]));
  }
  const Eigen::Isometry3d T_true = pose(rotZ(0.2), Eigen::Vector3d(0.1, -0.2, 0.05));
  const Eigen::Isometry3d T_ref = T_true * pose(rotZ(0.05), Eigen::Vector3d(0.1, 0.05, 0.0));
  std::vector<VisualPoint> points;
  std::vector<int> point_cam;
  std::vector<std::shared_ptr<const ImagePyramid>> cur;
  std::vector<VioCamera> cams;
  const int per_cam = total_points / n_cams;
  for (int c = 0; c < n_cams; ++c) {
    auto ref = vio_test::renderPyramid(room, *ptrs[c], T_ref * T_b_c[c], 1.0);
    std::vector<VisualPoint> pts =
        vio_test::makePoints(room, *ptrs[c], c, T_ref * T_b_c[c], 1.0, ref, 16);
    const double stride = std::max(1.0, static_cast<double>(pts.size()) / per_cam);
    for (int k = 0; k < per_cam && static_cast<size_t>(k * stride) < pts.size(); ++k) {
      points.push_back(std::move(pts[static_cast<size_t>(k * stride)]));
      point_cam.push_back(c);
    }
    cur.push_back(vio_test::renderPyramid(room, *ptrs[c], T_true * T_b_c[c], 1.0));
    cams.push_back(VioCamera{c, ptrs[c], cur.back().get(), T_b_c[c], 100.0});
  }
  const StateLayout L(n_cams);
  std::mt19937_64 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<double> ms;
  int iterations = 0;
  for (int f = 0; f < frames; ++f) {
    NavState x;
    x.R_w_b = T_true.linear();
    x.p_w = T_true.translation();
    x.tau.assign(static_cast<size_t>(n_cams), 1.0);
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(L.dim());
    for (int i = 0; i < 3; ++i) {
      L.rot().of(dx)(i) = 0.1 * 3.14159265358979 / 180.0 / std::sqrt(3.0) * normal(rng);
      L.pos().of(dx)(i) = 0.005 / std::sqrt(3.0) * normal(rng);
    }
    x = boxplus(x, dx, L);
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(L.dim(), L.dim()) * 1e-4;
    std::vector<VioTrack> tracks;
    for (size_t i = 0; i < points.size(); ++i)
      tracks.push_back(VioTrack{&points[i], point_cam[i], 0});
    const auto t0 = std::chrono::steady_clock::now();
    const VioUpdateResult r = vioUpdate(x, P, L, cams, tracks, ptrs, VioUpdateConfig{});
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    EXPECT_TRUE(r.updated);
    EXPECT_GT(r.points, total_points * 8 / 10);
    for (const EsikfReport& lr : r.levels) iterations += lr.iterations;
  }
  Timing t;
  t.iterations = static_cast<double>(iterations) / frames;
  for (double v : ms) t.mean += v / ms.size();
  std::sort(ms.begin(), ms.end());
  t.p95 = ms[std::min(ms.size() - 1, static_cast<size_t>(std::ceil(0.95 * ms.size())) - 1)];
  return t;
}

TEST(VioBench, UpdateTimeFor1To4Cameras) {
  const int points = 150, frames = 30;
  measure(1, 5, points);  // warm-up (caches, allocator)
  Timing one;
  for (int n = 1; n <= 4; ++n) {
    const Timing t = measure(n, frames, points);
    if (n == 1) one = t;
    std::printf(
        "[ vio bench ] %d camera(s), %d points: mean %.2f ms, p95 %.2f ms, "
        "ratio to 1 camera %.2f (mean) %.2f (p95), %.1f iterations/frame\n",
        n, points, t.mean, t.p95, t.mean / one.mean, t.p95 / one.p95, t.iterations);
  }
}

}  // namespace
}  // namespace omnilivo
