#include "sim/world/mujoco_world.h"

#include <algorithm>
#include <cmath>
#include <fstream>

namespace omnilivo {

Eigen::Isometry3d isometryFromMj(const double pos[3], const double quat_wxyz[4]) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(quat_wxyz[0], quat_wxyz[1], quat_wxyz[2], quat_wxyz[3])
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return T;
}

Eigen::Isometry3d isometryFromMjMat(const double pos[3], const double mat_rowmajor[9]) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = mat_rowmajor[3 * r + c];
  }
  T.translation() = Eigen::Vector3d(pos[0], pos[1], pos[2]);
  return T;
}

Result<std::unique_ptr<MujocoWorld>> MujocoWorld::load(const std::string& xml_path) {
  if (!std::ifstream(xml_path).good()) {
    return Error{"MuJoCo scene '" + xml_path + "': cannot open file"};
  }
  char error[1024] = {0};
  mjModel* model = mj_loadXML(xml_path.c_str(), nullptr, error, sizeof(error));
  if (model == nullptr) {
    std::string msg = error[0] != '\0' ? error : "unknown error";
    return Error{"MuJoCo scene '" + xml_path + "': mj_loadXML failed: " + msg};
  }
  mjData* data = mj_makeData(model);
  if (data == nullptr) {
    mj_deleteModel(model);
    return Error{"MuJoCo scene '" + xml_path + "': mj_makeData failed (out of memory?)"};
  }
  std::unique_ptr<MujocoWorld> world(new MujocoWorld(xml_path, model, data));
  world->forward();
  return world;
}

MujocoWorld::MujocoWorld(std::string path, mjModel* model, mjData* data)
    : path_(std::move(path)), model_(model), data_(data) {
  const int n = 3 * model_->nlight;
  light_diffuse0_.assign(model_->light_diffuse, model_->light_diffuse + n);
  light_ambient0_.assign(model_->light_ambient, model_->light_ambient + n);
  light_specular0_.assign(model_->light_specular, model_->light_specular + n);
  for (int k = 0; k < 3; ++k) {
    headlight0_[k] = model_->vis.headlight.ambient[k];
    headlight0_[3 + k] = model_->vis.headlight.diffuse[k];
    headlight0_[6 + k] = model_->vis.headlight.specular[k];
  }
}

MujocoWorld::~MujocoWorld() {
  if (data_ != nullptr) mj_deleteData(data_);
  if (model_ != nullptr) mj_deleteModel(model_);
}

void MujocoWorld::forward() { mj_forward(model_, data_); }

bool MujocoWorld::hasBody(const std::string& body_name) const {
  return mj_name2id(model_, mjOBJ_BODY, body_name.c_str()) >= 0;
}

Status MujocoWorld::setMocapPose(const std::string& body_name, const Eigen::Isometry3d& T_w_b) {
  const int body = mj_name2id(model_, mjOBJ_BODY, body_name.c_str());
  if (body < 0) return Error{"scene '" + path_ + "': no body named '" + body_name + "'"};
  const int mocap = model_->body_mocapid[body];
  if (mocap < 0) {
    return Error{"scene '" + path_ + "': body '" + body_name + "' is not a mocap body"};
  }
  if (!T_w_b.matrix().allFinite()) {
    return Error{"scene '" + path_ + "': non-finite pose for mocap body '" + body_name + "'"};
  }
  const Eigen::Quaterniond q(T_w_b.linear());
  const Eigen::Vector3d p = T_w_b.translation();
  for (int k = 0; k < 3; ++k) data_->mocap_pos[3 * mocap + k] = p[k];
  data_->mocap_quat[4 * mocap + 0] = q.w();
  data_->mocap_quat[4 * mocap + 1] = q.x();
  data_->mocap_quat[4 * mocap + 2] = q.y();
  data_->mocap_quat[4 * mocap + 3] = q.z();
  return Status::success();
}

std::vector<std::string> MujocoWorld::lightNames() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->nlight; ++i)
    names.emplace_back(model_->names + model_->name_lightadr[i]);
  return names;
}

Result<int> MujocoWorld::lightId(const std::string& light_name) const {
  const int id = mj_name2id(model_, mjOBJ_LIGHT, light_name.c_str());
  if (id < 0) return Error{"scene '" + path_ + "': no light named '" + light_name + "'"};
  return id;
}

namespace {
bool validColour(const Eigen::Vector3f& rgb) { return rgb.allFinite() && rgb.minCoeff() >= 0.f; }
}  // namespace

Status MujocoWorld::setLightDiffuse(const std::string& light_name, const Eigen::Vector3f& rgb) {
  auto id = lightId(light_name);
  if (!id.ok()) return Error{id.error()};
  if (!validColour(rgb)) return Error{"light '" + light_name + "': diffuse must be finite, >= 0"};
  for (int k = 0; k < 3; ++k) model_->light_diffuse[3 * *id + k] = rgb[k];
  return Status::success();
}

Status MujocoWorld::setLightAmbient(const std::string& light_name, const Eigen::Vector3f& rgb) {
  auto id = lightId(light_name);
  if (!id.ok()) return Error{id.error()};
  if (!validColour(rgb)) return Error{"light '" + light_name + "': ambient must be finite, >= 0"};
  for (int k = 0; k < 3; ++k) model_->light_ambient[3 * *id + k] = rgb[k];
  return Status::success();
}

Status MujocoWorld::setLightActive(const std::string& light_name, bool active) {
  auto id = lightId(light_name);
  if (!id.ok()) return Error{id.error()};
  model_->light_active[*id] = active ? 1 : 0;
  return Status::success();
}

Status MujocoWorld::scaleLight(const std::string& light_name, double factor) {
  auto id = lightId(light_name);
  if (!id.ok()) return Error{id.error()};
  if (!std::isfinite(factor) || factor < 0) {
    return Error{"light '" + light_name + "': scale factor must be finite and >= 0"};
  }
  const float f = static_cast<float>(factor);
  for (int k = 0; k < 3; ++k) {
    const int i = 3 * *id + k;
    model_->light_diffuse[i] = f * light_diffuse0_[i];
    model_->light_ambient[i] = f * light_ambient0_[i];
    model_->light_specular[i] = f * light_specular0_[i];
  }
  return Status::success();
}

Status MujocoWorld::scaleHeadlight(double factor) {
  if (!std::isfinite(factor) || factor < 0) {
    return Error{"headlight: scale factor must be finite and >= 0"};
  }
  const float f = static_cast<float>(factor);
  for (int k = 0; k < 3; ++k) {
    model_->vis.headlight.ambient[k] = f * headlight0_[k];
    model_->vis.headlight.diffuse[k] = f * headlight0_[3 + k];
    model_->vis.headlight.specular[k] = f * headlight0_[6 + k];
  }
  return Status::success();
}

Eigen::Vector3f MujocoWorld::lightDiffuse(const std::string& light_name) const {
  const int id = mj_name2id(model_, mjOBJ_LIGHT, light_name.c_str());
  if (id < 0) return Eigen::Vector3f::Zero();
  return Eigen::Vector3f(model_->light_diffuse[3 * id], model_->light_diffuse[3 * id + 1],
                         model_->light_diffuse[3 * id + 2]);
}

}  // namespace omnilivo
