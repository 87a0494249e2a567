// estimator/io/map_io: binary PCD and PLY files that PCL reads back with every field.

#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "estimator/io/map_io.h"

namespace omnilivo {
namespace {

std::string tempDirFor(const std::string& name) {
  std::string pattern = testing::TempDir() + "map_io_" + name + "_XXXXXX";
  char* dir = mkdtemp(pattern.data());
  return dir == nullptr ? testing::TempDir() : std::string(dir);
}

MapCloud makeCloud(int n, bool with_rgb) {
  MapCloud cloud;
  for (int i = 0; i < n; ++i) {
    cloud.p_w.emplace_back(0.5f * i, -0.25f * i, 1.0f + 0.125f * i);
    cloud.intensity.push_back(static_cast<float>(i % 7) * 10.f);
    if (with_rgb) {
      cloud.rgb.push_back({static_cast<uint8_t>(i), static_cast<uint8_t>(255 - i),
                           static_cast<uint8_t>(3 * i % 256)});
    }
  }
  return cloud;
}

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return true;
  }
  return false;
}

TEST(MapIo, PcdXyziReadsBackExactly) {
  const std::string path = tempDirFor("pcd") + "/map.pcd";
  const MapCloud cloud = makeCloud(100, false);
  const Status s = writeMapPcd(path, cloud);
  ASSERT_TRUE(s.ok()) << s.error();

  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0);
  EXPECT_TRUE(hasField(blob, "intensity"));
  EXPECT_FALSE(hasField(blob, "rgb"));
  pcl::PointCloud<pcl::PointXYZI> back;
  ASSERT_EQ(pcl::io::loadPCDFile(path, back), 0);
  ASSERT_EQ(back.size(), cloud.size());
  for (size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].x, cloud.p_w[i].x());
    EXPECT_EQ(back[i].y, cloud.p_w[i].y());
    EXPECT_EQ(back[i].z, cloud.p_w[i].z());
    EXPECT_EQ(back[i].intensity, cloud.intensity[i]);
  }
}

TEST(MapIo, PcdWithRgbKeepsIntensityAndColour) {
  const std::string path = tempDirFor("pcdrgb") + "/map.pcd";
  const MapCloud cloud = makeCloud(50, true);
  const Status s = writeMapPcd(path, cloud);
  ASSERT_TRUE(s.ok()) << s.error();
  pcl::PointCloud<pcl::PointXYZRGB> rgb;
  ASSERT_EQ(pcl::io::loadPCDFile(path, rgb), 0);
  pcl::PointCloud<pcl::PointXYZI> xyzi;
  ASSERT_EQ(pcl::io::loadPCDFile(path, xyzi), 0);
  ASSERT_EQ(rgb.size(), cloud.size());
  ASSERT_EQ(xyzi.size(), cloud.size());
  for (size_t i = 0; i < cloud.size(); ++i) {
    EXPECT_EQ(rgb[i].x, cloud.p_w[i].x());
    EXPECT_EQ(rgb[i].r, cloud.rgb[i][0]);
    EXPECT_EQ(rgb[i].g, cloud.rgb[i][1]);
    EXPECT_EQ(rgb[i].b, cloud.rgb[i][2]);
    EXPECT_EQ(xyzi[i].intensity, cloud.intensity[i]);
  }
}

TEST(MapIo, PlyReadsBack) {
  const std::string dir = tempDirFor("ply");
  for (bool with_rgb : {false, true}) {
    const std::string path = dir + (with_rgb ? "/rgb.ply" : "/xyzi.ply");
    const MapCloud cloud = makeCloud(64, with_rgb);
    const Status s = writeMapPly(path, cloud);
    ASSERT_TRUE(s.ok()) << s.error();
    pcl::PCLPointCloud2 blob;
    ASSERT_EQ(pcl::io::loadPLYFile(path, blob), 0);
    EXPECT_EQ(blob.width * blob.height, cloud.size());
    EXPECT_TRUE(hasField(blob, "intensity"));
    pcl::PointCloud<pcl::PointXYZI> xyzi;
    ASSERT_EQ(pcl::io::loadPLYFile(path, xyzi), 0);
    ASSERT_EQ(xyzi.size(), cloud.size());
    for (size_t i = 0; i < cloud.size(); ++i) {
      EXPECT_EQ(xyzi[i].x, cloud.p_w[i].x());
      EXPECT_EQ(xyzi[i].z, cloud.p_w[i].z());
      EXPECT_EQ(xyzi[i].intensity, cloud.intensity[i]);
    }
    if (with_rgb) {
      pcl::PointCloud<pcl::PointXYZRGB> rgb;
      ASSERT_EQ(pcl::io::loadPLYFile(path, rgb), 0);
      ASSERT_EQ(rgb.size(), cloud.size());
      for (size_t i = 0; i < cloud.size(); ++i) {
        EXPECT_EQ(rgb[i].r, cloud.rgb[i][0]);
        EXPECT_EQ(rgb[i].g, cloud.rgb[i][1]);
        EXPECT_EQ(rgb[i].b, cloud.rgb[i][2]);
      }
    }
  }
}

TEST(MapIo, EmptyCloudGivesReadableFile) {
  const std::string path = tempDirFor("empty") + "/map.pcd";
  const Status s = writeMapPcd(path, MapCloud{});
  ASSERT_TRUE(s.ok()) << s.error();
  pcl::PCLPointCloud2 blob;
  ASSERT_EQ(pcl::io::loadPCDFile(path, blob), 0);
  EXPECT_EQ(blob.width * blob.height, 0u);
}

TEST(MapIo, ErrorsNameTheFile) {
  const std::string bad = "/nonexistent_dir_for_omnilivo/sub/map.pcd";
  const Status pcd = writeMapPcd(bad, makeCloud(3, false));
  ASSERT_FALSE(pcd.ok());
  EXPECT_NE(pcd.error().find(bad), std::string::npos) << pcd.error();
  const std::string bad_ply = "/nonexistent_dir_for_omnilivo/sub/map.ply";
  const Status ply = writeMapPly(bad_ply, makeCloud(3, true));
  ASSERT_FALSE(ply.ok());
  EXPECT_NE(ply.error().find(bad_ply), std::string::npos) << ply.error();

  MapCloud mismatched = makeCloud(3, false);
  mismatched.intensity.pop_back();
  const std::string ok_path = tempDirFor("mismatch") + "/map.pcd";
  const Status m = writeMapPcd(ok_path, mismatched);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.error().find(ok_path), std::string::npos);
  EXPECT_NE(m.error().find("intensities"), std::string::npos) << m.error();
}

}  // namespace
}  // namespace omnilivo
