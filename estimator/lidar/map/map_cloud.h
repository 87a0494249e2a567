#pragma once
// The exported LiDAR map: registered, downsampled scans accumulated in the world frame with one
// point per cell of a grid (the first point that reached the cell) and a hard cap on the number
// of points, so its memory is bounded by the explored surface, not by the sequence length.
// Deterministic: points are kept in arrival order.

#include <cstdint>
#include <unordered_set>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/voxel_key.h"

namespace omnilivo {

/// The map of scans as it is exported (PCD/PLY): the registered, downsampled scans, one point per
/// cell of `voxel_m`, at most `max_points` (later points are counted, not stored).
struct MapCloudConfig {
  bool enabled = true;
  double voxel_m = 0.2;
  int max_points = 2'000'000;
};

class LioMapCloud {
 public:
  explicit LioMapCloud(const MapCloudConfig& config = {});

  /// Adds world points (intensity may be empty = all 0); returns how many were stored.
  int add(const std::vector<Eigen::Vector3f>& p_w, const std::vector<float>& intensity);

  const std::vector<Eigen::Vector3f>& points() const { return p_w_; }
  const std::vector<float>& intensities() const { return intensity_; }
  size_t size() const { return p_w_.size(); }
  /// Points not stored because the cap was reached (cell duplicates are not counted).
  int64_t droppedAtCap() const { return dropped_at_cap_; }
  /// Approximate bytes of the points, intensities and the cell set.
  size_t approxMemoryBytes() const;

 private:
  MapCloudConfig config_;
  std::unordered_set<VoxelKey, VoxelKeyHash> cells_;
  std::vector<Eigen::Vector3f> p_w_;
  std::vector<float> intensity_;
  int64_t dropped_at_cap_ = 0;
};

}  // namespace omnilivo
