#include "estimator/io/estimator_config_yaml.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/io/estimator_config_keys.h"
#include "estimator/io/yaml_helpers.h"
#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {
namespace {

using yaml_io::YamlErrors;
using yaml_io::YamlMap;

using config_keys::Range;

std::string rangeText(const Range& r) {
  auto num = [](double v) {
    return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : yaml_io::formatDouble(v);
  };
  return std::string(r.lo_open ? "(" : "[") + num(r.lo) + ", " + num(r.hi) +
         (r.hi_open ? ")" : "]");
}

/// One optional mapping of the preset; every read keeps the default when the key is absent.
class Section {
 public:
  Section(YamlMap* parent, const std::string& key, YamlErrors* errors)
      : map_(nodeOrEmpty(parent, key), parent->path(key), errors, parent->mark(key)),
        errors_(errors) {}
  /// A nested section.
  Section(Section* parent, const std::string& key, YamlErrors* errors)
      : Section(&parent->map_, key, errors) {}
  /// The document's top level.
  Section(const YAML::Node& root, YamlErrors* errors) : map_(root, "", errors), errors_(errors) {}

  /// A section left out, or given with no value ("lidar:"), is an empty mapping.
  static YAML::Node nodeOrEmpty(YamlMap* parent, const std::string& key) {
    const YAML::Node n = parent->child(key);
    if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return n;
  }

  // Every key of the section has been read once the reader goes out of scope.
  ~Section() { map_.rejectUnknownKeys(); }

  void real(const std::string& key, double* v, const Range& range) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const double d = map_.readDouble(key);
    if (errors_->failed()) return;
    if (!range.contains(d)) return map_.fail(key, "must be in " + rangeText(range));
    *v = d;
  }
  void integer(const std::string& key, int* v, const Range& range) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const int i = map_.readInt(key);
    if (errors_->failed()) return;
    if (!range.contains(i)) return map_.fail(key, "must be an integer in " + rangeText(range));
    *v = i;
  }
  /// A duration given in milliseconds (or seconds with scale 1e9), stored in nanoseconds.
  void duration(const std::string& key, int64_t* v, const Range& range, double ns_per_unit) {
    double d = static_cast<double>(*v) / ns_per_unit;
    const bool has = map_.has(key);
    real(key, &d, range);
    if (!has || errors_->failed()) return;
    if (std::abs(d * ns_per_unit) > 9e18) return map_.fail(key, "is too large");
    *v = static_cast<int64_t>(std::llround(d * ns_per_unit));
  }
  void boolean(const std::string& key, bool* v) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const YAML::Node n = map_.child(key);
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (text == "true" || text == "True" || text == "TRUE") {
      *v = true;
    } else if (text == "false" || text == "False" || text == "FALSE") {
      *v = false;
    } else {
      map_.fail(key, "expected true or false");
    }
  }
  /// One of `names` (matched to `values` by position).
  template <typename E>
  void choice(const std::string& key, E* v, const std::vector<std::pair<const char*, E>>& names) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const std::string s = map_.readString(key);
    if (errors_->failed()) return;
    std::string allowed;
    for (const auto& [name, value] : names) {
      if (s == name) {
        *v = value;
        return;
      }
      allowed += (allowed.empty() ? "" : " | ") + std::string(name);
    }
    map_.fail(key, "expected one of " + allowed);
  }
  /// A list of camera indices (integers) and/or names (strings), e.g. [0, 2] or [cam_front].
  void cameraList(const std::string& key, std::vector<int>* ids, std::vector<std::string>* names) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const YAML::Node n = map_.child(key);
    if (!n.IsSequence()) return map_.fail(key, "expected a list of camera indices or names");
    std::vector<int> out_ids;
    std::vector<std::string> out_names;
    for (const YAML::Node& item : n) {
      const std::string text = item.IsScalar() ? item.Scalar() : "";
      if (text.empty()) return map_.fail(key, "expected camera indices or names");
      char* end = nullptr;
      const long v = std::strtol(text.c_str(), &end, 10);
      if (end != nullptr && *end == '\0') {
        if (v < 0 || v > 64) return map_.fail(key, "camera index out of range", text);
        out_ids.push_back(static_cast<int>(v));
      } else {
        out_names.push_back(text);
      }
    }
    if (out_ids.empty() && out_names.empty()) {
      return map_.fail(key, "must name at least one camera");
    }
    *ids = out_ids;
    *names = out_names;
  }
  /// An angle given in degrees, stored in radians.
  void degrees(const std::string& key, double* rad, const Range& range_deg) {
    double deg = *rad / kDegToRad;
    const bool has = map_.has(key);
    real(key, &deg, range_deg);
    if (has && !errors_->failed()) *rad = deg * kDegToRad;
  }
  Section child(const std::string& key) { return Section(this, key, errors_); }
  /// Whether cross-field checks apply: reading, and no error so far.
  bool checking() const { return !errors_->failed(); }
  /// Reports a cross-field problem at `key`.
  void fail(const std::string& key, const std::string& problem) { map_.fail(key, problem); }
  bool has(const std::string& key) const { return map_.has(key); }

 private:
  YamlMap map_;
  YamlErrors* errors_;
};

}  // namespace

Result<EstimatorConfig> parseEstimatorConfig(const std::string& yaml_text,
                                             const std::string& source_name,
                                             const EstimatorConfig& base) {
  try {
    YAML::Node root;
    try {
      root = YAML::Load(yaml_text);
    } catch (const YAML::ParserException& e) {
      std::string where = source_name;
      if (!e.mark.is_null()) {
        where += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
      }
      return Error{where + ": YAML syntax error: " + e.msg};
    }
    if (root.IsNull()) return base;  // empty file (or only comments): the defaults
    YamlErrors errors(source_name);
    EstimatorConfig c = base;
    {
      Section top(root, &errors);
      config_keys::visitConfig(top, &c);
    }
    if (errors.failed()) return Error{errors.message()};
    return c;
  } catch (const std::exception& e) {  // yaml-cpp misuse or allocation failure: still no throw
    return Error{source_name + ": cannot read the estimator config: " + e.what()};
  }
}

Result<EstimatorConfig> loadEstimatorConfig(const std::string& path, const EstimatorConfig& base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the estimator config file"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read error"};
  return parseEstimatorConfig(text.str(), path, base);
}

}  // namespace omnilivo
