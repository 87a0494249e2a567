#pragma once
// Reads ROS1 bags (any compression) into the measurement structs: lists every connection's topic,
// type, md5sum and message count, then streams the selected topics' messages in bag-time order,
// decoded into ImuSample / LidarScan / CameraFrame. Topics of types it does not decode are listed
// and skipped (counted), never an error; a malformed message is a counted skip with its reason
// logged. A file that cannot be opened or read is an error naming the file. No ROS types here.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "estimator/core/status.h"
#include "estimator/io/rosbag/message_decoders.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {

/// One (topic, datatype, md5sum) of the bag; several connections with the same triple are merged.
struct BagTopicInfo {
  std::string topic;
  std::string datatype;
  std::string md5sum;
  uint64_t message_count = 0;
  std::optional<BagMessageKind> kind;  // nullopt: not decoded (see not_decoded_reason)
  std::string not_decoded_reason;
};

struct BagReadOptions {
  std::vector<std::string> topics;        // empty: every topic; a listed topic must be in the bag
  std::map<std::string, int> camera_ids;  // image topic -> CameraFrame::cam_id; unlisted image
                                          // topics get the next free ids in topic-name order
  std::optional<int64_t> t_begin_ns;      // bag-time range, inclusive
  std::optional<int64_t> t_end_ns;
  size_t max_logged_skips_per_topic = 5;        // later skips are only counted
  std::function<void(const std::string&)> log;  // skip reasons; empty: to stderr
};

/// Topics and camera ids of a rig: IMU, LiDAR, then each camera with cam_id = its index.
BagReadOptions readOptionsForRig(const RigCalib& rig);

using Measurement = std::variant<ImuSample, LidarScan, CameraFrame>;

struct BagMessage {
  std::string topic;
  int64_t t_bag_ns = 0;  // record time (the iteration order); the measurement has its own stamp
  BagMessageKind kind = BagMessageKind::kImu;
  Measurement measurement;
};

struct TopicReadStats {
  uint64_t decoded = 0;
  uint64_t skipped_unsupported = 0;  // type not decoded
  uint64_t skipped_malformed = 0;    // decoding failed or the scan was empty
  uint64_t dropped_nonfinite_points = 0;
  std::string first_error;
};

struct BagReadStats {
  std::map<std::string, TopicReadStats> topics;
  uint64_t decoded() const;
  uint64_t skipped_unsupported() const;
  uint64_t skipped_malformed() const;
};

/// Pulls decoded messages one at a time. Keeps the bag open (it may outlive its BagReader).
class BagMessageStream {
 public:
  BagMessageStream(BagMessageStream&&) noexcept;
  BagMessageStream& operator=(BagMessageStream&&) noexcept;
  ~BagMessageStream();

  /// The next decoded message; nullopt at the end, or when reading the file failed (error()).
  std::optional<BagMessage> next();
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  const BagReadStats& stats() const { return stats_; }

 private:
  friend class BagReader;
  struct Impl;
  explicit BagMessageStream(std::unique_ptr<Impl> impl);
  void skip(const std::string& topic, const std::string& reason);

  std::unique_ptr<Impl> impl_;
  BagReadStats stats_;
  std::string error_;
};

struct BagOpenOptions {
  /// Check the records inside uncompressed chunks before rosbag parses them (one extra read of
  /// the file; see bag_file_check.h). Top-level records are always checked.
  bool check_uncompressed_chunks = true;
};

class BagReader {
 public:
  /// Checks the file's record structure, then opens and indexes it with rosbag; the error names
  /// the file and the reason.
  static Result<BagReader> open(const std::string& path, const BagOpenOptions& options = {});

  BagReader(BagReader&&) noexcept;
  BagReader& operator=(BagReader&&) noexcept;
  ~BagReader();

  const std::string& path() const;
  const std::vector<BagTopicInfo>& topics() const;
  int64_t begin_ns() const;  // earliest / latest record time (0 for an empty bag)
  int64_t end_ns() const;

  /// Starts streaming; fails if a requested topic is not in the bag.
  Result<BagMessageStream> read(const BagReadOptions& options = {}) const;

  /// Everything at once; a file error mid-way is an error (stats as far as it got).
  Result<std::vector<BagMessage>> readAll(const BagReadOptions& options = {},
                                          BagReadStats* stats = nullptr) const;

 private:
  struct Impl;
  explicit BagReader(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;
};

}  // namespace omnilivo
