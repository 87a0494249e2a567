#pragma once
// The LiDAR (optionally colored) map as binary PCD and PLY files, written through PCL
// (pcl::io::savePCDFileBinary / savePLYFileBinary) so that pcl_viewer, CloudCompare and Open3D
// read them. Fields: x y z intensity (float32), plus rgb when the cloud has colours (PCD: packed
// float "rgb"; PLY: uchar red green blue). PCL's headers stay inside map_io.cpp. Errors name the
// file; nothing throws.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"

namespace omnilivo {

/// Points in the world frame W with intensity and optional 8-bit RGB colours.
struct MapCloud {
  std::vector<Eigen::Vector3f> p_w;
  std::vector<float> intensity;             // empty (all 0) or one per point
  std::vector<std::array<uint8_t, 3>> rgb;  // empty (no colour fields) or one per point

  size_t size() const { return p_w.size(); }
  bool hasRgb() const { return !rgb.empty(); }
};

/// Why the cloud cannot be written ("" when it can): field lengths that do not match.
std::string checkMapCloud(const MapCloud& cloud);

/// Binary PCD (PCL's savePCDFileBinary). An empty cloud gives a valid file with 0 points.
Status writeMapPcd(const std::string& path, const MapCloud& cloud);

/// Binary little-endian PLY (PCL's savePLYFileBinary), vertices only.
Status writeMapPly(const std::string& path, const MapCloud& cloud);

}  // namespace omnilivo
