#include "estimator/lidar/map/voxel_octree.h"

namespace omnilivo {
namespace {

constexpr int kBatchFactor = 4;

}  // namespace

int OctreeNode::childIndex(const Eigen::Vector3d& p_w) const {
  return (p_w.x() > center_w_.x() ? 4 : 0) + (p_w.y() > center_w_.y() ? 2 : 0) +
         (p_w.z() > center_w_.z() ? 1 : 0);
}

OctreeNode& OctreeNode::childFor(const Eigen::Vector3d& p_w) {
  const int i = childIndex(p_w);
  if (!children_[i]) {
    const double h = 0.5 * half_size_;
    const Eigen::Vector3d offset((i & 4) ? h : -h, (i & 2) ? h : -h, (i & 1) ? h : -h);
    children_[i] = std::make_unique<OctreeNode>(center_w_ + offset, h, level_ + 1);
  }
  return *children_[i];
}

OctreeNode* OctreeNode::add(const PointWithCov& p, const VoxelMapConfig& config, bool* stored) {
  if (split_) return childFor(p.p_w).add(p, config, stored);
  if (frozen_) return nullptr;
  // Between scans a live node holds < max_points_per_node points (update() freezes or splits it
  // at that count); within one scan it takes up to kBatchFactor times that before deciding, so
  // the plane / split decision sees more than the first points of a scan. At that limit it
  // decides at once (it is then split or frozen) and the point goes on from there.
  if (static_cast<int>(points_.size()) >= kBatchFactor * config.max_points_per_node) {
    update(config);
    return split_ ? childFor(p.p_w).add(p, config, stored) : nullptr;
  }
  points_.push_back(p);
  if (!sums_) sums_ = std::make_unique<PlaneFitSums>();
  sums_->add(p);
  if (stored != nullptr) *stored = true;
  ++new_since_fit_;
  if (pending_) return nullptr;
  pending_ = true;
  return this;
}

void OctreeNode::fit(const VoxelMapConfig& config) {
  // clusterMoments(points_) and fitPlane(points_, ...) from the running sums.
  const ClusterMoments moments = sums_->moments();
  fitted_once_ = true;
  new_since_fit_ = 0;
  has_plane_ = isPlanar(moments, config.planarity_threshold);  // Eq. (15)
  if (has_plane_) plane_ = sums_->plane(moments);
}

void OctreeNode::freeze() {
  frozen_ = true;
  std::vector<PointWithCov>().swap(points_);
  sums_.reset();
}

void OctreeNode::splitInto(const VoxelMapConfig& config) {
  split_ = true;
  has_plane_ = false;
  std::vector<OctreeNode*> touched;
  for (const PointWithCov& p : points_) {
    OctreeNode* n = childFor(p.p_w).add(p, config);
    if (n != nullptr) touched.push_back(n);
  }
  std::vector<PointWithCov>().swap(points_);
  sums_.reset();
  new_since_fit_ = 0;
  for (OctreeNode* n : touched) n->update(config);
}

void OctreeNode::update(const VoxelMapConfig& config) {
  pending_ = false;
  if (split_ || frozen_) return;
  const int count = static_cast<int>(points_.size());
  if (count < config.min_points_to_fit) return;
  const bool full = count >= config.max_points_per_node;
  if (!fitted_once_ || new_since_fit_ >= config.refit_every || full) fit(config);
  if (!has_plane_ && level_ + 1 < config.max_levels) {
    splitInto(config);  // not a plane (Eq. 15 fails): try the eight halves
    return;
  }
  if (full) freeze();
}

void OctreeNode::countSubtree(int* nodes, int* points, int* fit_sums) const {
  *nodes += 1;
  *points += static_cast<int>(points_.capacity());
  if (sums_) *fit_sums += 1;
  for (const auto& c : children_) {
    if (c) c->countSubtree(nodes, points, fit_sums);
  }
}

}  // namespace omnilivo
