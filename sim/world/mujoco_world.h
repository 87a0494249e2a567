#pragma once
// MujocoWorld: owns one MuJoCo model + data (RAII), loaded from an XML scene. Bad scenes come back
// as an Error naming the file and carrying MuJoCo's own message; nothing here exits the process.
// Lights can be changed at runtime (scenarios dim them over time) and a mocap body (the rig) can be
// posed. Call forward() after changing poses so geom/camera/light world poses are up to date.

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <mujoco/mujoco.h>

#include "estimator/core/status.h"

namespace omnilivo {

class MujocoWorld {
 public:
  /// Loads `xml_path` with mj_loadXML and runs mj_forward once.
  static Result<std::unique_ptr<MujocoWorld>> load(const std::string& xml_path);

  ~MujocoWorld();
  MujocoWorld(const MujocoWorld&) = delete;
  MujocoWorld& operator=(const MujocoWorld&) = delete;

  const std::string& path() const { return path_; }
  const mjModel* model() const { return model_; }
  mjModel* mutable_model() { return model_; }
  const mjData* data() const { return data_; }
  mjData* mutable_data() { return data_; }

  /// mj_forward: world poses of bodies, geoms, cameras and lights.
  void forward();

  /// Poses the mocap body `body_name` (mocap="true") in the world; takes effect at forward().
  Status setMocapPose(const std::string& body_name, const Eigen::Isometry3d& T_w_b);
  bool hasBody(const std::string& body_name) const;

  // ---- lights (values are MuJoCo's OpenGL light colours, usually 0..1 per channel) ----------
  std::vector<std::string> lightNames() const;
  Status setLightDiffuse(const std::string& light_name, const Eigen::Vector3f& rgb);
  Status setLightAmbient(const std::string& light_name, const Eigen::Vector3f& rgb);
  /// Note: MuJoCo 2.2 shades a scene with *no* active light with a fixed fallback (not black);
  /// to darken a scene use scaleLight(name, 0).
  Status setLightActive(const std::string& light_name, bool active);
  /// Multiplies the light's diffuse, ambient and specular colours *as loaded* by `factor` (>= 0),
  /// so repeated calls do not compound: scaleLight(n, 0.5) then scaleLight(n, 1) restores it.
  Status scaleLight(const std::string& light_name, double factor);
  /// Same for the renderer's headlight (<visual><headlight>), which follows the camera.
  Status scaleHeadlight(double factor);
  Eigen::Vector3f lightDiffuse(const std::string& light_name) const;  // zero if unknown

 private:
  MujocoWorld(std::string path, mjModel* model, mjData* data);
  Result<int> lightId(const std::string& light_name) const;

  std::string path_;
  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  // Loaded light colours (nlight x 3 each) and headlight colours, for scaleLight.
  std::vector<float> light_diffuse0_, light_ambient0_, light_specular0_;
  float headlight0_[9] = {};
};

/// Converts a MuJoCo quaternion (w, x, y, z) + position into an isometry and back.
Eigen::Isometry3d isometryFromMj(const double pos[3], const double quat_wxyz[4]);
Eigen::Isometry3d isometryFromMjMat(const double pos[3], const double mat_rowmajor[9]);

}  // namespace omnilivo
