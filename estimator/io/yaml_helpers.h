#pragma once
// Typed, validating reads from yaml-cpp nodes for the configuration loaders of estimator/io.
// A YamlMap reads one mapping under a key path ("cameras[1]"); every read that meets a missing
// key, a wrong type, a non-finite number or a wrong length reports it to a YamlErrors, which keeps
// the first report as "file:line: key.path: problem (got value)", and returns a default. Nothing
// here throws: yaml-cpp exceptions are caught and reported the same way.

#include <array>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>
#include <Eigen/Core>

namespace omnilivo {
namespace yaml_io {

/// Shortest decimal text that reads back to exactly `v` (std::to_chars; never fewer digits than
/// needed, so it round-trips like max_digits10 but prints 0.1 as "0.1").
std::string formatDouble(double v);

/// "[a, b, c]" with formatDouble for each element.
std::string formatDoubles(const double* v, int n);

/// A node's text for an error message: a scalar's text, or a collection in flow style, truncated.
std::string nodeText(const YAML::Node& node);

/// Parses a YAML scalar's text as a number. Returns false for non-numbers; `*finite` tells
/// whether a number was NaN or infinite (".nan", ".inf", "inf", "1e999", ...).
bool parseDouble(const std::string& text, double* value, bool* finite);
bool parseInt(const std::string& text, long long* value);

/// First-error collector of one parse.
class YamlErrors {
 public:
  explicit YamlErrors(std::string file) : file_(std::move(file)) {}

  /// Records "file:line: path: problem (got value)" unless an error was already recorded.
  /// `mark` may be a null mark (line < 0) when no position is known. `value` may be empty.
  void add(const YAML::Mark& mark, const std::string& path, const std::string& problem,
           const std::string& value);
  bool failed() const { return !message_.empty(); }
  const std::string& message() const { return message_; }
  const std::string& file() const { return file_; }

 private:
  std::string file_;
  std::string message_;
};

/// One YAML mapping being read key by key. Reads mark keys as known for rejectUnknownKeys().
class YamlMap {
 public:
  /// Reports an error (and reads nothing) if `node` is not a mapping. `mark` locates the node
  /// when it is null/missing (yaml-cpp gives null nodes no position).
  YamlMap(const YAML::Node& node, std::string path, YamlErrors* errors,
          const YAML::Mark& parent_mark = YAML::Mark::null_mark());

  bool valid() const { return valid_; }
  bool has(const std::string& key) const;
  const std::string& path() const { return path_; }
  /// Key path of a child, "cameras[1].intrinsics" (or "intrinsics" at the top level).
  std::string path(const std::string& key) const;
  /// Position of a key's value (or of this map when the key is absent).
  YAML::Mark mark(const std::string& key) const;
  YAML::Mark mark() const { return mark_; }
  /// The raw child node (marks the key as known); a null node when absent.
  YAML::Node child(const std::string& key);

  /// Of several spellings of one key (e.g. {"topic", "rostopic"}), the one present. Reports two
  /// present at once as a conflict, and none present when `required`; returns "" then.
  std::string whichKey(std::initializer_list<const char*> spellings, bool required);

  std::string readString(const std::string& key);  // required, non-empty scalar
  std::string stringOr(const std::string& key, const std::string& fallback);
  double readDouble(const std::string& key);  // required, finite
  double doubleOr(const std::string& key, double fallback);
  int readInt(const std::string& key);  // required, integral
  /// A sequence of exactly `n` finite numbers.
  std::vector<double> doubles(const std::string& key, int n);
  std::vector<int> ints(const std::string& key, int n);
  /// 4x4 matrix, row-major: a sequence of 4 rows of 4 numbers, or a flat sequence of 16.
  Eigen::Matrix4d matrix4(const std::string& key);

  /// Reports a value-range problem at `key`, with the value's text from the file.
  void fail(const std::string& key, const std::string& problem);
  void fail(const std::string& key, const std::string& problem, const std::string& value);

  /// Reports any key that no read asked for (a typo would otherwise pass silently) and any key
  /// given twice. `ignored` are keys known to be harmless (e.g. Kalibr's "cam_overlaps").
  void rejectUnknownKeys(std::initializer_list<const char*> ignored = {});

 private:
  bool failed() const { return !valid_ || errors_->failed(); }
  // The child's node; reports it missing when absent (then the node is not IsDefined()).
  // yaml-cpp nodes are only ever copy-constructed here: assigning an undefined node throws.
  YAML::Node required(const std::string& key);
  double numberAt(const YAML::Node& node, const std::string& path);

  YAML::Node node_;
  std::string path_;
  YamlErrors* errors_;
  YAML::Mark mark_;
  bool valid_ = false;
  std::set<std::string> read_keys_;
};

}  // namespace yaml_io
}  // namespace omnilivo
