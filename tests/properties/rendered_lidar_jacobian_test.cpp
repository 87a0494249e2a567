// The point-to-plane Jacobian (point_to_plane.h, Eq. 16) on a real simulated scan: the voxel-plane
// map is built from the scans before it, each point placed in W by the TRUE pose at its own time;
// the scan under test is undistorted to its last point's time by the truth and associated at the
// true pose there (buildPointToPlaneTerms). Its d r / d [dθ, dp] equal central differences of the
// residuals relinearised with the same planes (relinearizePointToPlaneTerms) at x [+] h e_k.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_frames.h"
#include "tests/drawn/drawn_gen.h"

namespace omnilivo::drawn {
namespace rendered_lidar {
namespace {

constexpr double kStep = 1e-6;  // rad and m
// Relative error sqrt(sum (num - an)^2 / sum an^2) of a column over the scan's terms (measured:
// up to 1.0e-9 over 12 drawn cases, round-off of r at metres of range).
constexpr double kMaxColumnError = 5e-9;
constexpr double kTestScanAfterWalkS = 0.3;  // the scan under test starts this long after

int64_t lastPointNs(const LidarScan& scan) {
  int64_t t = scan.t_ns;
  for (const LidarPoint& p : scan.points) t = std::max(t, scan.t_ns + p.t_offset_ns);
  return t;
}

DRAWN_PROP(RenderedJacobian, PointToPlaneEqualsCentralDifferences, kDefaultDrawnCases) {
  DrawnParams params;
  params.exposures = {ExposureKind::kConstant};
  params.lighting = false;
  const DrawnCase c = *genDrawnCase(params);
  Result<EstimatorConfig> config = loadEstimatorConfig(presetPath(c.run));
  RC_ASSERT(config.ok());
  const double walk_s = c.scenario.trajectory.walk.static_start_s;
  const DrawnFrames frames =
      simulateFrames(c.scenario, c.run, walk_s + kTestScanAfterWalkS + 0.2, false);
  RC_ASSERT(frames.ok());
  const Eigen::Isometry3d& T_b_l = frames.rig.lidar.T_b_l;
  const LidarPointNoise noise(config->lidar.noise);
  auto it = std::find_if(frames.scans.begin(), frames.scans.end(), [&](const LidarScan& s) {
    return frames.seconds(s.t_ns) >= walk_s + kTestScanAfterWalkS;
  });
  RC_ASSERT(it != frames.scans.end());
  RC_ASSERT(it != frames.scans.begin());

  // The map: every earlier scan at the true pose of each point's time.
  VoxelMap map(config->map);
  int map_points = 0;
  for (auto s = frames.scans.begin(); s != it; ++s) {
    std::vector<PointWithCov> world;
    world.reserve(s->points.size());
    for (const LidarPoint& p : s->points) {
      const Eigen::Isometry3d T_w_b = frames.truthAt(s->t_ns + p.t_offset_ns);
      const Eigen::Vector3d p_l = p.p_l.cast<double>();
      const Eigen::Vector3d p_b = T_b_l * p_l;
      world.push_back(PointWithCov{
          T_w_b * p_b,
          worldPointCovariance(noise.covariance(p_l), T_b_l.linear(), p_b, T_w_b.linear())});
    }
    map_points += static_cast<int>(world.size()) - map.insertScan(world);
  }

  // The scan under test, undistorted to its last point's time by the truth.
  const int64_t t_end = lastPointNs(*it);
  const Eigen::Isometry3d T_w_b_end = frames.truthAt(t_end);
  const Eigen::Isometry3d T_l_w_end = (T_w_b_end * T_b_l).inverse();
  std::vector<ScanPoint> scan;
  for (const LidarPoint& p : it->points) {
    const Eigen::Vector3d p_l =
        T_l_w_end * frames.truthAt(it->t_ns + p.t_offset_ns) * T_b_l * p.p_l.cast<double>();
    scan.push_back(ScanPoint{p_l, noise.covariance(p_l)});
  }
  NavState x;
  x.R_w_b = T_w_b_end.linear();
  x.p_w = T_w_b_end.translation();
  const StateLayout layout(0);
  const std::vector<PointToPlaneTerm> terms =
      buildPointToPlaneTerms(map, scan, T_b_l, x.R_w_b, x.p_w, nullptr);
  RC_ASSERT(!terms.empty());

  Eigen::MatrixXd H_num(static_cast<Eigen::Index>(terms.size()), 6);
  for (int k = 0; k < 6; ++k) {
    Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
    dx(k < 3 ? layout.rot().offset + k : layout.pos().offset + k - 3) = kStep;
    const NavState xp = boxplus(x, dx, layout), xm = boxplus(x, -dx, layout);
    std::vector<PointToPlaneTerm> plus = terms, minus = terms;
    relinearizePointToPlaneTerms(scan, T_b_l, xp.R_w_b, xp.p_w, &plus);
    relinearizePointToPlaneTerms(scan, T_b_l, xm.R_w_b, xm.p_w, &minus);
    for (size_t i = 0; i < terms.size(); ++i) {
      H_num(static_cast<Eigen::Index>(i), k) = (plus[i].r - minus[i].r) / (2.0 * kStep);
    }
  }
  double worst = 0.0, chi2 = 0.0;
  int worst_col = 0;
  for (int k = 0; k < 6; ++k) {
    double err_sq = 0.0, an_sq = 0.0;
    for (size_t i = 0; i < terms.size(); ++i) {
      const double an = k < 3 ? terms[i].J_r_rot(k) : terms[i].J_r_pos(k - 3);
      err_sq += std::pow(H_num(static_cast<Eigen::Index>(i), k) - an, 2);
      an_sq += an * an;
    }
    const double rel = std::sqrt(err_sq / an_sq);
    if (rel >= worst) {
      worst = rel;
      worst_col = k;
    }
  }
  for (const PointToPlaneTerm& t : terms) chi2 += t.r * t.r / t.variance;
  const char* names[] = {"rot x", "rot y", "rot z", "pos x", "pos y", "pos z"};
  std::printf(
      "[ rendered ] %s\n  map of %d scans (%d points, %zu voxels); scan of %zu points, %zu terms; "
      "mean r^2 / sigma_r^2 at the truth %.2f; worst column %s relative error %.2e (at most "
      "%.0e), step %.0e; simulated in %.1f s\n",
      describe(c).c_str(), static_cast<int>(it - frames.scans.begin()), map_points, map.numVoxels(),
      scan.size(), terms.size(), chi2 / static_cast<double>(terms.size()), names[worst_col], worst,
      kMaxColumnError, kStep, frames.wall_s);
  std::fflush(stdout);
  if (worst > kMaxColumnError) {
    RC_FAIL(std::string("column ") + names[worst_col] + " differs from central differences by " +
            std::to_string(worst) + " relative");
  }
}

}  // namespace
}  // namespace rendered_lidar
}  // namespace omnilivo::drawn
