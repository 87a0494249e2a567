#include "estimator/io/calibration_yaml.h"

#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "estimator/io/yaml_helpers.h"
#include "estimator/io/yaml_rig_checks.h"

namespace omnilivo {
namespace {

using yaml_io::CheckFailure;
using yaml_io::formatDouble;
using yaml_io::YamlErrors;
using yaml_io::YamlMap;

struct CameraModelEntry {
  CameraModelType type;
  const char* name;    // canonical
  const char* kalibr;  // Kalibr distortion_model with camera_model: pinhole
};
constexpr CameraModelEntry kCameraModels[] = {
    {CameraModelType::kPinholeRadtan, "pinhole-radtan", "radtan"},
    {CameraModelType::kPinholeEquidistant, "pinhole-equidistant", "equidistant"}};

struct LidarTypeEntry {
  LidarType type;
  const char* name;
};
constexpr LidarTypeEntry kLidarTypes[] = {{LidarType::kLivoxCustom, "livox_custom"},
                                          {LidarType::kLivoxPointCloud2, "livox_pointcloud2"},
                                          {LidarType::kOuster, "ouster"},
                                          {LidarType::kVelodyne, "velodyne"},
                                          {LidarType::kHesai, "hesai"},
                                          {LidarType::kGeneric, "generic"}};

// A sensor's name or topic with where it came from, for duplicate reports.
struct Occurrence {
  std::string value;
  std::string path;  // e.g. cameras[1].topic
  YAML::Mark mark;
};

// The first later occurrence whose value repeats an earlier one: "(index, earlier index)".
std::optional<std::pair<size_t, size_t>> firstDuplicate(const std::vector<Occurrence>& items) {
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < items.size(); ++i) {
    auto [it, inserted] = first.emplace(items[i].value, i);
    if (!inserted) return std::make_pair(i, it->second);
  }
  return std::nullopt;
}

// Reports a value check at the key the file actually used (e.g. "rostopic" for "topic").
void reportCheck(const std::optional<CheckFailure>& f, YamlMap* m,
                 const std::map<std::string, std::string>& spelled) {
  if (!f) return;
  auto it = spelled.find(f->key);
  m->fail(it == spelled.end() ? f->key : it->second, f->problem, f->value);
}

// Reads a 4x4 rigid transform stored under one of `spellings`; `inverted_key` (if it is the one
// used) holds the inverse of the transform we keep.
Eigen::Isometry3d readTransform(YamlMap* m, std::initializer_list<const char*> spellings,
                                const std::string& inverted_key, std::string* used_key) {
  *used_key = m->whichKey(spellings, /*required=*/true);
  if (used_key->empty()) return Eigen::Isometry3d::Identity();
  const Eigen::Matrix4d M = m->matrix4(*used_key);
  if (auto f = yaml_io::checkRigidTransform(M, *used_key)) {
    m->fail(f->key, f->problem, f->value);
    return Eigen::Isometry3d::Identity();
  }
  const Eigen::Isometry3d T = yaml_io::toIsometry(M);
  return *used_key == inverted_key ? T.inverse(Eigen::Isometry) : T;
}

std::string readTopic(YamlMap* m, std::map<std::string, std::string>* spelled) {
  const std::string key = m->whichKey({"topic", "rostopic"}, /*required=*/true);
  if (key.empty()) return "";
  (*spelled)["topic"] = key;
  return m->readString(key);
}

CameraModelType readCameraModel(YamlMap* m) {
  const std::string key = m->whichKey({"model", "camera_model"}, /*required=*/true);
  if (key == "model") {
    if (m->has("distortion_model")) {
      m->fail("distortion_model",
              "conflicts with 'model' (give model, or Kalibr's camera_model + "
              "distortion_model)");
    }
    const std::string name = m->readString("model");
    for (const auto& e : kCameraModels) {
      if (name == e.name) return e.type;
    }
    m->fail("model", "unknown camera model (expected pinhole-radtan or pinhole-equidistant)");
  } else if (key == "camera_model") {
    const std::string cam_model = m->readString("camera_model");
    if (!cam_model.empty() && cam_model != "pinhole") {
      m->fail("camera_model", "unknown Kalibr camera_model (only pinhole is supported)");
    }
    const std::string dist = m->readString("distortion_model");
    for (const auto& e : kCameraModels) {
      if (dist == e.kalibr) return e.type;
    }
    m->fail("distortion_model", "unknown Kalibr distortion_model (expected radtan or equidistant)");
  }
  return CameraModelType::kPinholeRadtan;
}

struct ParsedCamera {
  CameraCalib cam;
  Occurrence name, topic;
};

ParsedCamera parseCamera(const YAML::Node& node, const std::string& path,
                         const std::string& default_name, const YAML::Mark& parent_mark,
                         YamlErrors* errors) {
  ParsedCamera out;
  CameraCalib& cam = out.cam;
  YamlMap m(node, path, errors, parent_mark);
  if (!m.valid()) return out;
  std::map<std::string, std::string> spelled;
  cam.name = default_name.empty() ? m.readString("name") : m.stringOr("name", default_name);
  cam.topic = readTopic(&m, &spelled);
  cam.model = readCameraModel(&m);
  const std::vector<double> k = m.doubles("intrinsics", 4);
  cam.fx = k[0], cam.fy = k[1], cam.cx = k[2], cam.cy = k[3];
  const std::vector<double> d = m.doubles("distortion_coeffs", 4);
  std::copy(d.begin(), d.end(), cam.distortion.begin());
  const std::vector<int> res = m.ints("resolution", 2);
  cam.width = res[0], cam.height = res[1];
  std::string t_key;
  cam.T_b_c = readTransform(&m, {"T_b_c", "T_cam_imu"}, "T_cam_imu", &t_key);
  spelled["T_b_c"] = t_key;
  if (m.has("vignetting_beta")) {
    const std::vector<double> b = m.doubles("vignetting_beta", 3);
    std::copy(b.begin(), b.end(), cam.vignetting_beta.begin());
  }
  cam.vignetting_norm = m.stringOr("vignetting_norm", cam.vignetting_norm);
  const std::string dt_key = m.whichKey({"time_offset_s", "timeshift_cam_imu"}, false);
  if (!dt_key.empty()) {
    cam.time_offset_s = m.readDouble(dt_key);
    spelled["time_offset_s"] = dt_key;
  }
  m.rejectUnknownKeys({"cam_overlaps", "T_cn_cnm1"});
  if (!errors->failed()) reportCheck(yaml_io::checkCamera(cam), &m, spelled);
  out.name = {cam.name, m.path("name"), m.mark("name")};
  out.topic = {cam.topic, m.path(spelled["topic"]), m.mark(spelled["topic"])};
  return out;
}

std::vector<ParsedCamera> parseCameras(YamlMap* top, YamlErrors* errors) {
  std::vector<ParsedCamera> cams;
  const YAML::Node node = top->child("cameras");
  if (errors->failed()) return cams;
  if (!node.IsDefined()) {
    errors->add(top->mark(), "cameras", "missing key (write cameras: [] for a rig without cameras)",
                "");
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size() && !errors->failed(); ++i) {
      cams.push_back(
          parseCamera(node[i], "cameras[" + std::to_string(i) + "]", "", node.Mark(), errors));
    }
  } else if (node.IsMap()) {  // Kalibr camchain style: {cam0: {...}, cam1: {...}}
    for (const auto& kv : node) {
      if (errors->failed()) break;
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      cams.push_back(parseCamera(kv.second, "cameras." + key, key, kv.first.Mark(), errors));
    }
  } else {
    errors->add(node.Mark(), "cameras",
                "expected a sequence of cameras (or a mapping name -> camera)",
                yaml_io::nodeText(node));
  }
  return cams;
}

LidarCalib parseLidar(YamlMap* top, YamlErrors* errors, Occurrence* topic) {
  LidarCalib lidar;
  YamlMap m(top->child("lidar"), "lidar", errors, top->mark());
  if (!m.valid()) return lidar;
  std::map<std::string, std::string> spelled;
  const std::string type = m.readString("type");
  bool known = false;
  for (const auto& e : kLidarTypes) {
    if (type == e.name) {
      lidar.type = e.type;
      known = true;
    }
  }
  if (!known) {
    m.fail("type",
           "unknown LiDAR type (expected livox_custom, livox_pointcloud2, ouster, "
           "velodyne, hesai or generic)");
  }
  lidar.topic = readTopic(&m, &spelled);
  std::string t_key;
  lidar.T_b_l = readTransform(&m, {"T_b_l"}, "", &t_key);
  lidar.min_range_m = m.doubleOr("min_range_m", lidar.min_range_m);
  lidar.max_range_m = m.doubleOr("max_range_m", lidar.max_range_m);
  lidar.time_offset_s = m.doubleOr("time_offset_s", lidar.time_offset_s);
  m.rejectUnknownKeys();
  if (!errors->failed()) reportCheck(yaml_io::checkLidar(lidar), &m, spelled);
  *topic = {lidar.topic, m.path(spelled["topic"]), m.mark(spelled["topic"])};
  return lidar;
}

ImuCalib parseImu(YamlMap* top, YamlErrors* errors, Occurrence* topic) {
  ImuCalib imu;
  YamlMap m(top->child("imu"), "imu", errors, top->mark());
  if (!m.valid()) return imu;
  std::map<std::string, std::string> spelled;
  imu.topic = readTopic(&m, &spelled);
  imu.rate_hz = m.readDouble("update_rate");
  imu.accelerometer_noise_density = m.readDouble("accelerometer_noise_density");
  imu.accelerometer_random_walk = m.readDouble("accelerometer_random_walk");
  imu.gyroscope_noise_density = m.readDouble("gyroscope_noise_density");
  imu.gyroscope_random_walk = m.readDouble("gyroscope_random_walk");
  const std::string unit_key = m.whichKey({"accel_unit", "accel_scale"}, false);
  if (unit_key == "accel_scale") {
    imu.accel_scale = m.readDouble("accel_scale");
  } else if (unit_key == "accel_unit") {
    const std::string unit = m.readString("accel_unit");
    if (unit == "m/s^2") {
      imu.accel_scale = 1.0;
    } else if (unit == "g") {
      imu.accel_scale = yaml_io::kStandardGravity;
    } else {
      m.fail("accel_unit", "unknown unit (expected m/s^2 or g)");
    }
  }
  m.rejectUnknownKeys();
  if (!errors->failed()) reportCheck(yaml_io::checkImu(imu), &m, spelled);
  *topic = {imu.topic, m.path(spelled["topic"]), m.mark(spelled["topic"])};
  return imu;
}

void checkDuplicates(const std::vector<Occurrence>& items, const std::string& what,
                     YamlErrors* errors) {
  if (errors->failed()) return;
  if (auto dup = firstDuplicate(items)) {
    const Occurrence& a = items[dup->first];
    errors->add(a.mark, a.path, "duplicate " + what + " (also " + items[dup->second].path + ")",
                "'" + a.value + "'");
  }
}

// Parses YAML text; a syntax error becomes "file:line:column: YAML syntax error: ..." in `error`.
YAML::Node loadYaml(const std::string& text, const std::string& source, std::string* error) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::string where = source;
    if (!e.mark.is_null()) {
      where += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
    }
    *error = where + ": YAML syntax error: " + e.msg;
    return YAML::Node();
  }
}

}  // namespace

const char* cameraModelName(CameraModelType model) {
  for (const auto& e : kCameraModels) {
    if (e.type == model) return e.name;
  }
  return "unknown";
}

const char* lidarTypeName(LidarType type) {
  for (const auto& e : kLidarTypes) {
    if (e.type == type) return e.name;
  }
  return "unknown";
}

Result<RigCalib> parseRigCalib(const std::string& yaml_text, const std::string& source_name) {
  try {
    std::string syntax_error;
    const YAML::Node root = loadYaml(yaml_text, source_name, &syntax_error);
    if (!syntax_error.empty()) return Error{syntax_error};
    YamlErrors errors(source_name);
    YamlMap top(root, "", &errors);
    RigCalib rig;
    Occurrence lidar_topic, imu_topic;
    std::vector<ParsedCamera> cams = parseCameras(&top, &errors);
    rig.lidar = parseLidar(&top, &errors, &lidar_topic);
    rig.imu = parseImu(&top, &errors, &imu_topic);
    std::vector<Occurrence> names, topics;
    for (ParsedCamera& c : cams) {
      names.push_back(c.name);
      topics.push_back(c.topic);
      rig.cameras.push_back(std::move(c.cam));
    }
    topics.push_back(lidar_topic);
    topics.push_back(imu_topic);
    checkDuplicates(names, "camera name", &errors);
    checkDuplicates(topics, "topic", &errors);
    if (errors.failed()) return Error{errors.message()};
    return rig;
  } catch (const std::exception& e) {  // yaml-cpp misuse or allocation failure: still no throw
    return Error{source_name + ": cannot read the rig calibration: " + e.what()};
  }
}

Result<RigCalib> loadRigCalib(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the rig calibration file"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read error"};
  return parseRigCalib(text.str(), path);
}

Status validateRigCalib(const RigCalib& rig) {
  auto message = [](const std::string& prefix, const CheckFailure& f) {
    return Error{prefix + f.key + ": " + f.problem + " (got " + f.value + ")"};
  };
  std::vector<Occurrence> names, topics;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string prefix = "cameras[" + std::to_string(i) + "].";
    if (auto f = yaml_io::checkCamera(rig.cameras[i])) return message(prefix, *f);
    names.push_back({rig.cameras[i].name, prefix + "name", YAML::Mark::null_mark()});
    topics.push_back({rig.cameras[i].topic, prefix + "topic", YAML::Mark::null_mark()});
  }
  if (auto f = yaml_io::checkLidar(rig.lidar)) return message("lidar.", *f);
  if (auto f = yaml_io::checkImu(rig.imu)) return message("imu.", *f);
  topics.push_back({rig.lidar.topic, "lidar.topic", YAML::Mark::null_mark()});
  topics.push_back({rig.imu.topic, "imu.topic", YAML::Mark::null_mark()});
  for (const auto& [items, what] :
       {std::make_pair(&names, "camera name"), std::make_pair(&topics, "topic")}) {
    if (auto dup = firstDuplicate(*items)) {
      const Occurrence& a = (*items)[dup->first];
      return Error{a.path + ": duplicate " + what + " (also " + (*items)[dup->second].path +
                   ") (got '" + a.value + "')"};
    }
  }
  return Status::success();
}

}  // namespace omnilivo
