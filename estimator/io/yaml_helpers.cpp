#include "estimator/io/yaml_helpers.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <system_error>

namespace omnilivo {
namespace yaml_io {
namespace {

constexpr size_t kMaxValueText = 160;

YAML::Mark markOf(const YAML::Node& node) {
  return node.IsDefined() ? node.Mark() : YAML::Mark::null_mark();
}

std::string kindOf(const YAML::Node& node) {
  if (!node.IsDefined()) return "nothing";
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      return "a scalar";
    case YAML::NodeType::Sequence:
      return "a sequence";
    case YAML::NodeType::Map:
      return "a mapping";
    default:
      return "an undefined node";
  }
}

std::string trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

std::string quoted(const std::string& s) { return "'" + s + "'"; }

}  // namespace

std::string formatDouble(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

std::string formatDoubles(const double* v, int n) {
  std::string s = "[";
  for (int i = 0; i < n; ++i) s += (i ? ", " : "") + formatDouble(v[i]);
  return s + "]";
}

std::string nodeText(const YAML::Node& node) {
  if (!node.IsDefined()) return "";
  std::string text;
  try {
    if (node.IsScalar()) {
      text = node.Scalar();
    } else if (node.IsNull()) {
      text = "null";
    } else {
      YAML::Emitter out;
      out.SetSeqFormat(YAML::Flow);
      out.SetMapFormat(YAML::Flow);
      out << node;
      text = out.c_str();
    }
  } catch (const std::exception&) {
    text = "<unprintable>";
  }
  if (text.size() > kMaxValueText) text = text.substr(0, kMaxValueText) + "...";
  return text;
}

bool parseDouble(const std::string& raw, double* value, bool* finite) {
  std::string text = trim(raw);
  *finite = true;
  // YAML 1.2 core schema spellings of the special values.
  static const char* kSpecial[] = {".nan",  ".NaN",  ".NAN",  ".inf",  ".Inf",  ".INF",
                                   "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF"};
  for (const char* s : kSpecial) {
    if (text != s) continue;
    const double inf = std::numeric_limits<double>::infinity();
    *value = text[1] == 'n' || text[1] == 'N' ? std::numeric_limits<double>::quiet_NaN()
                                              : (text[0] == '-' ? -inf : inf);
    *finite = false;
    return true;
  }
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  if (text.empty() || text[0] == '+') return false;
  const char* begin = text.data();
  const char* end = begin + text.size();
  auto res = std::from_chars(begin, end, *value);
  if (res.ec == std::errc::result_out_of_range) {
    // from_chars leaves the value unset: an overflow is an infinity, an underflow is not finite
    // either in spirit ("1e-999" is a typo); report both as non-finite numbers.
    *finite = false;
    *value = std::numeric_limits<double>::infinity();
    return res.ptr == end;
  }
  if (res.ec != std::errc() || res.ptr != end) return false;
  *finite = std::isfinite(*value);
  return true;
}

bool parseInt(const std::string& raw, long long* value) {
  std::string text = trim(raw);
  if (!text.empty() && text[0] == '+') text.erase(0, 1);
  if (text.empty()) return false;
  auto res = std::from_chars(text.data(), text.data() + text.size(), *value);
  return res.ec == std::errc() && res.ptr == text.data() + text.size();
}

void YamlErrors::add(const YAML::Mark& mark, const std::string& path, const std::string& problem,
                     const std::string& value) {
  if (failed()) return;
  message_ = file_;
  if (!mark.is_null()) message_ += ":" + std::to_string(mark.line + 1);
  message_ += ": " + (path.empty() ? std::string("<top level>") : path) + ": " + problem;
  if (!value.empty()) message_ += " (got " + value + ")";
}

YamlMap::YamlMap(const YAML::Node& node, std::string path, YamlErrors* errors,
                 const YAML::Mark& parent_mark)
    : node_(node), path_(std::move(path)), errors_(errors) {
  mark_ = node.IsDefined() ? node.Mark() : parent_mark;
  if (errors_->failed()) return;
  if (!node.IsDefined()) {
    errors_->add(mark_, path_, "missing key", "");
  } else if (!node.IsMap()) {
    errors_->add(mark_, path_, "expected a mapping of keys, got " + kindOf(node), nodeText(node));
  } else {
    valid_ = true;
  }
}

bool YamlMap::has(const std::string& key) const {
  return valid_ && static_cast<const YAML::Node&>(node_)[key].IsDefined();
}

std::string YamlMap::path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

YAML::Mark YamlMap::mark(const std::string& key) const {
  if (!valid_) return mark_;
  YAML::Node child = static_cast<const YAML::Node&>(node_)[key];
  return child.IsDefined() ? child.Mark() : mark_;
}

YAML::Node YamlMap::child(const std::string& key) {
  read_keys_.insert(key);
  if (!valid_) return YAML::Node(YAML::NodeType::Undefined);
  return static_cast<const YAML::Node&>(node_)[key];
}

YAML::Node YamlMap::required(const std::string& key) {
  if (failed()) return YAML::Node(YAML::NodeType::Undefined);
  YAML::Node node = child(key);
  if (!node.IsDefined()) errors_->add(mark_, path(key), "missing key", "");
  return node;
}

std::string YamlMap::whichKey(std::initializer_list<const char*> spellings, bool required) {
  std::string found;
  for (const char* s : spellings) {
    read_keys_.insert(s);
    if (!has(s)) continue;
    if (!found.empty() && !failed()) {
      errors_->add(mark(s), path(s), "conflicts with '" + found + "' (give only one of them)",
                   nodeText(child(s)));
      return "";
    }
    found = s;
  }
  if (found.empty() && required && !failed()) {
    std::string names;
    for (const char* s : spellings) names += (names.empty() ? "" : " or ") + std::string(s);
    errors_->add(mark_, path(*spellings.begin()), "missing key (expected " + names + ")", "");
  }
  return found;
}

std::string YamlMap::readString(const std::string& key) {
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return "";
  if (!n.IsScalar()) {
    errors_->add(markOf(n), path(key), "expected a string, got " + kindOf(n), nodeText(n));
    return "";
  }
  if (trim(n.Scalar()).empty()) {
    errors_->add(markOf(n), path(key), "must not be empty", "''");
    return "";
  }
  return n.Scalar();
}

std::string YamlMap::stringOr(const std::string& key, const std::string& fallback) {
  read_keys_.insert(key);
  return has(key) ? readString(key) : fallback;
}

double YamlMap::numberAt(const YAML::Node& n, const std::string& path) {
  if (failed()) return 0.0;
  if (!n.IsScalar()) {
    errors_->add(markOf(n), path, "expected a number, got " + kindOf(n), nodeText(n));
    return 0.0;
  }
  double v = 0.0;
  bool finite = true;
  if (!parseDouble(n.Scalar(), &v, &finite)) {
    errors_->add(markOf(n), path, "expected a number", quoted(n.Scalar()));
    return 0.0;
  }
  if (!finite) {
    errors_->add(markOf(n), path, "must be finite (NaN/inf not allowed)", quoted(n.Scalar()));
    return 0.0;
  }
  return v;
}

double YamlMap::readDouble(const std::string& key) {
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return 0.0;
  return numberAt(n, path(key));
}

double YamlMap::doubleOr(const std::string& key, double fallback) {
  read_keys_.insert(key);
  return has(key) ? readDouble(key) : fallback;
}

int YamlMap::readInt(const std::string& key) {
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return 0;
  long long v = 0;
  if (!n.IsScalar() || !parseInt(n.Scalar(), &v) || v < std::numeric_limits<int>::min() ||
      v > std::numeric_limits<int>::max()) {
    errors_->add(markOf(n), path(key), "expected an integer, got " + kindOf(n), nodeText(n));
    return 0;
  }
  return static_cast<int>(v);
}

std::vector<double> YamlMap::doubles(const std::string& key, int count) {
  std::vector<double> out(count, 0.0);
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return out;
  if (!n.IsSequence() || static_cast<int>(n.size()) != count) {
    std::string got = n.IsSequence() ? std::to_string(n.size()) + " numbers" : kindOf(n);
    errors_->add(markOf(n), path(key),
                 "expected a sequence of " + std::to_string(count) + " numbers, got " + got,
                 nodeText(n));
    return out;
  }
  for (int i = 0; i < count && !failed(); ++i) {
    out[i] = numberAt(n[i], path(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

std::vector<int> YamlMap::ints(const std::string& key, int count) {
  std::vector<int> out(count, 0);
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return out;
  if (!n.IsSequence() || static_cast<int>(n.size()) != count) {
    std::string got = n.IsSequence() ? std::to_string(n.size()) + " integers" : kindOf(n);
    errors_->add(markOf(n), path(key),
                 "expected a sequence of " + std::to_string(count) + " integers, got " + got,
                 nodeText(n));
    return out;
  }
  for (int i = 0; i < count && !failed(); ++i) {
    long long v = 0;
    const YAML::Node e = n[i];
    if (!e.IsScalar() || !parseInt(e.Scalar(), &v) || v < std::numeric_limits<int>::min() ||
        v > std::numeric_limits<int>::max()) {
      errors_->add(markOf(e), path(key) + "[" + std::to_string(i) + "]",
                   "expected an integer, got " + kindOf(e), nodeText(n));
      return out;
    }
    out[i] = static_cast<int>(v);
  }
  return out;
}

Eigen::Matrix4d YamlMap::matrix4(const std::string& key) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const YAML::Node n = required(key);
  if (!n.IsDefined()) return m;
  const std::string shape_problem =
      "expected a 4x4 matrix (4 rows of 4 numbers, row-major, or 16 numbers)";
  if (!n.IsSequence()) {
    errors_->add(markOf(n), path(key), shape_problem + ", got " + kindOf(n), nodeText(n));
    return m;
  }
  if (n.size() == 16) {
    for (int i = 0; i < 16 && !failed(); ++i) {
      m(i / 4, i % 4) = numberAt(n[i], path(key) + "[" + std::to_string(i) + "]");
    }
    return m;
  }
  bool rows_ok = n.size() == 4;
  for (size_t r = 0; rows_ok && r < 4; ++r) rows_ok = n[r].IsSequence() && n[r].size() == 4;
  if (!rows_ok) {
    errors_->add(markOf(n), path(key), shape_problem, nodeText(n));
    return m;
  }
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4 && !failed(); ++c) {
      m(r, c) =
          numberAt(n[r][c], path(key) + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  return m;
}

void YamlMap::fail(const std::string& key, const std::string& problem) {
  if (failed()) return;
  YAML::Node n = child(key);
  errors_->add(mark(key), path(key), problem, nodeText(n));
}

void YamlMap::fail(const std::string& key, const std::string& problem, const std::string& value) {
  if (failed()) return;
  errors_->add(mark(key), path(key), problem, value);
}

void YamlMap::rejectUnknownKeys(std::initializer_list<const char*> ignored) {
  if (failed()) return;
  std::set<std::string> allowed(read_keys_);
  for (const char* s : ignored) allowed.insert(s);
  std::map<std::string, int> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {
      errors_->add(markOf(kv.first), path_, "keys must be plain strings", nodeText(kv.first));
      return;
    }
    const std::string key = kv.first.Scalar();
    if (++seen[key] > 1) {
      errors_->add(markOf(kv.first), path(key), "key given twice", nodeText(kv.second));
      return;
    }
    if (!allowed.count(key)) {
      std::string known;
      for (const std::string& k : read_keys_) known += (known.empty() ? "" : ", ") + k;
      errors_->add(markOf(kv.first), path(key), "unknown key (known keys: " + known + ")",
                   nodeText(kv.second));
      return;
    }
  }
}

}  // namespace yaml_io
}  // namespace omnilivo
