#pragma once
// Storage of the visual map points W_k of Eq. (17): integer ids unique for the run (what the LiDAR
// voxels' RootVoxel::visual_point_ids hold; an id is never given to another point, at the cost
// of one pointer per point ever made), a bound on the number of points, removal by id (pruned
// voxels, retired and evicted points). The spatial index is the voxel map itself (the pipeline
// registers ids there).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "estimator/vision/map/visual_point.h"

namespace omnilivo {

class VisualMap {
 public:
  explicit VisualMap(int max_points = 50000) : max_points_(max_points) {}

  /// Adds a point and returns its id, or -1 when the map is full.
  int add(VisualPoint point);
  /// Removes the point (no-op for an unknown id).
  void remove(int id);

  VisualPoint* get(int id);
  const VisualPoint* get(int id) const;
  bool contains(int id) const { return get(id) != nullptr; }

  int size() const { return size_; }
  /// Every id is below this (the size of the id table).
  int idBound() const { return static_cast<int>(points_.size()); }
  int maxPoints() const { return max_points_; }
  bool full() const { return size_ >= max_points_; }
  /// Observations over all points, and the approximate bytes of points, observations and ids.
  int64_t numObservations() const;
  size_t approxMemoryBytes() const;
  /// Calls f(int id, const VisualPoint&) for every point, by increasing id.
  template <typename F>
  void forEach(F&& f) const {
    for (size_t i = 0; i < points_.size(); ++i) {
      if (points_[i]) f(static_cast<int>(i), *points_[i]);
    }
  }

 private:
  int max_points_;
  int size_ = 0;
  std::vector<std::unique_ptr<VisualPoint>> points_;  // index = id; null = removed
};

}  // namespace omnilivo
