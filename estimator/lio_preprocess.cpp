#include "estimator/lio_preprocess.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "estimator/core/flat_hash_map.h"

namespace omnilivo {
namespace {

struct CellKey {
  int64_t x, y, z;
  bool operator==(const CellKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct CellKeyHash {
  size_t operator()(const CellKey& k) const {
    const uint64_t h = static_cast<uint64_t>(k.x) * 73856093ULL ^
                       static_cast<uint64_t>(k.y) * 19349669ULL ^
                       static_cast<uint64_t>(k.z) * 83492791ULL;
    return static_cast<size_t>(h ^ (h >> 29));
  }
};

// Cells stay exact (and far from int64 overflow) below this many voxel edges from the origin.
constexpr double kMaxCells = 1e15;

}  // namespace

std::vector<int> selectValidPoints(const std::vector<TimedPoint>& points, double min_range_m,
                                   double max_range_m, int stride) {
  std::vector<int> out;
  const size_t step = static_cast<size_t>(std::max(1, stride));
  out.reserve(points.size() / step + 1);
  const double min2 = min_range_m * min_range_m;
  const double max2 = max_range_m * max_range_m;
  for (size_t i = 0; i < points.size(); i += step) {
    const Eigen::Vector3f& p = points[i].point.p_l;
    if (!p.allFinite()) continue;
    const double r2 = p.cast<double>().squaredNorm();
    if (r2 < min2 || r2 > max2) continue;
    out.push_back(static_cast<int>(i));
  }
  return out;
}

std::vector<int> voxelDownsample(const std::vector<Eigen::Vector3d>& p, double voxel_m,
                                 int max_points) {
  std::vector<int> kept;
  kept.reserve(p.size());
  if (voxel_m > 0.0) {
    // One flat table sized for the scan (a node-based set spent most of the downsampling in
    // its per-insert allocation).
    FlatHashMap<CellKey, char, CellKeyHash> occupied;
    occupied.reserve(p.size());
    const double inv = 1.0 / voxel_m;
    for (size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector3d s = p[i] * inv;
      if (!s.allFinite() || s.cwiseAbs().maxCoeff() > kMaxCells) continue;
      const CellKey key{static_cast<int64_t>(std::floor(s.x())),
                        static_cast<int64_t>(std::floor(s.y())),
                        static_cast<int64_t>(std::floor(s.z()))};
      if (occupied.emplace(key, 1).second) kept.push_back(static_cast<int>(i));
    }
  } else {
    for (size_t i = 0; i < p.size(); ++i) {
      if (p[i].allFinite()) kept.push_back(static_cast<int>(i));
    }
  }
  if (max_points > 0 && static_cast<int>(kept.size()) > max_points) {
    // Every k-th with k = ceil(n / max): at most max_points, spread over the whole sweep.
    const size_t n = kept.size();
    const size_t k = (n + static_cast<size_t>(max_points) - 1) / static_cast<size_t>(max_points);
    std::vector<int> thinned;
    thinned.reserve(static_cast<size_t>(max_points));
    for (size_t i = 0; i < n; i += k) thinned.push_back(kept[i]);
    kept.swap(thinned);
  }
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

}  // namespace omnilivo
