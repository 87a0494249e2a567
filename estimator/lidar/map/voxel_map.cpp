#include "estimator/lidar/map/voxel_map.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

/// Keys stay exact in int64 (and far from overflow when a neighbour adds 1) below this.
constexpr double kMaxKeyMagnitude = 1e15;

}  // namespace

double planeDistanceVariance(const Plane& plane, const Eigen::Vector3d& p_w) {
  Eigen::Matrix<double, 6, 1> J_nq;
  J_nq << p_w - plane.q_w, -plane.n_w;
  return J_nq.dot(plane.cov_nq * J_nq);
}

/// The best plane so far; densities are compared only when a second plane passes the gates.
struct VoxelMap::Candidate {
  PlaneMatch match;
  bool found = false;
  int passed = 0;  // planes that passed the gates
  bool better(double r, double sigma2) const {
    if (!found) return true;
    // N(r; 0, s2) > N(r0; 0, s20)  <=>  r^2 / s2 + log s2 < r0^2 / s20 + log s20.
    return r * r / sigma2 + std::log(sigma2) <
           match.distance * match.distance / match.sigma2 + std::log(match.sigma2);
  }
};

VoxelMap::VoxelMap(const VoxelMapConfig& config) : config_(config) {
  config_error_ = validate(config);
  if (config_error_) config_ = VoxelMapConfig{};
}

bool VoxelMap::validPoint(const Eigen::Vector3d& p_w) const {
  return p_w.allFinite() && (p_w.cwiseAbs().maxCoeff() / config_.voxel_size_m) < kMaxKeyMagnitude;
}

VoxelKey VoxelMap::keyOf(const Eigen::Vector3d& p_w) const {
  return floorKey(p_w / config_.voxel_size_m);
}

Eigen::Vector3d VoxelMap::centerOf(const VoxelKey& key) const {
  return config_.voxel_size_m * Eigen::Vector3d(key.x + 0.5, key.y + 0.5, key.z + 0.5);
}

const RootVoxel* VoxelMap::find(const Eigen::Vector3d& p_w) const {
  if (!validPoint(p_w)) return nullptr;
  const std::unique_ptr<RootVoxel>* voxel = voxels_.find(keyOf(p_w));
  return voxel == nullptr ? nullptr : voxel->get();
}

RootVoxel* VoxelMap::find(const Eigen::Vector3d& p_w) {
  return const_cast<RootVoxel*>(static_cast<const VoxelMap*>(this)->find(p_w));
}

RootVoxel* VoxelMap::findOrCreate(const Eigen::Vector3d& p_w) {
  if (!validPoint(p_w)) return nullptr;
  const VoxelKey key = keyOf(p_w);
  if (std::unique_ptr<RootVoxel>* voxel = voxels_.find(key)) return voxel->get();
  return voxels_.emplace(key, std::make_unique<RootVoxel>(centerOf(key), config_.voxel_size_m))
      .first->get();
}

int VoxelMap::insertScan(const std::vector<PointWithCov>& points, const Matrix6d* cov_anchor_w,
                         int anchor_epoch) {
  int skipped = 0;
  std::vector<OctreeNode*> touched;  // nodes are heap- or map-owned: stable during the scan
  for (const PointWithCov& p : points) {
    if (!p.cov_w.allFinite()) {
      ++skipped;
      continue;
    }
    const size_t count_before = voxels_.size();
    RootVoxel* voxel = findOrCreate(p.p_w);
    if (voxel == nullptr) {
      ++skipped;
      continue;
    }
    if (cov_anchor_w != nullptr && voxels_.size() > count_before) {
      voxel->cov_anchor_w = *cov_anchor_w;  // created by this scan: its pose error is the anchor
    }
    bool stored = false;
    OctreeNode* node = voxel->octree.add(p, config_, &stored);
    if (node != nullptr) touched.push_back(node);
    if (stored && anchor_epoch >= 0) addAnchorPoint(voxel, anchor_epoch);
  }
  for (OctreeNode* node : touched) node->update(config_);
  return skipped;
}

void VoxelMap::matchInTree(const RootVoxel& voxel, const Eigen::Vector3d& p_w,
                           const Eigen::Matrix3d& cov_p_w, Candidate* best) const {
  const double gate2 = config_.sigma_gate * config_.sigma_gate;
  voxel.octree.forEachPlane([&](const OctreeNode& node) {
    const Plane& plane = node.plane();
    const Eigen::Vector3d d = p_w - plane.q_w;
    const double r = plane.n_w.dot(d);  // Eq. (16)
    // Projection check: the foot of p on the plane lies within factor * radius of q.
    const double reach = config_.plane_radius_factor * plane.radius;
    if (d.squaredNorm() - r * r > reach * reach) return;
    const double sigma2 = pointToPlaneVariance(plane, p_w, cov_p_w);
    if (!(sigma2 > 0.0)) return;
    if (r * r >= gate2 * sigma2) return;  // k-sigma gate
    ++best->passed;
    // Most likely plane: the highest density N(r; 0, sigma2).
    if (best->better(r, sigma2)) {
      best->match =
          PlaneMatch{&plane, r, sigma2, node.level(), 1, &voxel.cov_anchor_w, &voxel.anchor_shares};
      best->found = true;
    }
  });
}

std::optional<PlaneMatch> VoxelMap::associate(const Eigen::Vector3d& p_w,
                                              const Eigen::Matrix3d& cov_p_w) const {
  if (!validPoint(p_w) || !cov_p_w.allFinite()) return std::nullopt;
  const VoxelKey key = keyOf(p_w);
  Candidate best;
  if (const std::unique_ptr<RootVoxel>* voxel = voxels_.find(key)) {
    matchInTree(**voxel, p_w, cov_p_w, &best);
  }
  const bool own_voxel_matched = best.found;
  if (!best.found || config_.always_search_neighbours) {
    const Eigen::Vector3d offset = p_w - centerOf(key);
    const double quarter = 0.25 * config_.voxel_size_m;
    for (int axis = 0; axis < 3; ++axis) {
      int step = 0;
      if (offset(axis) > quarter) step = 1;
      if (offset(axis) < -quarter) step = -1;
      if (step == 0) continue;
      VoxelKey near = key;
      (axis == 0 ? near.x : axis == 1 ? near.y : near.z) += step;
      if (const std::unique_ptr<RootVoxel>* voxel = voxels_.find(near)) {
        matchInTree(**voxel, p_w, cov_p_w, &best);
      }
    }
  }
  if (!best.found) return std::nullopt;
  // A match from a neighbour depends on which neighbours were searched (the point's offset in
  // its voxel): counted as contested.
  best.match.candidates = own_voxel_matched ? best.passed : std::max(best.passed, 2);
  return best.match;
}

PruneResult VoxelMap::prune(const Eigen::Vector3d& p_w) {
  PruneResult result;
  if (!p_w.allFinite()) return result;
  const double radius2 = config_.prune_radius_m * config_.prune_radius_m;
  std::vector<VoxelKey> far;  // erased after the scan (erasing moves entries of the table)
  voxels_.forEach([&](const VoxelKey& key, std::unique_ptr<RootVoxel>& voxel) {
    if ((centerOf(key) - p_w).squaredNorm() <= radius2) return;
    const std::vector<int>& ids = voxel->visual_point_ids;
    result.dropped_visual_point_ids.insert(result.dropped_visual_point_ids.end(), ids.begin(),
                                           ids.end());
    ++result.dropped_voxels;
    for (const AnchorShare& share : voxel->anchor_shares) releaseEpoch(share.epoch);
    far.push_back(key);
  });
  for (const VoxelKey& key : far) voxels_.erase(key);
  return result;
}

void VoxelMap::releaseEpoch(int epoch) {
  const auto count = epoch_voxels_.find(epoch);
  if (count != epoch_voxels_.end() && --count->second <= 0) epoch_voxels_.erase(count);
}

void VoxelMap::addAnchorPoint(RootVoxel* voxel, int epoch) {
  std::vector<AnchorShare>& shares = voxel->anchor_shares;
  if (!shares.empty() && shares.back().epoch == epoch) {  // the common case: this scan's epoch
    ++shares.back().points;
    return;
  }
  for (AnchorShare& share : shares) {
    if (share.epoch == epoch) {
      ++share.points;
      return;
    }
  }
  shares.push_back(AnchorShare{epoch, 1});
  ++epoch_voxels_[epoch];
  if (shares.size() > kMaxAnchorShares) {  // the two oldest become one (neighbours in time)
    shares[1].points += shares[0].points;
    releaseEpoch(shares[0].epoch);
    shares.erase(shares.begin());
  }
}

void VoxelMap::relabelAnchorEpoch(int from, int to) {
  if (from == to || from < 0 || to < 0 || epoch_voxels_.count(from) == 0) return;
  voxels_.forEach([&](const VoxelKey&, std::unique_ptr<RootVoxel>& voxel) {
    std::vector<AnchorShare>& shares = voxel->anchor_shares;
    auto source = std::find_if(shares.begin(), shares.end(),
                               [from](const AnchorShare& s) { return s.epoch == from; });
    if (source == shares.end()) return;
    auto target = std::find_if(shares.begin(), shares.end(),
                               [to](const AnchorShare& s) { return s.epoch == to; });
    releaseEpoch(from);
    if (target != shares.end()) {
      target->points += source->points;
      shares.erase(source);
    } else {
      source->epoch = to;
      ++epoch_voxels_[to];
    }
  });
}

int VoxelMap::numPlanes() const {
  int count = 0;
  voxels_.forEach([&count](const VoxelKey&, const std::unique_ptr<RootVoxel>& voxel) {
    voxel->octree.forEachPlane([&count](const OctreeNode&) { ++count; });
  });
  return count;
}

size_t VoxelMap::approxMemoryBytes() const {
  int nodes = 0;
  int points = 0;
  int fit_sums = 0;
  voxels_.forEach([&](const VoxelKey&, const std::unique_ptr<RootVoxel>& voxel) {
    voxel->octree.countSubtree(&nodes, &points, &fit_sums);
    nodes -= 1;  // the root node is inside RootVoxel
  });
  const size_t slot_bytes = sizeof(VoxelKey) + sizeof(void*) + sizeof(void*);  // key, ptr, flag
  return voxels_.size() * sizeof(RootVoxel) + voxels_.capacity() * slot_bytes +
         static_cast<size_t>(nodes) * sizeof(OctreeNode) +
         static_cast<size_t>(points) * sizeof(PointWithCov) +
         static_cast<size_t>(fit_sums) * sizeof(PlaneFitSums);
}

void VoxelMap::forEachVoxel(const std::function<void(const VoxelKey&, const RootVoxel&)>& f) const {
  voxels_.forEach(
      [&f](const VoxelKey& key, const std::unique_ptr<RootVoxel>& voxel) { f(key, *voxel); });
}

}  // namespace omnilivo
