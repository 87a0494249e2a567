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
using yaml_io::FormatDouble;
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
std::optional<std::pair<size_t, size_t>> FirstDuplicate(const std::vector<Occurrence>& items) {
  std::map<std::string, size_t> first;
  for (size_t i = 0; i < items.size(); ++i) {
    auto [it, inserted] = first.emplace(items[i].value, i);
    if (!inserted) return std::make_pair(i, it->second);
  }
  return std::nullopt;
}

// Reports a value check at the key the file actually used (e.g. "rostopic" for "topic").
void ReportCheck(const std::optional<CheckFailure>& f, YamlMap* m,
                 const std::map<std::string, std::string>& spelled) {
  if (!f) return;
  auto it = spelled.find(f->key);
  m->Fail(it == spelled.end() ? f->key : it->second, f->problem, f->value);
}

// Reads a 4x4 rigid transform stored under one of `spellings`; `inverted_key` (if it is the one
// used) holds the inverse of the transform we keep.
Eigen::Isometry3d ReadTransform(YamlMap* m, std::initializer_list<const char*> spellings,
                                const std::string& inverted_key, std::string* used_key) {
  *used_key = m->WhichKey(spellings, /*required=*/true);
  if (used_key->empty()) return Eigen::Isometry3d::Identity();
  const Eigen::Matrix4d M = m->Matrix4(*used_key);
  if (auto f = yaml_io::CheckRigidTransform(M, *used_key)) {
    m->Fail(f->key, f->problem, f->value);
    return Eigen::Isometry3d::Identity();
  }
  const Eigen::Isometry3d T = yaml_io::ToIsometry(M);
  return *used_key == inverted_key ? T.inverse(Eigen::Isometry) : T;
}

std::string ReadTopic(YamlMap* m, std::map<std::string, std::string>* spelled) {
  const std::string key = m->WhichKey({"topic", "rostopic"}, /*required=*/true);
  if (key.empty()) return "";
  (*spelled)["topic"] = key;
  return m->String(key);
}

CameraModelType ReadCameraModel(YamlMap* m) {
  const std::string key = m->WhichKey({"model", "camera_model"}, /*required=*/true);
  if (key == "model") {
    if (m->Has("distortion_model")) {
      m->Fail("distortion_model",
              "conflicts with 'model' (give model, or Kalibr's camera_model + "
              "distortion_model)");
    }
    const std::string name = m->String("model");
    for (const auto& e : kCameraModels) {
      if (name == e.name) return e.type;
    }
    m->Fail("model", "unknown camera model (expected pinhole-radtan or pinhole-equidistant)");
  } else if (key == "camera_model") {
    const std::string cam_model = m->String("camera_model");
    if (!cam_model.empty() && cam_model != "pinhole") {
      m->Fail("camera_model", "unknown Kalibr camera_model (only pinhole is supported)");
    }
    const std::string dist = m->String("distortion_model");
    for (const auto& e : kCameraModels) {
      if (dist == e.kalibr) return e.type;
    }
    m->Fail("distortion_model", "unknown Kalibr distortion_model (expected radtan or equidistant)");
  }
  return CameraModelType::kPinholeRadtan;
}

struct ParsedCamera {
  CameraCalib cam;
  Occurrence name, topic;
};

ParsedCamera ParseCamera(const YAML::Node& node, const std::string& path,
                         const std::string& default_name, const YAML::Mark& parent_mark,
                         YamlErrors* errors) {
  ParsedCamera out;
  CameraCalib& cam = out.cam;
  YamlMap m(node, path, errors, parent_mark);
  if (!m.valid()) return out;
  std::map<std::string, std::string> spelled;
  cam.name = default_name.empty() ? m.String("name") : m.StringOr("name", default_name);
  cam.topic = ReadTopic(&m, &spelled);
  cam.model = ReadCameraModel(&m);
  const std::vector<double> k = m.Doubles("intrinsics", 4);
  cam.fx = k[0], cam.fy = k[1], cam.cx = k[2], cam.cy = k[3];
  const std::vector<double> d = m.Doubles("distortion_coeffs", 4);
  std::copy(d.begin(), d.end(), cam.distortion.begin());
  const std::vector<int> res = m.Ints("resolution", 2);
  cam.width = res[0], cam.height = res[1];
  std::string t_key;
  cam.T_b_c = ReadTransform(&m, {"T_b_c", "T_cam_imu"}, "T_cam_imu", &t_key);
  spelled["T_b_c"] = t_key;
  if (m.Has("vignetting_beta")) {
    const std::vector<double> b = m.Doubles("vignetting_beta", 3);
    std::copy(b.begin(), b.end(), cam.vignetting_beta.begin());
  }
  cam.vignetting_norm = m.StringOr("vignetting_norm", cam.vignetting_norm);
  const std::string dt_key = m.WhichKey({"time_offset_s", "timeshift_cam_imu"}, false);
  if (!dt_key.empty()) {
    cam.time_offset_s = m.Double(dt_key);
    spelled["time_offset_s"] = dt_key;
  }
  m.RejectUnknownKeys({"cam_overlaps", "T_cn_cnm1"});
  if (!errors->failed()) ReportCheck(yaml_io::CheckCamera(cam), &m, spelled);
  out.name = {cam.name, m.Path("name"), m.Mark("name")};
  out.topic = {cam.topic, m.Path(spelled["topic"]), m.Mark(spelled["topic"])};
  return out;
}

std::vector<ParsedCamera> ParseCameras(YamlMap* top, YamlErrors* errors) {
  std::vector<ParsedCamera> cams;
  const YAML::Node node = top->Child("cameras");
  if (errors->failed()) return cams;
  if (!node.IsDefined()) {
    errors->Add(top->mark(), "cameras", "missing key (write cameras: [] for a rig without cameras)",
                "");
  } else if (node.IsSequence()) {
    for (size_t i = 0; i < node.size() && !errors->failed(); ++i) {
      cams.push_back(
          ParseCamera(node[i], "cameras[" + std::to_string(i) + "]", "", node.Mark(), errors));
    }
  } else if (node.IsMap()) {  // Kalibr camchain style: {cam0: {...}, cam1: {...}}
    for (const auto& kv : node) {
      if (errors->failed()) break;
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "?";
      cams.push_back(ParseCamera(kv.second, "cameras." + key, key, kv.first.Mark(), errors));
    }
  } else {
    errors->Add(node.Mark(), "cameras",
                "expected a sequence of cameras (or a mapping name -> camera)",
                yaml_io::NodeText(node));
  }
  return cams;
}

LidarCalib ParseLidar(YamlMap* top, YamlErrors* errors, Occurrence* topic) {
  LidarCalib lidar;
  YamlMap m(top->Child("lidar"), "lidar", errors, top->mark());
  if (!m.valid()) return lidar;
  std::map<std::string, std::string> spelled;
  const std::string type = m.String("type");
  bool known = false;
  for (const auto& e : kLidarTypes) {
    if (type == e.name) {
      lidar.type = e.type;
      known = true;
    }
  }
  if (!known) {
    m.Fail("type",
           "unknown LiDAR type (expected livox_custom, livox_pointcloud2, ouster, "
           "velodyne, hesai or generic)");
  }
  lidar.topic = ReadTopic(&m, &spelled);
  std::string t_key;
  lidar.T_b_l = ReadTransform(&m, {"T_b_l"}, "", &t_key);
  lidar.min_range_m = m.DoubleOr("min_range_m", lidar.min_range_m);
  lidar.max_range_m = m.DoubleOr("max_range_m", lidar.max_range_m);
  lidar.time_offset_s = m.DoubleOr("time_offset_s", lidar.time_offset_s);
  m.RejectUnknownKeys();
  if (!errors->failed()) ReportCheck(yaml_io::CheckLidar(lidar), &m, spelled);
  *topic = {lidar.topic, m.Path(spelled["topic"]), m.Mark(spelled["topic"])};
  return lidar;
}

ImuCalib ParseImu(YamlMap* top, YamlErrors* errors, Occurrence* topic) {
  ImuCalib imu;
  YamlMap m(top->Child("imu"), "imu", errors, top->mark());
  if (!m.valid()) return imu;
  std::map<std::string, std::string> spelled;
  imu.topic = ReadTopic(&m, &spelled);
  imu.rate_hz = m.Double("update_rate");
  imu.accelerometer_noise_density = m.Double("accelerometer_noise_density");
  imu.accelerometer_random_walk = m.Double("accelerometer_random_walk");
  imu.gyroscope_noise_density = m.Double("gyroscope_noise_density");
  imu.gyroscope_random_walk = m.Double("gyroscope_random_walk");
  const std::string unit_key = m.WhichKey({"accel_unit", "accel_scale"}, false);
  if (unit_key == "accel_scale") {
    imu.accel_scale = m.Double("accel_scale");
  } else if (unit_key == "accel_unit") {
    const std::string unit = m.String("accel_unit");
    if (unit == "m/s^2") {
      imu.accel_scale = 1.0;
    } else if (unit == "g") {
      imu.accel_scale = yaml_io::kStandardGravity;
    } else {
      m.Fail("accel_unit", "unknown unit (expected m/s^2 or g)");
    }
  }
  m.RejectUnknownKeys();
  if (!errors->failed()) ReportCheck(yaml_io::CheckImu(imu), &m, spelled);
  *topic = {imu.topic, m.Path(spelled["topic"]), m.Mark(spelled["topic"])};
  return imu;
}

void CheckDuplicates(const std::vector<Occurrence>& items, const std::string& what,
                     YamlErrors* errors) {
  if (errors->failed()) return;
  if (auto dup = FirstDuplicate(items)) {
    const Occurrence& a = items[dup->first];
    errors->Add(a.mark, a.path, "duplicate " + what + " (also " + items[dup->second].path + ")",
                "'" + a.value + "'");
  }
}

// Parses YAML text; a syntax error becomes "file:line:column: YAML syntax error: ..." in `error`.
YAML::Node LoadYaml(const std::string& text, const std::string& source, std::string* error) {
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

const char* CameraModelName(CameraModelType model) {
  for (const auto& e : kCameraModels) {
    if (e.type == model) return e.name;
  }
  return "unknown";
}

const char* LidarTypeName(LidarType type) {
  for (const auto& e : kLidarTypes) {
    if (e.type == type) return e.name;
  }
  return "unknown";
}

Result<RigCalib> ParseRigCalib(const std::string& yaml_text, const std::string& source_name) {
  try {
    std::string syntax_error;
    const YAML::Node root = LoadYaml(yaml_text, source_name, &syntax_error);
    if (!syntax_error.empty()) return Error{syntax_error};
    YamlErrors errors(source_name);
    YamlMap top(root, "", &errors);
    RigCalib rig;
    Occurrence lidar_topic, imu_topic;
    std::vector<ParsedCamera> cams = ParseCameras(&top, &errors);
    rig.lidar = ParseLidar(&top, &errors, &lidar_topic);
    rig.imu = ParseImu(&top, &errors, &imu_topic);
    std::vector<Occurrence> names, topics;
    for (ParsedCamera& c : cams) {
      names.push_back(c.name);
      topics.push_back(c.topic);
      rig.cameras.push_back(std::move(c.cam));
    }
    topics.push_back(lidar_topic);
    topics.push_back(imu_topic);
    CheckDuplicates(names, "camera name", &errors);
    CheckDuplicates(topics, "topic", &errors);
    if (errors.failed()) return Error{errors.message()};
    return rig;
  } catch (const std::exception& e) {  // yaml-cpp misuse or allocation failure: still no throw
    return Error{source_name + ": cannot read the rig calibration: " + e.what()};
  }
}

Result<RigCalib> LoadRigCalib(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the rig calibration file"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read error"};
  return ParseRigCalib(text.str(), path);
}

Status ValidateRigCalib(const RigCalib& rig) {
  auto message = [](const std::string& prefix, const CheckFailure& f) {
    return Error{prefix + f.key + ": " + f.problem + " (got " + f.value + ")"};
  };
  std::vector<Occurrence> names, topics;
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const std::string prefix = "cameras[" + std::to_string(i) + "].";
    if (auto f = yaml_io::CheckCamera(rig.cameras[i])) return message(prefix, *f);
    names.push_back({rig.cameras[i].name, prefix + "name", YAML::Mark::null_mark()});
    topics.push_back({rig.cameras[i].topic, prefix + "topic", YAML::Mark::null_mark()});
  }
  if (auto f = yaml_io::CheckLidar(rig.lidar)) return message("lidar.", *f);
  if (auto f = yaml_io::CheckImu(rig.imu)) return message("imu.", *f);
  topics.push_back({rig.lidar.topic, "lidar.topic", YAML::Mark::null_mark()});
  topics.push_back({rig.imu.topic, "imu.topic", YAML::Mark::null_mark()});
  for (const auto& [items, what] :
       {std::make_pair(&names, "camera name"), std::make_pair(&topics, "topic")}) {
    if (auto dup = FirstDuplicate(*items)) {
      const Occurrence& a = (*items)[dup->first];
      return Error{a.path + ": duplicate " + what + " (also " + (*items)[dup->second].path +
                   ") (got '" + a.value + "')"};
    }
  }
  return Status::Ok();
}

}  // namespace omnilivo
