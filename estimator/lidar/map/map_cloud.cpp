#include "estimator/lidar/map/map_cloud.h"

#include <cmath>

namespace omnilivo {

LioMapCloud::LioMapCloud(const MapCloudConfig& config) : config_(config) {}

int LioMapCloud::add(const std::vector<Eigen::Vector3f>& p_w, const std::vector<float>& intensity) {
  if (!config_.enabled) return 0;
  int stored = 0;
  const double inv = config_.voxel_m > 0.0 ? 1.0 / config_.voxel_m : 0.0;
  for (size_t i = 0; i < p_w.size(); ++i) {
    const Eigen::Vector3d p = p_w[i].cast<double>();
    if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e12) continue;
    if (inv > 0.0) {
      // std::floor, not floorKey: p * inv is not bounded by 2^62 here (voxel_m may be tiny).
      const VoxelKey key{static_cast<int64_t>(std::floor(p.x() * inv)),
                         static_cast<int64_t>(std::floor(p.y() * inv)),
                         static_cast<int64_t>(std::floor(p.z() * inv))};
      if (cells_.count(key)) continue;
      if (static_cast<int64_t>(p_w_.size()) >= config_.max_points) {
        ++dropped_at_cap_;
        continue;
      }
      cells_.insert(key);
    } else if (static_cast<int64_t>(p_w_.size()) >= config_.max_points) {
      ++dropped_at_cap_;
      continue;
    }
    p_w_.push_back(p_w[i]);
    intensity_.push_back(i < intensity.size() ? intensity[i] : 0.f);
    ++stored;
  }
  return stored;
}

size_t LioMapCloud::approxMemoryBytes() const {
  // An unordered_set node: the key, the next pointer and the cached hash; plus its bucket.
  const size_t node_bytes = sizeof(VoxelKey) + 2 * sizeof(void*);
  return p_w_.capacity() * sizeof(Eigen::Vector3f) + intensity_.capacity() * sizeof(float) +
         cells_.size() * node_bytes + cells_.bucket_count() * sizeof(void*);
}

}  // namespace omnilivo
