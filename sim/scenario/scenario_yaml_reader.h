#pragma once
// Internal to the scenario YAML loader (scenario_yaml*.cpp): typed, range-checked access to
// yaml-cpp nodes whose failures name the file, the key path and the value. A failure is thrown
// as LoadError and turned into a Result by parseScenarioYaml; nothing here escapes the loader.

#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/math_constants.h"
#include "sim/scenario/scenario.h"

namespace omnilivo::scenario_yaml {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
using ::omnilivo::kPi;  // estimator/core/math_constants.h

struct LoadError {
  std::string message;
};

inline std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

inline std::string index(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// Typed, range-checked access to YAML nodes; every failure names file, key path and value.
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& what,
                         const YAML::Node& node = YAML::Node()) const {
    std::ostringstream os;
    os << source_;
    if (node.IsDefined() && node.Mark().line >= 0) os << ":" << node.Mark().line + 1;
    os << ": key '" << path << "': " << what;
    if (node.IsDefined() && node.IsScalar()) os << " (got '" << node.Scalar() << "')";
    throw LoadError{os.str()};
  }

  void checkKeys(const YAML::Node& map, const std::string& path,
                 std::initializer_list<const char*> allowed) const {
    if (!map.IsMap()) fail(path.empty() ? "<root>" : path, "expected a mapping", map);
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      bool ok = false;
      for (const char* a : allowed) ok = ok || key == a;
      if (!ok) fail(join(path, key), "unknown key", kv.first);
    }
  }

  double number(const YAML::Node& n, const std::string& path, double lo, double hi) const {
    if (!n.IsScalar()) fail(path, "expected a number", n);
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(path, "expected a number", n);
    }
    if (!std::isfinite(v)) fail(path, "must be finite", n);
    if (v < lo || v > hi) {
      std::ostringstream os;
      os << "must be in [" << lo << ", " << hi << "]";
      fail(path, os.str(), n);
    }
    return v;
  }

  double readDouble(const YAML::Node& map, const std::string& path, const char* key, double def,
                    double lo = -kInf, double hi = kInf) const {
    const YAML::Node n = map[key];
    return n.IsDefined() ? number(n, join(path, key), lo, hi) : def;
  }

  int readInt(const YAML::Node& map, const std::string& path, const char* key, int def, int lo,
              int hi) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) return def;
    const double v = number(n, join(path, key), lo, hi);
    if (v != std::floor(v)) fail(join(path, key), "expected an integer", n);
    return static_cast<int>(v);
  }

  bool readBool(const YAML::Node& map, const std::string& path, const char* key, bool def) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) return def;
    try {
      if (n.IsScalar()) return n.as<bool>();
    } catch (const YAML::Exception&) {
    }
    fail(join(path, key), "expected true or false", n);
  }

  std::string readString(const YAML::Node& map, const std::string& path, const char* key,
                         const std::optional<std::string>& def = std::nullopt) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) {
      if (def) return *def;
      fail(join(path, key), "is required", map);
    }
    if (!n.IsScalar() || n.Scalar().empty()) fail(join(path, key), "expected a string", n);
    return n.Scalar();
  }

  std::vector<double> numbers(const YAML::Node& n, const std::string& path, size_t count,
                              double lo = -kInf, double hi = kInf) const {
    if (!n.IsSequence() || n.size() != count) {
      fail(path, "expected a list of " + std::to_string(count) + " numbers", n);
    }
    std::vector<double> out;
    for (size_t i = 0; i < count; ++i) out.push_back(number(n[i], index(path, i), lo, hi));
    return out;
  }

  Eigen::Vector3d vec3(const YAML::Node& map, const std::string& path, const char* key,
                       const Eigen::Vector3d& def) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) return def;
    const std::vector<double> v = numbers(n, join(path, key), 3);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  }

 private:
  std::string source_;
};

Eigen::Isometry3d readPose(const Reader& r, const YAML::Node& n, const std::string& path);

/// {keys: [[t, v], ...], period_s, step}; `allowed` lists every key the caller's map may hold.
Schedule readSchedule(const Reader& r, const YAML::Node& n, const std::string& path,
                      bool default_step, double min_value,
                      std::initializer_list<const char*> allowed);

ScenarioRig readRig(const Reader& r, const YAML::Node& n, const std::string& path);
/// The `faults` list; camera indices must be < num_cameras (scenario_yaml_faults.cpp).
std::vector<ScenarioFault> readFaults(const Reader& r, const YAML::Node& n, const std::string& path,
                                      int num_cameras);
/// `root` with its `base: FILE` replaced by that file's keys (those of root win; the base's
/// relative scene resolved against the base's directory). One level: a base has no base.
YAML::Node mergeBase(const Reader& r, const YAML::Node& root, const std::string& base_dir);
ScenarioLidar readLidar(const Reader& r, const YAML::Node& n, const std::string& path);

}  // namespace omnilivo::scenario_yaml
