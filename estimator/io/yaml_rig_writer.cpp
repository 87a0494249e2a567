// RigCalib -> YAML in the canonical schema of calibration_yaml.h (rigCalibToYaml, writeRigCalib).
// Doubles are written in shortest round-trip form, so loadRigCalib reads back the same bits.

#include <fstream>

#include <yaml-cpp/yaml.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/yaml_helpers.h"
#include "estimator/io/yaml_rig_checks.h"

namespace omnilivo {
namespace {

using yaml_io::formatDouble;

void emitDoubles(YAML::Emitter* out, const double* v, int n) {
  *out << YAML::Flow << YAML::BeginSeq;
  for (int i = 0; i < n; ++i) *out << formatDouble(v[i]);
  *out << YAML::EndSeq;
}

void emitTransform(YAML::Emitter* out, const char* key, const Eigen::Isometry3d& T) {
  *out << YAML::Key << key << YAML::Value << YAML::BeginSeq;
  for (int r = 0; r < 4; ++r) {
    const Eigen::Vector4d row = T.matrix().row(r).transpose();
    emitDoubles(out, row.data(), 4);
  }
  *out << YAML::EndSeq;
}

void emitNumber(YAML::Emitter* out, const char* key, double v) {
  *out << YAML::Key << key << YAML::Value << formatDouble(v);
}

void emitCamera(YAML::Emitter* out, const CameraCalib& cam) {
  *out << YAML::BeginMap;
  *out << YAML::Key << "name" << YAML::Value << cam.name;
  *out << YAML::Key << "topic" << YAML::Value << cam.topic;
  *out << YAML::Key << "model" << YAML::Value << cameraModelName(cam.model);
  const double k[4] = {cam.fx, cam.fy, cam.cx, cam.cy};
  *out << YAML::Key << "intrinsics" << YAML::Value;
  emitDoubles(out, k, 4);
  *out << YAML::Key << "distortion_coeffs" << YAML::Value;
  emitDoubles(out, cam.distortion.data(), 4);
  *out << YAML::Key << "resolution" << YAML::Value << YAML::Flow << YAML::BeginSeq << cam.width
       << cam.height << YAML::EndSeq;
  emitTransform(out, "T_b_c", cam.T_b_c);
  *out << YAML::Key << "vignetting_beta" << YAML::Value;
  emitDoubles(out, cam.vignetting_beta.data(), 3);
  *out << YAML::Key << "vignetting_norm" << YAML::Value << cam.vignetting_norm;
  emitNumber(out, "time_offset_s", cam.time_offset_s);
  *out << YAML::EndMap;
}

}  // namespace

std::string rigCalibToYaml(const RigCalib& rig) {
  YAML::Emitter out;
  out.SetIndent(2);
  out << YAML::Comment("Omni-LIVO rig calibration; schema in estimator/io/calibration_yaml.h")
      << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "cameras" << YAML::Value;
  if (rig.cameras.empty()) {
    out << YAML::Flow << YAML::BeginSeq << YAML::EndSeq;
  } else {
    out << YAML::BeginSeq;
    for (const CameraCalib& cam : rig.cameras) emitCamera(&out, cam);
    out << YAML::EndSeq;
  }

  const LidarCalib& lidar = rig.lidar;
  out << YAML::Key << "lidar" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "type" << YAML::Value << lidarTypeName(lidar.type);
  out << YAML::Key << "topic" << YAML::Value << lidar.topic;
  emitTransform(&out, "T_b_l", lidar.T_b_l);
  emitNumber(&out, "min_range_m", lidar.min_range_m);
  emitNumber(&out, "max_range_m", lidar.max_range_m);
  emitNumber(&out, "time_offset_s", lidar.time_offset_s);
  out << YAML::EndMap;

  const ImuCalib& imu = rig.imu;
  out << YAML::Key << "imu" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "topic" << YAML::Value << imu.topic;
  emitNumber(&out, "update_rate", imu.rate_hz);
  emitNumber(&out, "accelerometer_noise_density", imu.accelerometer_noise_density);
  emitNumber(&out, "accelerometer_random_walk", imu.accelerometer_random_walk);
  emitNumber(&out, "gyroscope_noise_density", imu.gyroscope_noise_density);
  emitNumber(&out, "gyroscope_random_walk", imu.gyroscope_random_walk);
  if (imu.accel_scale == 1.0) {
    out << YAML::Key << "accel_unit" << YAML::Value << "m/s^2";
  } else if (imu.accel_scale == yaml_io::kStandardGravity) {
    out << YAML::Key << "accel_unit" << YAML::Value << "g";
  } else {
    emitNumber(&out, "accel_scale", imu.accel_scale);
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Status writeRigCalib(const RigCalib& rig, const std::string& path) {
  if (Status valid = validateRigCalib(rig); !valid.ok()) {
    return Error{path + ": refusing to write an invalid rig calibration: " + valid.error()};
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path + ": cannot open for writing"};
  out << rigCalibToYaml(rig);
  out.flush();
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

}  // namespace omnilivo
