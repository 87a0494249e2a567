// Scenario YAML: the `faults:` list (sim/scenario/scenario.h, ScenarioFault) and the `base:` key,
// which takes a whole scenario file and replaces its top-level keys by the ones given next to
// `base`.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/scenario/scenario_yaml_reader.h"

namespace omnilivo::scenario_yaml {
namespace {

struct FaultKind {
  const char* name;
  FaultType type;
  std::initializer_list<const char*> keys;
};

const FaultKind kFaultKinds[] = {
    {"camera_black", FaultType::kCameraBlack, {"type", "camera", "start_s", "duration_s"}},
    {"camera_saturated", FaultType::kCameraSaturated, {"type", "camera", "start_s", "duration_s"}},
    {"lidar_dropout", FaultType::kLidarDropout, {"type", "start_s", "duration_s"}},
    {"imu_drop", FaultType::kImuDrop, {"type", "fraction"}},
    {"imu_jitter", FaultType::kImuJitter, {"type", "std_ms"}},
    {"camera_time_offset", FaultType::kCameraTimeOffset, {"type", "camera", "offset_ms"}},
    {"corrupt_message", FaultType::kCorruptMessage, {"type", "topic", "at_s"}},
    {"camera_noise",
     FaultType::kCameraNoise,
     {"type", "camera", "start_s", "duration_s", "sigma_dn"}},
};

double required(const Reader& r, const YAML::Node& map, const std::string& path, const char* key,
                double lo, double hi) {
  if (!map[key].IsDefined()) r.fail(join(path, key), "is required", map);
  return r.readDouble(map, path, key, 0.0, lo, hi);
}

}  // namespace

std::vector<ScenarioFault> readFaults(const Reader& r, const YAML::Node& n, const std::string& path,
                                      int num_cameras) {
  if (!n.IsSequence()) r.fail(path, "expected a list of {type: ..., ...}", n);
  std::string known;
  for (const FaultKind& k : kFaultKinds) known += (known.empty() ? "" : ", ") + std::string(k.name);
  std::vector<ScenarioFault> faults;
  for (size_t i = 0; i < n.size(); ++i) {
    const YAML::Node f = n[i];
    const std::string fp = index(path, i);
    if (!f.IsMap()) r.fail(fp, "expected a mapping {type: ..., ...}", f);
    const std::string type = r.readString(f, fp, "type");
    const FaultKind* kind = nullptr;
    for (const FaultKind& k : kFaultKinds) {
      if (type == k.name) kind = &k;
    }
    if (kind == nullptr)
      r.fail(join(fp, "type"), "unknown fault type (one of: " + known + ")", f["type"]);
    r.checkKeys(f, fp, kind->keys);
    ScenarioFault fault;
    fault.type = kind->type;
    for (const char* key : kind->keys) {
      const std::string k = key;
      if (k == "camera") {
        if (!f["camera"].IsDefined()) r.fail(join(fp, "camera"), "is required", f);
        fault.camera = r.readInt(f, fp, "camera", 0, 0, 1000);
        if (fault.camera >= num_cameras) {
          r.fail(join(fp, "camera"),
                 "no such camera (the rig has " + std::to_string(num_cameras) + ")", f["camera"]);
        }
      } else if (k == "start_s") {
        fault.start_s = required(r, f, fp, "start_s", 0.0, 1e5);
      } else if (k == "duration_s") {
        fault.duration_s = required(r, f, fp, "duration_s", 1e-3, 1e5);
      } else if (k == "fraction") {
        fault.fraction = required(r, f, fp, "fraction", 0.0, 0.99);
      } else if (k == "std_ms") {
        fault.std_ms = required(r, f, fp, "std_ms", 1e-3, 100.0);
      } else if (k == "offset_ms") {
        fault.offset_ms = required(r, f, fp, "offset_ms", -1000.0, 1000.0);
        if (fault.offset_ms == 0.0) r.fail(join(fp, "offset_ms"), "must not be 0", f["offset_ms"]);
      } else if (k == "topic") {
        fault.topic = r.readString(f, fp, "topic");
        if (fault.topic.front() != '/') {
          r.fail(join(fp, "topic"), "expected a topic name starting with '/'", f["topic"]);
        }
      } else if (k == "at_s") {
        fault.at_s = required(r, f, fp, "at_s", 0.0, 1e5);
      } else if (k == "sigma_dn") {
        fault.sigma_dn = required(r, f, fp, "sigma_dn", 1e-3, 255.0);
      }
    }
    faults.push_back(fault);
  }
  return faults;
}

YAML::Node mergeBase(const Reader& r, const YAML::Node& root, const std::string& base_dir) {
  const std::string rel = r.readString(root, "", "base");
  std::filesystem::path base = rel;
  if (base.is_relative() && !base_dir.empty()) base = std::filesystem::path(base_dir) / base;
  const std::string base_path = base.lexically_normal().string();
  std::ifstream in(base_path);
  if (!in) r.fail("base", "cannot open the base scenario file " + base_path, root["base"]);
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node merged;
  try {
    merged = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    r.fail("base", base_path + ": YAML error: " + e.what(), root["base"]);
  }
  if (!merged.IsMap()) r.fail("base", base_path + ": expected a YAML mapping", root["base"]);
  if (merged["base"])
    r.fail("base", base_path + " has a base itself (one level only)", root["base"]);
  // The base's own scene path is relative to the base file (made absolute, so that it is not
  // resolved again against the directory of the file holding `base`).
  if (merged["scene"] && merged["scene"].IsScalar()) {
    const std::filesystem::path scene = merged["scene"].Scalar();
    if (scene.is_relative()) {
      std::error_code ec;
      const std::filesystem::path abs = std::filesystem::absolute(base.parent_path() / scene, ec);
      merged["scene"] = (ec ? base.parent_path() / scene : abs).lexically_normal().string();
    }
  }
  for (const auto& kv : root) {
    const std::string key = kv.first.as<std::string>();
    if (key != "base") merged[key] = kv.second;
  }
  return merged;
}

}  // namespace omnilivo::scenario_yaml
