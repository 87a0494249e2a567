// EstimatorConfig -> preset YAML with every key of estimator_config_keys.h.

#include <cmath>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/io/estimator_config_keys.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/io/yaml_helpers.h"

namespace omnilivo {
namespace {

using config_keys::Range;

/// Writes the keys it is shown, one line each, indented by the nesting depth.
class ConfigWriter {
 public:
  ConfigWriter(std::string* out, int indent) : out_(out), indent_(indent) {}

  ConfigWriter child(const std::string& key) {
    line(key + ":");
    return ConfigWriter(out_, indent_ + 2);
  }
  void real(const std::string& key, const double* v, const Range&) {
    line(key + ": " + yaml_io::formatDouble(*v));
  }
  void integer(const std::string& key, const int* v, const Range&) {
    line(key + ": " + std::to_string(*v));
  }
  void boolean(const std::string& key, const bool* v) {
    line(key + ": " + (*v ? "true" : "false"));
  }
  template <typename E>
  void choice(const std::string& key, const E* v,
              const std::vector<std::pair<const char*, E>>& names) {
    for (const auto& [name, value] : names) {
      if (value == *v) return line(key + ": " + name);
    }
    line(key + ": " + std::to_string(static_cast<int>(*v)));  // no name: the reader refuses it
  }
  void duration(const std::string& key, const int64_t* v, const Range&, double ns_per_unit) {
    line(key + ": " + yaml_io::formatDouble(static_cast<double>(*v) / ns_per_unit));
  }
  /// The degree value the reader turns back into exactly *rad (deg * kDegToRad == *rad).
  void degrees(const std::string& key, const double* rad, const Range&) {
    const double guess = *rad / kDegToRad;
    double deg = guess, up = guess, down = guess;
    for (int i = 0; i < 4 && deg * kDegToRad != *rad; ++i) {
      up = std::nextafter(up, config_keys::kInf);
      down = std::nextafter(down, -config_keys::kInf);
      if (up * kDegToRad == *rad) deg = up;
      if (down * kDegToRad == *rad) deg = down;
    }
    line(key + ": " + yaml_io::formatDouble(deg));
  }
  void cameraList(const std::string& key, const std::vector<int>* ids,
                  const std::vector<std::string>* names) {
    if (ids->empty() && names->empty()) return;  // all cameras: the key left out
    std::string list;
    for (int id : *ids) list += (list.empty() ? "" : ", ") + std::to_string(id);
    for (const std::string& n : *names) list += (list.empty() ? "" : ", ") + quoted(n);
    line(key + ": [" + list + "]");
  }
  bool checking() const { return false; }
  bool has(const std::string&) const { return false; }
  void fail(const std::string&, const std::string&) {}

 private:
  static std::string quoted(const std::string& s) {
    for (char ch : s) {
      const bool plain = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                         (ch >= '0' && ch <= '9') || ch == '_' || ch == '-' || ch == '.';
      if (!plain) {
        std::string q = "'";
        for (char c : s) q += c == '\'' ? std::string("''") : std::string(1, c);
        return q + "'";
      }
    }
    return s;
  }
  void line(const std::string& text) { *out_ += std::string(indent_, ' ') + text + "\n"; }

  std::string* out_;
  int indent_;
};

}  // namespace

std::string estimatorConfigToYaml(const EstimatorConfig& config) {
  std::string out =
      "# The estimator configuration as resolved for a run: every key the preset reader knows.\n"
      "# `omnilivo run --config` with this file repeats the run.\n";
  EstimatorConfig c = config;  // the visit functions take a mutable config
  ConfigWriter top(&out, 0);
  config_keys::visitConfig(top, &c);
  return out;
}

Status writeEstimatorConfig(const std::string& path, const EstimatorConfig& config) {
  const std::string text = estimatorConfigToYaml(config);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return Error{path + ": cannot write the estimator config"};
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) return Error{path + ": write error"};
  return Status::success();
}

}  // namespace omnilivo
