#pragma once
// Scan preparation for the LiDAR update (pure functions): the range gate on raw points, and the
// voxel-grid downsampling (one point per voxel, the first one in scan order, so the result is
// deterministic and keeps the input order), followed by a cap on the number of points (uniform
// stride). The estimator downsamples the raw points (before undistortion, so that only the kept
// ones are undistorted, each at its own time): the motion during one sweep moves a point by
// much less than a voxel, so the grid picks the same kind of sample.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/types/measurement.h"

namespace omnilivo {

/// Scan preparation before the update: range gate, voxel downsampling (one point per voxel,
/// the earliest in time), then a cap on the number of points (uniform stride).
struct ScanPreprocessConfig {
  double downsample_voxel_m = 0.3;  // edge of the downsampling grid; 0 keeps every point
  int max_points = 4000;            // points used by the update after downsampling; 0 = no cap
  int point_stride = 1;             // keep every n-th raw point before anything else (>= 1)
  // Range gate in the LiDAR frame; the tighter of these and the rig's lidar range is used.
  double min_range_m = 0.5;
  double max_range_m = 200.0;
};

/// Indices of the points with finite coordinates and min_range <= |p_l| <= max_range, taking
/// every `stride`-th point of the input (stride >= 1).
std::vector<int> selectValidPoints(const std::vector<TimedPoint>& points, double min_range_m,
                                   double max_range_m, int stride);

/// Indices into p (kept in input order) of the first point of every occupied voxel of edge
/// voxel_m (voxel_m <= 0: every index); then, if more than max_points (> 0) remain, every k-th
/// of them so that at most max_points are left.
std::vector<int> voxelDownsample(const std::vector<Eigen::Vector3d>& p, double voxel_m,
                                 int max_points);

/// voxelDownsample of the raw points points[valid[i]] placed in B by T_b_l (not undistorted);
/// returns indices into `points` (a subset of `valid`, in its order).
std::vector<int> downsampleRawPoints(const std::vector<TimedPoint>& points,
                                     const std::vector<int>& valid, const Eigen::Isometry3d& T_b_l,
                                     double voxel_m, int max_points);

/// The range gate and the downsampling of the raw points in one pass (what the estimator runs per
/// scan): `kept` equals downsampleRawPoints(points, selectValidPoints(points, ...), ...), and
/// `valid` is the size of selectValidPoints' result. No intermediate arrays (the two-step form
/// writes the valid indices, the points in B and their cells for every raw point);
/// a scan with a cell beyond the packed keys' range takes the two-step form.
struct RawSelection {
  int valid = 0;          // points that passed the range gate
  std::vector<int> kept;  // indices into `points`, ascending
};
RawSelection selectAndDownsample(const std::vector<TimedPoint>& points, double min_range_m,
                                 double max_range_m, int stride, const Eigen::Isometry3d& T_b_l,
                                 double voxel_m, int max_points);

}  // namespace omnilivo
