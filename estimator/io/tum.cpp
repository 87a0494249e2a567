#include "estimator/io/tum.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <utility>
#include <vector>

namespace omnilivo {
namespace {

constexpr int64_t kNsPerS = 1'000'000'000;
// Largest whole-second count whose nanoseconds still fit in int64 (with room for the fraction).
constexpr int64_t kMaxWholeSeconds = std::numeric_limits<int64_t>::max() / kNsPerS - 1;
constexpr const char* kColumnNames[8] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
constexpr const char* kHeader = "# timestamp tx ty tz qx qy qz qw";

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
}
bool isDigit(char c) { return c >= '0' && c <= '9'; }

std::vector<std::string_view> splitWhitespace(std::string_view line) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) {
      ++i;
    }
    const size_t begin = i;
    while (i < line.size() && !isSpace(line[i])) {
      ++i;
    }
    if (i > begin) {
      tokens.push_back(line.substr(begin, i - begin));
    }
  }
  return tokens;
}

enum class NumberStatus { kOk, kNotANumber, kNotFinite, kOutOfRange };

/// Whole-token decimal/scientific parse (locale independent). "nan"/"inf" parse as non-finite.
NumberStatus parseDouble(std::string_view token, double* value) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
  }
  if (token.empty()) {
    return NumberStatus::kNotANumber;
  }
  const char* end = token.data() + token.size();
  const auto [ptr, ec] = std::from_chars(token.data(), end, *value);
  if (ec == std::errc::result_out_of_range) {
    return NumberStatus::kOutOfRange;
  }
  if (ec != std::errc() || ptr != end) {
    return NumberStatus::kNotANumber;
  }
  if (!std::isfinite(*value)) {
    return NumberStatus::kNotFinite;
  }
  return NumberStatus::kOk;
}

std::string lineContext(const std::string& source, size_t line_no) {
  return source + ":" + std::to_string(line_no) + ": ";
}

std::string shortText(std::string_view text) {
  constexpr size_t kMax = 60;
  if (text.size() <= kMax) {
    return std::string(text);
  }
  return std::string(text.substr(0, kMax)) + "...";
}

/// Shortest decimal that reads back to the same double.
std::string formatTumDouble(double v) {
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec != std::errc()) {
    return "nan";
  }
  return std::string(buf, ptr);
}

/// Empty when the pose can be written and read back; else what is wrong with it.
std::string checkWritable(const StampedPose& pose) {
  if (!pose.T_w_b.matrix().allFinite()) {
    return "pose has non-finite values";
  }
  const Eigen::Matrix3d R = pose.T_w_b.linear();
  const double orth_err = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (orth_err > 1e-6 || R.determinant() < 0.0) {
    return "rotation is not orthonormal";
  }
  return "";
}

}  // namespace

Result<int64_t> parseSecondsToNs(const std::string& text) {
  const size_t n = text.size();
  size_t i = 0;
  bool negative = false;
  if (i < n && (text[i] == '+' || text[i] == '-')) {
    negative = text[i] == '-';
    ++i;
  }
  const size_t int_begin = i;
  while (i < n && isDigit(text[i])) {
    ++i;
  }
  const size_t int_end = i;
  size_t frac_begin = i, frac_end = i;
  if (i < n && text[i] == '.') {
    ++i;
    frac_begin = i;
    while (i < n && isDigit(text[i])) {
      ++i;
    }
    frac_end = i;
  }
  const bool plain_decimal = i == n && (int_end > int_begin || frac_end > frac_begin);
  if (plain_decimal) {
    // Unsigned magnitude, so that every stamp formatNsAsSeconds writes (all of int64) reads back.
    constexpr uint64_t kMaxMagnitude = uint64_t{1} << 63;  // |INT64_MIN|
    uint64_t seconds = 0;
    for (size_t k = int_begin; k < int_end; ++k) {
      seconds = seconds * 10 + static_cast<uint64_t>(text[k] - '0');
      if (seconds > kMaxMagnitude / kNsPerS) {
        return Error{"timestamp '" + shortText(text) + "' out of range"};
      }
    }
    uint64_t frac_ns = 0;
    for (size_t k = 0; k < 9; ++k) {
      const size_t pos = frac_begin + k;
      frac_ns = frac_ns * 10 + static_cast<uint64_t>(pos < frac_end ? text[pos] - '0' : 0);
    }
    if (frac_begin + 9 < frac_end && text[frac_begin + 9] >= '5') {
      ++frac_ns;  // round half up
    }
    const uint64_t total = seconds * kNsPerS + frac_ns;
    if (total > (negative ? kMaxMagnitude : kMaxMagnitude - 1)) {
      return Error{"timestamp '" + shortText(text) + "' out of range"};
    }
    if (!negative || total == 0) return static_cast<int64_t>(total);
    return -static_cast<int64_t>(total - 1) - 1;
  }
  double seconds = 0.0;
  switch (parseDouble(text, &seconds)) {
    case NumberStatus::kOk:
      break;
    case NumberStatus::kNotFinite:
      return Error{"timestamp '" + shortText(text) + "' is not finite"};
    case NumberStatus::kOutOfRange:
      return Error{"timestamp '" + shortText(text) + "' out of range"};
    case NumberStatus::kNotANumber:
      return Error{"timestamp '" + shortText(text) + "' is not a number"};
  }
  if (std::abs(seconds) > static_cast<double>(kMaxWholeSeconds)) {
    return Error{"timestamp '" + shortText(text) + "' out of range"};
  }
  return static_cast<int64_t>(std::llround(seconds * 1e9));
}

std::string formatNsAsSeconds(int64_t t_ns) {
  // Unsigned magnitude so that INT64_MIN does not overflow.
  const bool negative = t_ns < 0;
  const uint64_t mag =
      negative ? uint64_t{0} - static_cast<uint64_t>(t_ns) : static_cast<uint64_t>(t_ns);
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%s%llu.%09llu", negative ? "-" : "",
                static_cast<unsigned long long>(mag / kNsPerS),
                static_cast<unsigned long long>(mag % kNsPerS));
  return buf;
}

std::string formatTumLine(const StampedPose& pose) {
  const Eigen::Vector3d p = pose.T_w_b.translation();
  Eigen::Quaterniond q(pose.T_w_b.linear());
  q.normalize();
  std::string line = formatNsAsSeconds(pose.t_ns);
  for (double v : {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) {
    line += ' ';
    line += formatTumDouble(v);
  }
  return line;
}

Result<Trajectory> parseTum(std::istream& in, const std::string& source_name,
                            const TumReadOptions& options) {
  Trajectory trajectory;
  std::string line;
  size_t line_no = 0;
  size_t last_pose_line = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::vector<std::string_view> tokens = splitWhitespace(line);
    if (tokens.empty() || tokens.front().front() == '#') {
      continue;
    }
    const std::string where = lineContext(source_name, line_no);
    if (tokens.size() != 8) {
      return Error{where + "expected 8 columns (t tx ty tz qx qy qz qw), got " +
                   std::to_string(tokens.size()) + ": '" + shortText(line) + "'"};
    }
    Result<int64_t> t_ns = parseSecondsToNs(std::string(tokens[0]));
    if (!t_ns) {
      return Error{where + "column 1 (t): " + t_ns.error()};
    }

    double v[8] = {0};
    for (size_t c = 1; c < 8; ++c) {
      const std::string col = "column " + std::to_string(c + 1) + " (" + kColumnNames[c] + ")";
      const std::string tok = shortText(tokens[c]);
      switch (parseDouble(tokens[c], &v[c])) {
        case NumberStatus::kOk:
          break;
        case NumberStatus::kNotFinite:
          return Error{where + col + " is NaN or infinite: '" + tok + "'"};
        case NumberStatus::kOutOfRange:
          return Error{where + col + " is out of range: '" + tok + "'"};
        case NumberStatus::kNotANumber:
          return Error{where + col + " is not a number: '" + tok + "'"};
      }
    }
    Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);  // (w, x, y, z)
    const double norm = q.norm();
    if (!(std::abs(norm - 1.0) <= options.quaternion_norm_tolerance)) {
      std::ostringstream msg;
      msg << where << "quaternion (qx qy qz qw) has norm " << norm << ", not 1 within tolerance "
          << options.quaternion_norm_tolerance;
      return Error{msg.str()};
    }
    q.normalize();
    if (!trajectory.empty() && *t_ns <= trajectory.back().t_ns) {
      return Error{where + "timestamp " + formatNsAsSeconds(*t_ns) +
                   " s does not increase (previous pose, line " + std::to_string(last_pose_line) +
                   ", has " + formatNsAsSeconds(trajectory.back().t_ns) + " s)"};
    }
    StampedPose pose;
    pose.t_ns = *t_ns;
    pose.T_w_b.linear() = q.toRotationMatrix();
    pose.T_w_b.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
    trajectory.push_back(pose);
    last_pose_line = line_no;
  }
  if (in.bad()) {
    return Error{source_name + ": read error after line " + std::to_string(line_no)};
  }
  return trajectory;
}

Result<Trajectory> readTum(const std::string& path, const TumReadOptions& options) {
  std::ifstream in(path);
  if (!in) {
    return Error{path + ": cannot open for reading: " + std::strerror(errno)};
  }
  return parseTum(in, path, options);
}

Status writeTum(const std::string& path, const Trajectory& trajectory) {
  for (size_t i = 0; i < trajectory.size(); ++i) {
    const std::string problem = checkWritable(trajectory[i]);
    if (!problem.empty()) {
      return Error{path + ": pose " + std::to_string(i) + ": " + problem};
    }
    if (i > 0 && trajectory[i].t_ns <= trajectory[i - 1].t_ns) {
      return Error{path + ": pose " + std::to_string(i) + ": timestamp " +
                   formatNsAsSeconds(trajectory[i].t_ns) + " s does not increase"};
    }
  }
  Result<TumWriter> writer = TumWriter::open(path);
  if (!writer) {
    return Error{writer.error()};
  }
  for (const StampedPose& pose : trajectory) {
    Status s = writer->append(pose);
    if (!s) {
      return s;
    }
  }
  return writer->close();
}

void TumWriter::FileCloser::operator()(std::FILE* f) const {
  if (f != nullptr) {
    std::fclose(f);
  }
}

TumWriter::TumWriter(std::string path, std::FILE* file) : path_(std::move(path)), file_(file) {}

Result<TumWriter> TumWriter::open(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) {
    return Error{path + ": cannot open for writing: " + std::strerror(errno)};
  }
  TumWriter writer(path, f);
  if (std::fprintf(f, "%s\n", kHeader) < 0 || std::fflush(f) != 0) {
    return Error{path + ": write failed: " + std::strerror(errno)};
  }
  return writer;
}

Status TumWriter::append(const StampedPose& pose) {
  if (!file_) {
    return Error{path_ + ": writer is closed"};
  }
  const std::string problem = checkWritable(pose);
  if (!problem.empty()) {
    return Error{path_ + ": pose at " + formatNsAsSeconds(pose.t_ns) +
                 " s not written: " + problem};
  }
  if (has_last_ && pose.t_ns <= last_t_ns_) {
    return Error{path_ + ": pose at " + formatNsAsSeconds(pose.t_ns) +
                 " s not written: timestamp does not increase (previous " +
                 formatNsAsSeconds(last_t_ns_) + " s)"};
  }
  const std::string line = formatTumLine(pose) + "\n";
  if (std::fputs(line.c_str(), file_.get()) < 0 || std::fflush(file_.get()) != 0) {
    return Error{path_ + ": write failed: " + std::strerror(errno)};
  }
  has_last_ = true;
  last_t_ns_ = pose.t_ns;
  ++lines_written_;
  return Status::success();
}

Status TumWriter::close() {
  if (!file_) {
    return Status::success();
  }
  std::FILE* f = file_.release();
  if (std::fclose(f) != 0) {
    return Error{path_ + ": close failed: " + std::strerror(errno)};
  }
  return Status::success();
}

}  // namespace omnilivo
