#pragma once
// The probabilistic adaptive voxel map (paper Sec. "Unified Voxel Mapping", Eq. 17; Yuan et al.
// 2022): root voxels hashed by the int64 key floor(p / voxel_size), each the root of an octree of
// planes (OctreeNode). insertScan() adds world points with covariances; associate() finds the
// most likely plane for a point (Eq. 16 gating); prune() drops voxels far from the sensor so the
// memory stays bounded over a long sequence. Single-threaded; not thread-safe for writes.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "estimator/core/flat_hash_map.h"
#include "estimator/core/voxel_key.h"
#include "estimator/lidar/map/plane_fit.h"
#include "estimator/lidar/map/voxel_map_config.h"
#include "estimator/lidar/map/voxel_octree.h"

namespace omnilivo {

/// One root voxel V_k = {G_k, W_k, S_k} (Eq. 17): the octree holds the planes G_k and the
/// subdivision S_k; `visual_point_ids` is W_k, left to the vision map (ids of its visual points
/// whose position falls in this voxel; the LiDAR map never reads or changes it, and prune()
/// hands the ids of dropped voxels back so the vision map can free those points).
/// `cov_anchor_w` is the map-anchor covariance of the voxel: the covariance of the world twist
/// [φ; t] (p -> p + φ x p + t) by which the voxel's content is displaced because the pose it was
/// inserted at was uncertain (worldAnchorCovariance of the first scan that created the voxel;
/// zero when the scans came without one). The whole voxel shares it (one pose error for all its
/// points, not averaged over them). `anchor_shares` splits the voxel's points by the tracked
/// anchor epoch (map_epochs.h) of the scans that stored them, in order of arrival: the voxel is
/// displaced by Σ_k (points_k / Σ points) a_k. At most kMaxAnchorShares (the two oldest are
/// folded together beyond that).
struct AnchorShare {
  int epoch = -1;
  int points = 0;
};
constexpr size_t kMaxAnchorShares = 4;

struct RootVoxel {
  explicit RootVoxel(const Eigen::Vector3d& center_w, double size)
      : octree(center_w, 0.5 * size, 0) {}
  OctreeNode octree;
  std::vector<int> visual_point_ids;
  Matrix6d cov_anchor_w = Matrix6d::Zero();
  std::vector<AnchorShare> anchor_shares;
};

/// The plane a point was associated with, and the residual of Eq. (16) at the query point.
/// `plane` points into the map: valid until the next insertScan() / prune().
struct PlaneMatch {
  const Plane* plane = nullptr;
  double distance = 0.0;  // signed n^T (p_w - q)
  double sigma2 = 0.0;    // J_nq Σ_nq J_nq^T + n^T Σ_p n  (Yuan et al., Eq. 12)
  int level = 0;          // octree level of the plane (0 = root voxel)
  int candidates = 1;     // planes that passed the gates (>= 2 also for a neighbour voxel's match)
  const Matrix6d* cov_anchor_w = nullptr;  // RootVoxel::cov_anchor_w of the plane's voxel
  const std::vector<AnchorShare>* anchor_shares = nullptr;  // RootVoxel::anchor_shares
};

struct PruneResult {
  int dropped_voxels = 0;
  std::vector<int> dropped_visual_point_ids;
};

class VoxelMap {
 public:
  /// The config must pass validate(); an invalid one is replaced by the defaults and the error
  /// kept in configError() (the map never throws on bad settings).
  explicit VoxelMap(const VoxelMapConfig& config = {});

  const VoxelMapConfig& config() const { return config_; }
  const std::optional<std::string>& configError() const { return config_error_; }

  /// Adds world points with covariances; non-finite or out-of-range points are skipped and
  /// counted. Every touched node is fit / refit / split / frozen once, after all points are in.
  /// Returns the number of points skipped. `cov_anchor_w` (worldAnchorCovariance of the pose
  /// the scan was registered at), when given, becomes the anchor of the voxels this scan creates,
  /// and every point it stores counts for `anchor_epoch` (>= 0) in its voxel's anchor_shares.
  int insertScan(const std::vector<PointWithCov>& points, const Matrix6d* cov_anchor_w = nullptr,
                 int anchor_epoch = -1);

  /// The most likely plane for p_w (with world covariance cov_p_w): the highest density of
  /// N(r; 0, sigma_r^2) among the planes (any octree level) of p's root voxel that pass the
  /// projection and k-sigma gates; when none does, among those of the face neighbours on the
  /// sides where p lies in the outer quarter of its voxel (VoxelMap's "near voxel", up to one
  /// per axis; config.always_search_neighbours compares them always). Nothing when none passes.
  std::optional<PlaneMatch> associate(const Eigen::Vector3d& p_w,
                                      const Eigen::Matrix3d& cov_p_w) const;

  /// Drops every root voxel whose centre is farther than config().prune_radius_m from p_w.
  PruneResult prune(const Eigen::Vector3d& p_w);

  /// Integer coordinates of the root voxel of p_w: floor(p_w / voxel_size) per axis.
  VoxelKey keyOf(const Eigen::Vector3d& p_w) const;
  Eigen::Vector3d centerOf(const VoxelKey& key) const;
  /// The root voxel holding p_w, or nullptr (also for non-finite p_w).
  const RootVoxel* find(const Eigen::Vector3d& p_w) const;
  RootVoxel* find(const Eigen::Vector3d& p_w);
  /// The root voxel holding p_w, created (empty) when missing; nullptr for non-finite p_w.
  RootVoxel* findOrCreate(const Eigen::Vector3d& p_w);

  size_t numVoxels() const { return voxels_.size(); }
  int numPlanes() const;
  /// Rough memory of the map in bytes: nodes, stored points and hash buckets.
  size_t approxMemoryBytes() const;
  /// Calls f(const VoxelKey&, const RootVoxel&) for every root voxel (in an order that is the
  /// same for the same scans, not their insertion order).
  void forEachVoxel(const std::function<void(const VoxelKey&, const RootVoxel&)>& f) const;
  void clear() {
    voxels_.clear();
    epoch_voxels_.clear();
  }
  /// Root voxels whose anchor_shares name each epoch (epochs with at least one voxel).
  const std::map<int, int>& anchorEpochVoxels() const { return epoch_voxels_; }
  /// Epoch `from`'s shares become epoch `to`'s (MapEpochs::merge).
  void relabelAnchorEpoch(int from, int to);

 private:
  bool validPoint(const Eigen::Vector3d& p_w) const;
  void addAnchorPoint(RootVoxel* voxel, int epoch);
  void releaseEpoch(int epoch);
  struct Candidate;
  void matchInTree(const RootVoxel& voxel, const Eigen::Vector3d& p_w,
                   const Eigen::Matrix3d& cov_p_w, Candidate* best) const;

  VoxelMapConfig config_;
  std::optional<std::string> config_error_;
  // One flat table of (key, pointer) slots: a lookup touches one or two cache lines (the
  // per-point association's hot path); RootVoxels live behind the pointers and never move.
  FlatHashMap<VoxelKey, std::unique_ptr<RootVoxel>, VoxelKeyHash> voxels_;
  std::map<int, int> epoch_voxels_;
};

/// The plane's share of the variance of r = n^T (p - q): J_nq Σ_nq J_nq^T, J_nq = [(p - q)^T,
/// -n^T].
double planeDistanceVariance(const Plane& plane, const Eigen::Vector3d& p_w);

/// Variance of r = n^T (p - q) from the plane covariance and the point covariance (Yuan et al.):
/// sigma_r^2 = J_nq Σ_nq J_nq^T + n^T Σ_p n.
inline double pointToPlaneVariance(const Plane& plane, const Eigen::Vector3d& p_w,
                                   const Eigen::Matrix3d& cov_p_w) {
  return planeDistanceVariance(plane, p_w) + plane.n_w.dot(cov_p_w * plane.n_w);
}

}  // namespace omnilivo
