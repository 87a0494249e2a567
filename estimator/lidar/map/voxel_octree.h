#pragma once
// One node of the adaptive octree inside a root voxel (Yuan et al. 2022, Sec. III-C; paper Eq. 17
// S_k). A node collects points (at most max_points_per_node); from min_points_to_fit it fits a
// plane (Eq. 14-15). A non-planar node below the last level splits: its points move to its eight
// children and it keeps none. A planar node is refit every refit_every new points, and frozen
// (final fit, points freed, later points ignored) at max_points_per_node. The fit / split /
// freeze decision is taken once per scan on all the points the scan brought, so it does not
// depend on their order (up to 4x max_points_per_node per node and scan; a node reaching that
// decides at once and passes the rest of the scan on to its children or drops it when frozen).

#include <array>
#include <memory>
#include <vector>

#include "estimator/lidar/map/plane_fit.h"
#include "estimator/lidar/map/plane_fit_sums.h"
#include "estimator/lidar/map/voxel_map_config.h"

namespace omnilivo {

class OctreeNode {
 public:
  OctreeNode(const Eigen::Vector3d& center_w, double half_size, int level)
      : center_w_(center_w), half_size_(half_size), level_(level) {}

  /// Stage 1 of an insertion: routes p down through split nodes (creating children) and appends
  /// it to the node that collects it. Returns that node when it needs update() (first point
  /// since the last update), nullptr otherwise (already pending, frozen or full). *stored, when
  /// given, is set true if some node kept the point (left alone otherwise).
  OctreeNode* add(const PointWithCov& p, const VoxelMapConfig& config, bool* stored = nullptr);

  /// Stage 2: fits / refits / splits / freezes after a batch of add() calls.
  void update(const VoxelMapConfig& config);

  bool hasPlane() const { return has_plane_; }
  const Plane& plane() const { return plane_; }
  bool isSplit() const { return split_; }
  bool isFrozen() const { return frozen_; }
  int level() const { return level_; }
  const Eigen::Vector3d& center() const { return center_w_; }
  double halfSize() const { return half_size_; }
  int numStoredPoints() const { return static_cast<int>(points_.size()); }
  const OctreeNode* child(int i) const { return children_[i].get(); }

  /// Calls f(const OctreeNode&) for every node holding a plane (depth first).
  template <typename F>
  void forEachPlane(F&& f) const {
    if (has_plane_) f(*this);
    if (!split_) return;
    for (const auto& c : children_) {
      if (c) c->forEachPlane(f);
    }
  }

  /// Number of nodes in this subtree, points they store and running fit sums they hold (for
  /// memory accounting).
  void countSubtree(int* nodes, int* points, int* fit_sums) const;

 private:
  int childIndex(const Eigen::Vector3d& p_w) const;
  OctreeNode& childFor(const Eigen::Vector3d& p_w);
  void fit(const VoxelMapConfig& config);
  void splitInto(const VoxelMapConfig& config);
  void freeze();

  Eigen::Vector3d center_w_;
  double half_size_;
  int level_;
  std::vector<PointWithCov> points_;
  // The fit's running sums over points_ (a refit costs the same at any size); only while the
  // node collects points (freed with them when it freezes or splits).
  std::unique_ptr<PlaneFitSums> sums_;
  int new_since_fit_ = 0;
  bool fitted_once_ = false;
  bool has_plane_ = false;
  bool split_ = false;
  bool frozen_ = false;
  bool pending_ = false;
  Plane plane_;
  std::array<std::unique_ptr<OctreeNode>, 8> children_;
};

}  // namespace omnilivo
