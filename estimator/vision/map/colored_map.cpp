#include "estimator/vision/map/colored_map.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

/// Bilinear sample of channel ch of an 8-bit image (1 or 3 channels) at uv (inside the image).
double sample(const cv::Mat& img, const Eigen::Vector2d& uv, int ch) {
  const int u0 = static_cast<int>(std::floor(uv.x())), v0 = static_cast<int>(std::floor(uv.y()));
  const int u1 = std::min(u0 + 1, img.cols - 1), v1 = std::min(v0 + 1, img.rows - 1);
  const double fu = uv.x() - u0, fv = uv.y() - v0;
  const int n = img.channels();
  auto at = [&](int v, int u) { return static_cast<double>(img.ptr<uint8_t>(v)[u * n + ch]); };
  return (1 - fv) * ((1 - fu) * at(v0, u0) + fu * at(v0, u1)) +
         fv * ((1 - fu) * at(v1, u0) + fu * at(v1, u1));
}

uint8_t toByte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

}  // namespace

ColoredMap::ColoredMap(const ColoredMapConfig& config) : config_(config) {}

int ColoredMap::colorPoints(const std::vector<Eigen::Vector3d>& p_w, const CameraModel& camera,
                            const Eigen::Isometry3d& T_c_w, const cv::Mat& rgb,
                            const cv::Mat& gray) {
  if (!config_.enabled) return 0;
  const bool use_rgb = !rgb.empty() && rgb.type() == CV_8UC3;
  const cv::Mat& img = use_rgb ? rgb : gray;
  if (img.empty() || (!use_rgb && img.type() != CV_8UC1) || img.cols != camera.width() ||
      img.rows != camera.height()) {
    return 0;
  }
  const double cell = config_.voxel_m > 0.0 ? config_.voxel_m : 1e-3;
  int changed = 0;
  for (const Eigen::Vector3d& p : p_w) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d p_c = T_c_w * p;
    Eigen::Vector2d uv;
    if (camera.project(p_c, &uv, nullptr, config_.border_px) != ProjectionStatus::kOk) continue;
    const double depth = p_c.norm();
    const float score = static_cast<float>(p_c.z() / depth / std::max(depth, 0.1));
    // std::floor, not floorKey: p / cell is not bounded by 2^62 here (voxel_m may be tiny).
    const VoxelKey key{static_cast<int64_t>(std::floor(p.x() / cell)),
                       static_cast<int64_t>(std::floor(p.y() / cell)),
                       static_cast<int64_t>(std::floor(p.z() / cell))};
    const int* found = index_.find(key);
    int idx;
    if (found == nullptr) {
      if (static_cast<int64_t>(p_w_.size()) >= config_.max_points) {
        ++dropped_at_cap_;
        continue;
      }
      idx = static_cast<int>(p_w_.size());
      index_.emplace(key, idx);
      p_w_.push_back(p.cast<float>());
      rgb_.push_back({0, 0, 0});
      intensity_.push_back(0.f);
      score_.push_back(-1.f);
    } else {
      idx = *found;
      if (score_[static_cast<size_t>(idx)] >= score) continue;
    }
    std::array<uint8_t, 3> c;
    for (int ch = 0; ch < 3; ++ch)
      c[static_cast<size_t>(ch)] = toByte(sample(img, uv, use_rgb ? ch : 0));
    rgb_[static_cast<size_t>(idx)] = c;
    intensity_[static_cast<size_t>(idx)] =
        static_cast<float>(0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2]);
    score_[static_cast<size_t>(idx)] = score;
    ++changed;
  }
  return changed;
}

size_t ColoredMap::approxMemoryBytes() const {
  return p_w_.capacity() * sizeof(Eigen::Vector3f) + rgb_.capacity() * sizeof(rgb_[0]) +
         intensity_.capacity() * sizeof(float) + score_.capacity() * sizeof(float) +
         index_.capacity() * (sizeof(VoxelKey) + sizeof(int) + sizeof(void*));
}

}  // namespace omnilivo
