#pragma once
// Tiny MuJoCo scenes for the sensor tests, written into a fresh temporary directory.
// Room: interior x in [-4, 4], y in [-3, 3], z in [0, 3], walls are boxes outside it.

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <memory>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Geometry>

#include "estimator/types/measurement.h"
#include "sim/sensors/lidar_raycaster.h"
#include "sim/world/mujoco_world.h"
#include "sim/world/scene_mesh.h"

namespace omnilivo::sensor_test {

inline const Eigen::Vector3d kRoomLo(-4.0, -3.0, 0.0);
inline const Eigen::Vector3d kRoomHi(4.0, 3.0, 3.0);
// The marker sphere (only in scenes built with marker = true).
inline const Eigen::Vector3d kMarkerCentre(3.0, 0.7, 1.55);
constexpr double kMarkerRadius = 0.15;

inline std::string makeTempDir() {
  std::string templ = testing::TempDir() + "omnilivo_sensors_XXXXXX";
  char* dir = mkdtemp(templ.data());
  EXPECT_NE(dir, nullptr);
  return dir != nullptr ? std::string(dir) : testing::TempDir();
}

inline std::string writeFile(const std::string& dir, const std::string& name,
                             const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

/// The room scene; `extra` is spliced into <worldbody>.
inline std::string roomXml(bool marker, int offwidth = 320, int offheight = 240,
                           const std::string& extra = "") {
  std::string xml = R"(<mujoco model="sensor_test_room">
  <visual>
    <global offwidth=")" +
                    std::to_string(offwidth) + R"(" offheight=")" + std::to_string(offheight) +
                    R"("/>
    <quality offsamples="0" numslices="64" numstacks="32" shadowsize="1024"/>
    <headlight active="0"/>
  </visual>
  <asset>
    <texture name="checker" type="2d" builtin="checker" rgb1="1 1 1" rgb2="0 0 0"
             width="64" height="64"/>
    <material name="checker_mat" texture="checker" texrepeat="4 4"/>
  </asset>
  <worldbody>
    <light name="ceiling" pos="0 0 2.8" dir="0 0 -1" directional="false" castshadow="false"
           diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0" attenuation="1 0 0"
           cutoff="180"/>
    <geom name="floor" type="box" pos="0 0 -0.05" size="4.2 3.2 0.05" rgba="0.5 0.5 0.5 1"/>
    <geom name="ceiling" type="box" pos="0 0 3.05" size="4.2 3.2 0.05" rgba="0.7 0.7 0.7 1"/>
    <geom name="wall_xp" type="box" pos="4.05 0 1.5" size="0.05 3.2 1.6" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_xn" type="box" pos="-4.05 0 1.5" size="0.05 3.2 1.6" rgba="0.1 0.1 0.1 1"/>
    <geom name="wall_yp" type="box" pos="0 3.05 1.5" size="4.2 0.05 1.6" rgba="0.6 0.4 0.3 1"/>
    <geom name="wall_yn" type="box" pos="0 -3.05 1.5" size="4.2 0.05 1.6" rgba="0.3 0.6 0.4 1"/>
    <body name="rig" mocap="true" pos="0 0 1.2">
      <geom name="rig_box" type="box" size="0.05 0.05 0.05" group="3" rgba="1 0 0 1"/>
    </body>
)";
  if (marker) {
    xml += "    <geom name=\"marker\" type=\"sphere\" size=\"" + std::to_string(kMarkerRadius) +
           "\" pos=\"" + std::to_string(kMarkerCentre.x()) + " " +
           std::to_string(kMarkerCentre.y()) + " " + std::to_string(kMarkerCentre.z()) +
           "\" rgba=\"0.9 0.1 0.1 1\"/>\n";
  }
  xml += extra;
  xml += "  </worldbody>\n</mujoco>\n";
  return xml;
}

inline std::unique_ptr<MujocoWorld> loadRoom(bool marker, int offwidth = 320, int offheight = 240,
                                             const std::string& extra = "") {
  const std::string path =
      writeFile(makeTempDir(), "room.xml", roomXml(marker, offwidth, offheight, extra));
  auto world = MujocoWorld::load(path);
  EXPECT_TRUE(world.ok()) << (world.ok() ? "" : world.error());
  return world.ok() ? std::move(world).value() : nullptr;
}

inline std::shared_ptr<const RayCaster> roomCaster(bool marker) {
  auto world = loadRoom(marker);
  if (world == nullptr) return nullptr;
  auto mesh = buildSceneMesh(world->model(), world->data());
  EXPECT_TRUE(mesh.ok()) << (mesh.ok() ? "" : mesh.error());
  if (!mesh.ok()) return nullptr;
  auto caster = RayCaster::create(std::move(mesh).value());
  EXPECT_TRUE(caster.ok()) << (caster.ok() ? "" : caster.error());
  return caster.ok() ? std::shared_ptr<const RayCaster>(std::move(caster).value()) : nullptr;
}

/// Distance from origin o (inside the room) along unit d to the room's boundary.
inline double roomExitDistance(const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double t = 1e30;
  for (int k = 0; k < 3; ++k) {
    if (d[k] > 1e-12) t = std::min(t, (kRoomHi[k] - o[k]) / d[k]);
    if (d[k] < -1e-12) t = std::min(t, (kRoomLo[k] - o[k]) / d[k]);
  }
  return t;
}

/// |signed distance| of p to the room's boundary (the box surface).
inline double roomBoundaryDistance(const Eigen::Vector3d& p) {
  const Eigen::Vector3d c = 0.5 * (kRoomLo + kRoomHi), h = 0.5 * (kRoomHi - kRoomLo);
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return std::abs(outside + inside);
}

/// A camera frame looking along +x_w of a LiDAR/rig frame L (x forward, y left, z up):
/// z_c = x_l, x_c = -y_l, y_c = -z_l.
inline Eigen::Isometry3d T_l_c_forward() {
  Eigen::Matrix3d R;
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

/// Field-by-field bitwise equality (memcmp of whole structs would compare padding).
inline bool bitIdentical(const LidarScan& a, const LidarScan& b) {
  if (a.t_ns != b.t_ns || a.points.size() != b.points.size()) return false;
  for (size_t i = 0; i < a.points.size(); ++i) {
    const LidarPoint &p = a.points[i], &q = b.points[i];
    if (std::memcmp(p.p_l.data(), q.p_l.data(), 3 * sizeof(float)) != 0 ||
        std::memcmp(&p.intensity, &q.intensity, sizeof(float)) != 0 ||
        p.t_offset_ns != q.t_offset_ns || p.ring != q.ring) {
      return false;
    }
  }
  return true;
}

}  // namespace omnilivo::sensor_test
