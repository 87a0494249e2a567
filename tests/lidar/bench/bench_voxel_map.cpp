// Timing of the LiDAR map on a synthetic room (prints figures, asserts only behaviour, never
// time): map building from scans, then association + point-to-plane terms for a 20k-point
// MID360-like scan, mean and 95th percentile over repetitions, single thread.
//   ./tests/test_lidar_bench --gtest_also_run_disabled_tests   (nothing is disabled; just run it)

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <random>
#include <vector>

#include "estimator/core/so3.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"

namespace omnilivo {
namespace {

struct Box {
  Eigen::Vector3d lo, hi;
};

/// Ray-box slab test: entry and exit distances along unit direction d (false if missed).
bool slab(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* t_in,
          double* t_out) {
  double t0 = -1e30, t1 = 1e30;
  for (int a = 0; a < 3; ++a) {
    const double inv = 1.0 / d(a);
    double ta = (b.lo(a) - o(a)) * inv, tb = (b.hi(a) - o(a)) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  *t_in = t0;
  *t_out = t1;
  return t1 >= std::max(t0, 0.0);
}

/// A 20 x 12 x 4 m room with six pillars and two tables: the range along a ray from inside.
struct Room {
  Box hall{{-10, -6, 0}, {10, 6, 4}};
  std::vector<Box> solids = {{{-6, -3, 0}, {-5.4, -2.4, 4}}, {{-6, 2.4, 0}, {-5.4, 3, 4}},
                             {{0, -3, 0}, {0.6, -2.4, 4}},   {{0, 2.4, 0}, {0.6, 3, 4}},
                             {{6, -3, 0}, {6.6, -2.4, 4}},   {{6, 2.4, 0}, {6.6, 3, 4}},
                             {{-3, -1, 0}, {-1, 1, 0.8}},    {{3, -1, 0}, {5, 0.5, 1.1}}};
  double range(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
    double t_in, t_out;
    slab(hall, o, d, &t_in, &t_out);
    double best = t_out;
    for (const Box& b : solids) {
      if (slab(b, o, d, &t_in, &t_out) && t_in > 0.0) best = std::min(best, t_in);
    }
    return best;
  }
};

/// A MID360-like scan: `count` directions over 360 deg azimuth and -7..52 deg elevation, ranges
/// from the room with range/bearing noise, expressed in the LiDAR frame at T_w_l.
std::vector<ScanPoint> simulateScan(const Room& room, const Eigen::Isometry3d& T_w_l, int count,
                                    const PointNoiseConfig& noise, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> az(-M_PI, M_PI);
  std::uniform_real_distribution<double> el(-7.0 * M_PI / 180.0, 52.0 * M_PI / 180.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<ScanPoint> scan;
  scan.reserve(count);
  while (static_cast<int>(scan.size()) < count) {
    const double a = az(rng), e = el(rng);
    const Eigen::Vector3d d_l(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
    const Eigen::Vector3d d_w = T_w_l.linear() * d_l;
    const double r = room.range(T_w_l.translation(), d_w);
    if (!(r > 0.3 && r < 40.0)) continue;
    ScanPoint s;
    s.p_l = r * d_l;
    s.cov_l = lidarPointCovariance(s.p_l, noise);
    s.p_l += s.cov_l.llt().matrixL() * Eigen::Vector3d(g(rng), g(rng), g(rng));
    scan.push_back(s);
  }
  return scan;
}

struct Stats {
  double mean_ms = 0.0, p95_ms = 0.0, min_ms = 0.0;
};

Stats summarize(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  Stats s;
  for (double v : ms) s.mean_ms += v / ms.size();
  s.p95_ms = ms[std::min(ms.size() - 1, static_cast<size_t>(0.95 * ms.size()))];
  s.min_ms = ms.front();
  return s;
}

/// Wall-clock and this thread's CPU time of one call, in ms. On a shared machine the wall time
/// includes time the thread waited for a core; the CPU time is the one-core cost.
struct Timing {
  double wall_ms = 0.0, cpu_ms = 0.0;
};

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

template <typename F>
Timing timeIt(F&& f) {
  const double c0 = threadCpuMs();
  const auto t0 = std::chrono::steady_clock::now();
  f();
  Timing t;
  t.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  t.cpu_ms = threadCpuMs() - c0;
  return t;
}

struct Series {
  std::vector<double> wall, cpu;
  void add(const Timing& t) {
    wall.push_back(t.wall_ms);
    cpu.push_back(t.cpu_ms);
  }
  void print(const char* what) const {
    const Stats c = summarize(cpu), w = summarize(wall);
    std::printf(
        "[bench] %s: CPU mean %.2f ms, p95 %.2f ms, min %.2f ms | wall mean %.2f ms, "
        "p95 %.2f ms\n",
        what, c.mean_ms, c.p95_ms, c.min_ms, w.mean_ms, w.p95_ms);
  }
};

TEST(VoxelMapBench, AssociationAndResidualsFor20kScan) {
  const Room room;
  const PointNoiseConfig noise;
  std::mt19937_64 rng(42);
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();
  T_b_l.translation() = Eigen::Vector3d(0.05, 0.0, 0.1);

  // Build the map from 10 scans along a path through the room (the pipeline would insert each
  // scan after its update).
  VoxelMap map;
  Series insert;
  for (int k = 0; k < 10; ++k) {
    const Eigen::Matrix3d R_w_b = so3::exp(Eigen::Vector3d(0.02 * k, -0.01 * k, 0.3 * k));
    const Eigen::Vector3d p_w_b(-7.0 + 1.4 * k, 0.3 * std::sin(k), 1.2);
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = R_w_b;
    T_w_b.translation() = p_w_b;
    const auto scan = simulateScan(room, T_w_b * T_b_l, 20000, noise, rng);
    const auto world = scanToWorld(scan, T_b_l, R_w_b, p_w_b, nullptr);
    insert.add(timeIt([&] { map.insertScan(world); }));
  }

  // The query scan from a pose between the mapping poses.
  const Eigen::Matrix3d R_w_b = so3::exp(Eigen::Vector3d(0.01, 0.02, 1.1));
  const Eigen::Vector3d p_w_b(-1.8, 0.4, 1.25);
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
  T_w_b.linear() = R_w_b;
  T_w_b.translation() = p_w_b;
  const auto scan = simulateScan(room, T_w_b * T_b_l, 20000, noise, rng);
  Eigen::Matrix<double, 6, 6> cov_pose = Eigen::Matrix<double, 6, 6>::Zero();
  cov_pose.topLeftCorner<3, 3>() = std::pow(0.2 * M_PI / 180.0, 2) * Eigen::Matrix3d::Identity();
  cov_pose.bottomRightCorner<3, 3>() = std::pow(0.01, 2) * Eigen::Matrix3d::Identity();

  constexpr int kReps = 30;
  Series with_pose, sensor_only;
  size_t matched = 0;
  std::vector<PointToPlaneTerm> terms;  // reused, as across ESIKF iterations
  for (int rep = 0; rep < kReps; ++rep) {
    with_pose.add(
        timeIt([&] { buildPointToPlaneTerms(map, scan, T_b_l, R_w_b, p_w_b, &cov_pose, &terms); }));
    matched = terms.size();
    sensor_only.add(
        timeIt([&] { buildPointToPlaneTerms(map, scan, T_b_l, R_w_b, p_w_b, nullptr, &terms); }));
  }
  std::printf("[bench] map: %zu root voxels, %d planes, %.1f MB (approx.)\n", map.numVoxels(),
              map.numPlanes(), map.approxMemoryBytes() / 1e6);
  insert.print("insertScan, 20k world points (10 scans)");
  std::printf("[bench] associate + residuals, 20k points, %zu matched, %d reps, 1 thread:\n",
              matched, kReps);
  with_pose.print("  gate with pose covariance");
  sensor_only.print("  gate with sensor noise   ");
  EXPECT_GT(matched, scan.size() * 8 / 10);  // behaviour only: most points find their plane
}

}  // namespace
}  // namespace omnilivo
