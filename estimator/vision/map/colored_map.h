#pragma once
// The RGB-colored map: registered LiDAR points kept one per cell of a voxel grid, each colored
// from the camera that sees it best so far. "Best" is the view score cos(angle between the
// viewing ray and the optical axis) / depth: frontal (near the image centre) and close views
// win; a later, better view re-colors the point. Bounded: at most max_points cells.
// Deterministic: points are kept in arrival order.

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "estimator/core/flat_hash_map.h"
#include "estimator/core/voxel_key.h"
#include "estimator/vision/camera/camera_model.h"

namespace omnilivo {

struct ColoredMapConfig {
  bool enabled = true;
  double voxel_m = 0.1;  // one colored point per cell
  int max_points = 2'000'000;
  double border_px = 2.0;  // pixels kept from the image edge when sampling
};

class ColoredMap {
 public:
  explicit ColoredMap(const ColoredMapConfig& config = {});

  /// Colors the world points p_w seen by `camera` at pose T_c_w from `rgb` (CV_8UC3, RGB order)
  /// or, when it is empty, from `gray` (CV_8UC1, replicated into the three channels). Points
  /// without a better view than the one stored are left as they are. Returns how many points
  /// were colored or re-colored.
  int colorPoints(const std::vector<Eigen::Vector3d>& p_w, const CameraModel& camera,
                  const Eigen::Isometry3d& T_c_w, const cv::Mat& rgb, const cv::Mat& gray);

  size_t size() const { return p_w_.size(); }
  const std::vector<Eigen::Vector3f>& points() const { return p_w_; }
  const std::vector<std::array<uint8_t, 3>>& colors() const { return rgb_; }
  /// Gray value of each point's colour (for the intensity field).
  const std::vector<float>& intensities() const { return intensity_; }
  int64_t droppedAtCap() const { return dropped_at_cap_; }
  /// Approximate bytes of the points, colours, scores and the cell index.
  size_t approxMemoryBytes() const;

 private:
  ColoredMapConfig config_;
  FlatHashMap<VoxelKey, int, VoxelKeyHash> index_;  // cell -> point index
  std::vector<Eigen::Vector3f> p_w_;
  std::vector<std::array<uint8_t, 3>> rgb_;
  std::vector<float> intensity_;
  std::vector<float> score_;
  int64_t dropped_at_cap_ = 0;
};

}  // namespace omnilivo
