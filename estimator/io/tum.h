#pragma once
// TUM trajectory text files: one pose per line, `t tx ty tz qx qy qz qw` (seconds, metres, Hamilton
// unit quaternion of R_w_b), `#` comment lines and blank lines ignored. Readers return an error
// naming file, line and what is wrong; writers emit lines the reader accepts (exact `%.9f` time
// from the int64 stamp, shortest round-trip decimal for the other fields).
//
// Policy for quaternions: a norm within `quaternion_norm_tolerance` of 1 is rounding in the file
// (TUM ground truth has 4 decimals) and is normalised silently; anything further off (including
// a zero quaternion) is an error, because it means the columns are not what we think they are.
// Timestamps must increase strictly; a repeated or backwards stamp is an error.

#include <cstdio>
#include <iosfwd>
#include <memory>
#include <string>

#include "estimator/core/status.h"
#include "estimator/types/trajectory.h"

namespace omnilivo {

struct TumReadOptions {
  double quaternion_norm_tolerance = 1e-3;  // | |q| - 1 | allowed before the line is an error
};

/// Reads a TUM file. An empty file (or only comments) gives an empty trajectory, not an error.
Result<Trajectory> readTum(const std::string& path, const TumReadOptions& options = {});

/// Parses TUM text from a stream; `source_name` is used in error messages (normally the path).
Result<Trajectory> parseTum(std::istream& in, const std::string& source_name,
                            const TumReadOptions& options = {});

/// Parses a decimal seconds stamp ("1305031098.6659", "-0.5", "1e3") into exact nanoseconds
/// (plain decimals are converted digit by digit, rounded half up past 9 decimals).
Result<int64_t> parseSecondsToNs(const std::string& text);

/// Formats nanoseconds as seconds with exactly 9 decimals ("%.9f" of the exact value).
std::string formatNsAsSeconds(int64_t t_ns);

/// One TUM line for a pose, without the newline.
std::string formatTumLine(const StampedPose& pose);

/// Writes a whole trajectory (with a `# timestamp tx ty tz qx qy qz qw` header). Fails without
/// writing anything if the trajectory would not read back (non-finite values, stamps not
/// increasing).
Status writeTum(const std::string& path, const Trajectory& trajectory);

/// Appends poses to a TUM file as they are produced, flushing each line so that the file stays a
/// valid trajectory if the process stops. Rejects poses the reader would reject.
class TumWriter {
 public:
  /// Creates (truncates) `path` and writes the header line.
  static Result<TumWriter> open(const std::string& path);

  Status append(const StampedPose& pose);
  /// Flushes and closes; further Appends fail. Also done by the destructor.
  Status close();

  const std::string& path() const { return path_; }
  size_t lines_written() const { return lines_written_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const;
  };
  TumWriter(std::string path, std::FILE* file);

  std::string path_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  bool has_last_ = false;
  int64_t last_t_ns_ = 0;
  size_t lines_written_ = 0;
};

}  // namespace omnilivo
