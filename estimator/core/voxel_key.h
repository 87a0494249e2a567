#pragma once
// Integer coordinates of a cell of a regular grid (voxel map, downsampling grid, exported map
// clouds) and their hash. The hash fixes the iteration order of the hash maps keyed by it, and so
// the order of the points in the written maps: it must not change.

#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

#include "estimator/core/floor_index.h"

namespace omnilivo {

/// Cell (x, y, z) = floor(p / cell size) per axis.
struct VoxelKey {
  int64_t x = 0, y = 0, z = 0;
  bool operator==(const VoxelKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct VoxelKeyHash {
  size_t operator()(const VoxelKey& k) const {
    // Large odd multipliers (Teschner et al. 2003) on 64-bit keys, mixed by xor.
    const uint64_t h = static_cast<uint64_t>(k.x) * 73856093ULL ^
                       static_cast<uint64_t>(k.y) * 19349669ULL ^
                       static_cast<uint64_t>(k.z) * 83492791ULL;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

/// The cell of coordinates already divided by the cell size, floor per axis (floorIndex: exact
/// for |s| < 2^62, which the callers guarantee). Each caller keeps its own scaling: p / size and
/// p * (1 / size) differ in the last bit, and so in the cell of a point on a border.
inline VoxelKey floorKey(const Eigen::Vector3d& s) {
  return {floorIndex(s.x()), floorIndex(s.y()), floorIndex(s.z())};
}

}  // namespace omnilivo
