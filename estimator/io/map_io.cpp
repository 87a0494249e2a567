#include "estimator/io/map_io.h"

#include <exception>

#ifdef OMNILIVO_HAVE_PCL
#define PCL_NO_PRECOMPILE
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/register_point_struct.h>

namespace omnilivo::map_io_detail {

/// x y z intensity rgb: PointXYZI plus PCL's packed colour field.
struct EIGEN_ALIGN16 PointXYZIRGB {
  PCL_ADD_POINT4D;
  float intensity;
  PCL_ADD_RGB;
  PCL_MAKE_ALIGNED_OPERATOR_NEW
};

}  // namespace omnilivo::map_io_detail

POINT_CLOUD_REGISTER_POINT_STRUCT(omnilivo::map_io_detail::PointXYZIRGB,
                                  (float, x, x)(float, y, y)(float, z, z)(float, intensity,
                                                                          intensity)(float, rgb,
                                                                                     rgb))
#endif  // OMNILIVO_HAVE_PCL

namespace omnilivo {
namespace {

#ifdef OMNILIVO_HAVE_PCL
template <typename PointT>
void fillXyzi(const MapCloud& cloud, size_t i, PointT* p) {
  p->x = cloud.p_w[i].x();
  p->y = cloud.p_w[i].y();
  p->z = cloud.p_w[i].z();
  p->intensity = cloud.intensity.empty() ? 0.f : cloud.intensity[i];
}

pcl::PointCloud<pcl::PointXYZI> toXyzi(const MapCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZI> out;
  out.resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) fillXyzi(cloud, i, &out[i]);
  out.width = static_cast<uint32_t>(cloud.size());
  out.height = 1;
  out.is_dense = false;
  return out;
}

pcl::PointCloud<map_io_detail::PointXYZIRGB> toXyzirgb(const MapCloud& cloud) {
  pcl::PointCloud<map_io_detail::PointXYZIRGB> out;
  out.resize(cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    fillXyzi(cloud, i, &out[i]);
    out[i].r = cloud.rgb[i][0];
    out[i].g = cloud.rgb[i][1];
    out[i].b = cloud.rgb[i][2];
    out[i].a = 255;
  }
  out.width = static_cast<uint32_t>(cloud.size());
  out.height = 1;
  out.is_dense = false;
  return out;
}

// Runs a PCL writer (which may return < 0 or throw) and names the file in any error.
template <typename WriteFn>
Status runWriter(const std::string& path, const char* what, WriteFn&& write) {
  try {
    const int rc = write();
    if (rc < 0)
      return Error{path + ": cannot write " + what + " (PCL returned " + std::to_string(rc) + ")"};
  } catch (const std::exception& e) {
    return Error{path + ": cannot write " + what + ": " + e.what()};
  }
  return Status::success();
}
#endif  // OMNILIVO_HAVE_PCL

Status prepare(const std::string& path, const MapCloud& cloud) {
  if (path.empty()) return Error{"map output: empty file name"};
  const std::string problem = checkMapCloud(cloud);
  if (!problem.empty()) return Error{path + ": " + problem};
#ifndef OMNILIVO_HAVE_PCL
  return Error{path + ": cannot write the map: omnilivo was built without PCL"};
#else
  return Status::success();
#endif
}

}  // namespace

std::string checkMapCloud(const MapCloud& cloud) {
  if (!cloud.intensity.empty() && cloud.intensity.size() != cloud.size()) {
    return "map cloud has " + std::to_string(cloud.size()) + " points but " +
           std::to_string(cloud.intensity.size()) + " intensities";
  }
  if (!cloud.rgb.empty() && cloud.rgb.size() != cloud.size()) {
    return "map cloud has " + std::to_string(cloud.size()) + " points but " +
           std::to_string(cloud.rgb.size()) + " colours";
  }
  return "";
}

Status writeMapPcd(const std::string& path, const MapCloud& cloud) {
  Status ready = prepare(path, cloud);
  if (!ready.ok()) return ready;
#ifdef OMNILIVO_HAVE_PCL
  return runWriter(path, "binary PCD", [&] {
    return cloud.hasRgb() ? pcl::io::savePCDFileBinary(path, toXyzirgb(cloud))
                          : pcl::io::savePCDFileBinary(path, toXyzi(cloud));
  });
#else
  return ready;
#endif
}

Status writeMapPly(const std::string& path, const MapCloud& cloud) {
  Status ready = prepare(path, cloud);
  if (!ready.ok()) return ready;
#ifdef OMNILIVO_HAVE_PCL
  return runWriter(path, "binary PLY", [&] {
    return cloud.hasRgb() ? pcl::io::savePLYFileBinary(path, toXyzirgb(cloud))
                          : pcl::io::savePLYFileBinary(path, toXyzi(cloud));
  });
#else
  return ready;
#endif
}

}  // namespace omnilivo
