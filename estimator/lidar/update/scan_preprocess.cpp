#include "estimator/lidar/update/scan_preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "estimator/core/flat_hash_map.h"
#include "estimator/core/voxel_key.h"

namespace omnilivo {
namespace {

// Cells stay exact (and far from int64 overflow) below this many voxel edges from the origin.
constexpr double kMaxCells = 1e15;

// Cells within this many voxel edges of the origin pack into one 64-bit key (21 bits per axis).
constexpr int64_t kPackedHalfRange = int64_t{1} << 20;

/// Set of packed cell keys: open addressing in one array of keys (8 bytes a slot, a quarter of a
/// FlatHashMap<VoxelKey, char> slot, so that the table of a 20k-point scan stays in L2).
class PackedCellSet {
 public:
  explicit PackedCellSet(size_t n) {
    size_t capacity = 64;
    while (capacity < 2 * n) capacity *= 2;
    slots_.assign(capacity, kEmpty);
    mask_ = capacity - 1;
    shift_ = 64;
    for (size_t c = capacity; c > 1; c >>= 1) --shift_;
  }
  /// True when `key` was not there yet.
  bool insert(uint64_t key) {
    for (size_t i = (key * 0x9E3779B97F4A7C15ULL) >> shift_;; i = (i + 1) & mask_) {
      if (slots_[i] == kEmpty) {
        slots_[i] = key;
        return true;
      }
      if (slots_[i] == key) return false;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~uint64_t{0};  // never a packed key (bit 63 is 0)
  std::vector<uint64_t> slots_;
  size_t mask_ = 0;
  int shift_ = 64;
};

/// The range gate on the squared bounds: finite and min2 <= |p|^2 <= max2. A non-finite
/// coordinate gives a NaN (fails both comparisons) or an infinite |p|^2 (a float squared never
/// overflows a double).
bool passesRangeGate(const Eigen::Vector3f& p, double min2, double max2) {
  const double r2 = p.cast<double>().squaredNorm();
  return r2 >= min2 && r2 <= max2 && std::isfinite(r2);
}

bool cellOf(const Eigen::Vector3d& p, double inv, VoxelKey* key) {
  const Eigen::Vector3d s = p * inv;
  if (!s.allFinite() || s.cwiseAbs().maxCoeff() > kMaxCells) return false;
  *key = floorKey(s);
  return true;
}

bool packable(const VoxelKey& k) {
  return k.x >= -kPackedHalfRange && k.x < kPackedHalfRange && k.y >= -kPackedHalfRange &&
         k.y < kPackedHalfRange && k.z >= -kPackedHalfRange && k.z < kPackedHalfRange;
}

uint64_t pack(const VoxelKey& k) {
  return (static_cast<uint64_t>(k.x + kPackedHalfRange) << 42) |
         (static_cast<uint64_t>(k.y + kPackedHalfRange) << 21) |
         static_cast<uint64_t>(k.z + kPackedHalfRange);
}

/// One index per occupied cell, the first in input order: with packed keys when every cell
/// packs (the scan within ~1000 km of the origin at 1 m cells), else with the generic map.
std::vector<int> firstPerCell(const std::vector<Eigen::Vector3d>& p, double voxel_m) {
  const double inv = 1.0 / voxel_m;
  std::vector<VoxelKey> cells(p.size());
  std::vector<char> valid(p.size(), 0);
  bool all_packable = true;
  for (size_t i = 0; i < p.size(); ++i) {
    if (!cellOf(p[i], inv, &cells[i])) continue;
    valid[i] = 1;
    all_packable = all_packable && packable(cells[i]);
  }
  std::vector<int> kept;
  kept.reserve(p.size());
  if (all_packable) {
    PackedCellSet occupied(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      if (valid[i] && occupied.insert(pack(cells[i]))) kept.push_back(static_cast<int>(i));
    }
    return kept;
  }
  // One flat table sized for the scan (a node-based set would allocate on every insert).
  FlatHashMap<VoxelKey, char, VoxelKeyHash> occupied;
  occupied.reserve(p.size());
  for (size_t i = 0; i < p.size(); ++i) {
    if (valid[i] && occupied.emplace(cells[i], 1).second) kept.push_back(static_cast<int>(i));
  }
  return kept;
}

/// At most max_points (> 0) of *kept: every k-th with k = ceil(n / max), spread over the sweep.
void capPoints(int max_points, std::vector<int>* kept) {
  if (max_points <= 0 || static_cast<int>(kept->size()) <= max_points) return;
  const size_t n = kept->size();
  const size_t k = (n + static_cast<size_t>(max_points) - 1) / static_cast<size_t>(max_points);
  std::vector<int> thinned;
  thinned.reserve(static_cast<size_t>(max_points));
  for (size_t i = 0; i < n; i += k) thinned.push_back((*kept)[i]);
  kept->swap(thinned);
}

}  // namespace

std::vector<int> selectValidPoints(const std::vector<TimedPoint>& points, double min_range_m,
                                   double max_range_m, int stride) {
  std::vector<int> out;
  const size_t step = static_cast<size_t>(std::max(1, stride));
  out.reserve(points.size() / step + 1);
  const double min2 = min_range_m * min_range_m;
  const double max2 = max_range_m * max_range_m;
  for (size_t i = 0; i < points.size(); i += step) {
    if (passesRangeGate(points[i].point.p_l, min2, max2)) out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<int> voxelDownsample(const std::vector<Eigen::Vector3d>& p, double voxel_m,
                                 int max_points) {
  std::vector<int> kept;
  if (voxel_m > 0.0) {
    kept = firstPerCell(p, voxel_m);
  } else {
    kept.reserve(p.size());
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i].allFinite()) kept.push_back(static_cast<int>(i));
    }
  }
  capPoints(max_points, &kept);
  return kept;
}

std::vector<int> downsampleRawPoints(const std::vector<TimedPoint>& points,
                                     const std::vector<int>& valid, const Eigen::Isometry3d& T_b_l,
                                     double voxel_m, int max_points) {
  std::vector<Eigen::Vector3d> p_b;
  p_b.reserve(valid.size());
  for (int i : valid)
    p_b.push_back(T_b_l * points[static_cast<size_t>(i)].point.p_l.cast<double>());
  std::vector<int> kept = voxelDownsample(p_b, voxel_m, max_points);
  for (int& k : kept) k = valid[static_cast<size_t>(k)];
  return kept;
}

RawSelection selectAndDownsample(const std::vector<TimedPoint>& points, double min_range_m,
                                 double max_range_m, int stride, const Eigen::Isometry3d& T_b_l,
                                 double voxel_m, int max_points) {
  RawSelection out;
  const size_t step = static_cast<size_t>(std::max(1, stride));
  if (voxel_m > 0.0) {
    // selectValidPoints' gate, then downsampleRawPoints' cell of the point in B, per point.
    const double min2 = min_range_m * min_range_m;
    const double max2 = max_range_m * max_range_m;
    const double inv = 1.0 / voxel_m;
    PackedCellSet occupied(points.size() / step + 1);
    out.kept.reserve(points.size() / step + 1);
    bool packed = true;
    // A cell coordinate below this in magnitude floors into the packed range.
    const double pack_limit = static_cast<double>(kPackedHalfRange - 1);
    for (size_t i = 0; i < points.size(); i += step) {
      if (!passesRangeGate(points[i].point.p_l, min2, max2)) continue;
      ++out.valid;
      const Eigen::Vector3d s = (T_b_l * points[i].point.p_l.cast<double>()) * inv;  // as cellOf
      if (!(std::abs(s.x()) < pack_limit && std::abs(s.y()) < pack_limit &&
            std::abs(s.z()) < pack_limit)) {
        packed = false;  // beyond the packed keys (or not finite): the two-step form decides
        break;
      }
      if (occupied.insert(pack(floorKey(s)))) out.kept.push_back(static_cast<int>(i));
    }
    if (packed) {
      capPoints(max_points, &out.kept);
      return out;
    }
  }
  const std::vector<int> valid = selectValidPoints(points, min_range_m, max_range_m, stride);
  out.valid = static_cast<int>(valid.size());
  out.kept = downsampleRawPoints(points, valid, T_b_l, voxel_m, max_points);
  return out;
}

}  // namespace omnilivo
