// rosbag_storage 1.15 facts this reader relies on (checked on Debian 12):
//  - rosbag::Bag::open throws rosbag::BagException (BagIOException, BagFormatException,
//    BagUnindexedException for a bag whose writer did not close it) for missing, truncated or
//    foreign files; messages are read lazily, so a corrupt chunk throws later, while iterating.
//    A truncated bag fails in open (its index sits at the end): "Error reading from file:
//    wanted N bytes, read M bytes".
//  - But a corrupt field length in a record header makes it CRASH (SIGSEGV in
//    ros::Header::parse, which trusts lengths up to 1e6), e.g. after one flipped byte of a
//    bz2 bag. checkBagFileStructure walks the records first (bag_file_check.h).
//  - rosbag::View iterates all connections of its queries merged in record-time order; it is
//    neither copyable nor movable (held through unique_ptr) and must not outlive its Bag.
//  - MessageInstance::instantiate<T>() runs ROS's deserializers, which resize a vector to the
//    count they read before checking it against the buffer (a corrupt count can allocate GBs).
//    We instead copy the serialized bytes out (MessageInstance::size() + write(OStream)) and
//    decode them with the bounded WireReader.
#include "estimator/io/rosbag/bag_reader.h"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>
#include <tuple>

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "estimator/io/rosbag/bag_file_check.h"
#include "estimator/io/rosbag/ros_time.h"

namespace omnilivo {

using rosbag_time::toNs;
using rosbag_time::toRosTime;

uint64_t BagReadStats::decoded() const {
  uint64_t n = 0;
  for (const auto& [topic, s] : topics) n += s.decoded;
  return n;
}
uint64_t BagReadStats::skipped_unsupported() const {
  uint64_t n = 0;
  for (const auto& [topic, s] : topics) n += s.skipped_unsupported;
  return n;
}
uint64_t BagReadStats::skipped_malformed() const {
  uint64_t n = 0;
  for (const auto& [topic, s] : topics) n += s.skipped_malformed;
  return n;
}

BagReadOptions readOptionsForRig(const RigCalib& rig) {
  BagReadOptions options;
  options.topics.push_back(rig.imu.topic);
  options.topics.push_back(rig.lidar.topic);
  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    options.topics.push_back(rig.cameras[i].topic);
    options.camera_ids[rig.cameras[i].topic] = static_cast<int>(i);
  }
  std::sort(options.topics.begin(), options.topics.end());
  options.topics.erase(std::unique(options.topics.begin(), options.topics.end()),
                       options.topics.end());
  return options;
}

// ---------------------------------------------------------------------------------------------

struct BagReader::Impl {
  std::string path;
  std::shared_ptr<rosbag::Bag> bag;
  std::vector<BagTopicInfo> topics;
  int64_t begin_ns = 0, end_ns = 0;
};

struct BagMessageStream::Impl {
  std::string path;
  std::shared_ptr<rosbag::Bag> bag;  // declared before the view: destroyed after it
  std::unique_ptr<rosbag::View> view;
  rosbag::View::iterator it, end;
  std::map<std::string, int> camera_ids;
  std::vector<uint8_t> buffer;
  size_t max_logged = 5;
  std::function<void(const std::string&)> log;
  std::map<std::string, size_t> logged;
};

BagMessageStream::BagMessageStream(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BagMessageStream::BagMessageStream(BagMessageStream&&) noexcept = default;
BagMessageStream& BagMessageStream::operator=(BagMessageStream&&) noexcept = default;
BagMessageStream::~BagMessageStream() = default;

void BagMessageStream::skip(const std::string& topic, const std::string& reason) {
  TopicReadStats& s = stats_.topics[topic];
  ++s.skipped_malformed;
  if (s.first_error.empty()) s.first_error = reason;
  size_t& logged = impl_->logged[topic];
  if (logged >= impl_->max_logged) return;
  ++logged;
  std::string line = impl_->path + ": skipped a message on " + topic + ": " + reason;
  if (logged == impl_->max_logged) line += " (further skips on this topic only counted)";
  if (impl_->log) {
    impl_->log(line);
  } else {
    std::cerr << "[rosbag] " << line << "\n";
  }
}

std::optional<BagMessage> BagMessageStream::next() {
  if (!impl_ || failed()) return std::nullopt;
  while (impl_->it != impl_->end) {
    BagMessage msg;
    std::optional<BagMessageKind> kind;
    try {
      const rosbag::MessageInstance& m = *impl_->it;
      msg.topic = m.getTopic();
      msg.t_bag_ns = toNs(m.getTime());
      kind = decodableKind(m.getDataType(), m.getMD5Sum());
      const uint32_t size = m.size();
      impl_->buffer.resize(size);
      ros::serialization::OStream out(impl_->buffer.data(), size);
      m.write(out);
      ++impl_->it;
    } catch (const std::exception& e) {
      error_ = "reading ROS bag '" + impl_->path + "' failed: " + e.what();
      return std::nullopt;
    }
    if (!kind) continue;  // the view only holds decodable connections
    msg.kind = *kind;
    const uint8_t* data = impl_->buffer.data();
    const size_t size = impl_->buffer.size();
    TopicReadStats& stats = stats_.topics[msg.topic];
    std::string error;
    switch (*kind) {
      case BagMessageKind::kImu: {
        auto imu = decodeImuMessage(data, size);
        if (!imu.ok()) {
          error = imu.error();
          break;
        }
        msg.measurement = std::move(imu).value();
        break;
      }
      case BagMessageKind::kImage:
      case BagMessageKind::kCompressedImage: {
        const int cam_id = impl_->camera_ids[msg.topic];
        auto frame = *kind == BagMessageKind::kImage
                         ? decodeImageMessage(data, size, cam_id)
                         : decodeCompressedImageMessage(data, size, cam_id);
        if (!frame.ok()) {
          error = frame.error();
          break;
        }
        msg.measurement = std::move(frame).value();
        break;
      }
      case BagMessageKind::kPointCloud2:
      case BagMessageKind::kLivoxCustom: {
        LidarScan scan;
        size_t dropped = 0;
        if (*kind == BagMessageKind::kPointCloud2) {
          auto cloud = decodePointCloud2Message(data, size);
          if (!cloud.ok()) {
            error = cloud.error();
            break;
          }
          scan = std::move(cloud->scan);
          dropped = cloud->dropped_nonfinite;
        } else {
          auto custom = decodeLivoxCustomMessage(data, size);
          if (!custom.ok()) {
            error = custom.error();
            break;
          }
          scan = std::move(custom->scan);
          dropped = custom->dropped_nonfinite;
        }
        stats.dropped_nonfinite_points += dropped;
        if (scan.points.empty()) {
          error = std::string(toString(*kind)) + ": empty scan (" + std::to_string(dropped) +
                  " non-finite points dropped)";
          break;
        }
        msg.measurement = std::move(scan);
        break;
      }
    }
    if (!error.empty()) {
      skip(msg.topic, "t_bag=" + std::to_string(msg.t_bag_ns) + " ns: " + error);
      continue;
    }
    ++stats.decoded;
    return msg;
  }
  return std::nullopt;
}

// ---------------------------------------------------------------------------------------------

BagReader::BagReader(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
BagReader::BagReader(BagReader&&) noexcept = default;
BagReader& BagReader::operator=(BagReader&&) noexcept = default;
BagReader::~BagReader() = default;

const std::string& BagReader::path() const { return impl_->path; }
const std::vector<BagTopicInfo>& BagReader::topics() const { return impl_->topics; }
int64_t BagReader::begin_ns() const { return impl_->begin_ns; }
int64_t BagReader::end_ns() const { return impl_->end_ns; }

Result<BagReader> BagReader::open(const std::string& path, const BagOpenOptions& options) {
  if (!std::ifstream(path, std::ios::binary).good()) {
    return Error{"cannot open ROS bag '" + path + "': file does not exist or is not readable"};
  }
  // rosbag crashes on some corrupt record headers instead of throwing: check them first.
  const Status structure = checkBagFileStructure(path, options.check_uncompressed_chunks);
  if (!structure.ok()) return Error{structure.error()};
  auto impl = std::make_shared<Impl>();
  impl->path = path;
  try {
    impl->bag = std::make_shared<rosbag::Bag>();
    impl->bag->open(path, rosbag::bagmode::Read);

    // Merge connections by (topic, datatype, md5sum) and count their messages from the index.
    std::map<std::tuple<std::string, std::string, std::string>, BagTopicInfo> merged;
    rosbag::View all(*impl->bag);
    for (const rosbag::ConnectionInfo* c : all.getConnections()) {
      BagTopicInfo& info = merged[{c->topic, c->datatype, c->md5sum}];
      info.topic = c->topic;
      info.datatype = c->datatype;
      info.md5sum = c->md5sum;
      info.kind = decodableKind(c->datatype, c->md5sum, &info.not_decoded_reason);
      if (info.kind) info.not_decoded_reason.clear();
      const uint32_t id = c->id;
      rosbag::View one(*impl->bag, [id](const rosbag::ConnectionInfo* ci) { return ci->id == id; });
      info.message_count += one.size();
    }
    for (auto& [key, info] : merged) impl->topics.push_back(std::move(info));
    if (all.size() > 0) {
      impl->begin_ns = toNs(all.getBeginTime());
      impl->end_ns = toNs(all.getEndTime());
    }
  } catch (const rosbag::BagUnindexedException& e) {
    return Error{"cannot open ROS bag '" + path + "': " + e.what() +
                 " (the recording was not closed; `rosbag reindex` can repair it)"};
  } catch (const std::exception& e) {
    return Error{"cannot open ROS bag '" + path + "': " + e.what()};
  }
  return BagReader(std::move(impl));
}

Result<BagMessageStream> BagReader::read(const BagReadOptions& options) const {
  std::set<std::string> selected;
  for (const auto& t : options.topics) {
    const bool present = std::any_of(impl_->topics.begin(), impl_->topics.end(),
                                     [&](const BagTopicInfo& i) { return i.topic == t; });
    if (!present) {
      std::string known;
      for (const auto& i : impl_->topics) known += (known.empty() ? "" : ", ") + i.topic;
      return Error{"ROS bag '" + impl_->path + "' has no topic '" + t + "' (topics: " + known +
                   ")"};
    }
    selected.insert(t);
  }
  const bool all_topics = options.topics.empty();
  // Captured by value: rosbag::View keeps its queries and may evaluate them again later.
  auto is_selected = [selected, all_topics](const std::string& topic) {
    return all_topics || selected.count(topic) > 0;
  };

  ros::Time t0 = ros::TIME_MIN, t1 = ros::TIME_MAX;
  if (options.t_begin_ns) {
    t0 = toRosTime(std::max<int64_t>(*options.t_begin_ns, 1)).value_or(ros::TIME_MAX);
  }
  if (options.t_end_ns) {
    if (*options.t_end_ns < 1) {
      t1 = ros::TIME_MIN, t0 = ros::TIME_MAX;  // empty range
    } else {
      t1 = toRosTime(*options.t_end_ns).value_or(ros::TIME_MAX);
    }
  }

  auto impl = std::make_unique<BagMessageStream::Impl>();
  impl->path = impl_->path;
  impl->bag = impl_->bag;
  impl->max_logged = options.max_logged_skips_per_topic;
  impl->log = options.log;

  // Camera ids: the given ones, then the next free ids in topic-name order.
  int next_id = 0;
  for (const auto& [topic, id] : options.camera_ids) next_id = std::max(next_id, id + 1);
  for (const auto& info : impl_->topics) {  // sorted by topic
    if (!info.kind || !is_selected(info.topic)) continue;
    if (*info.kind != BagMessageKind::kImage && *info.kind != BagMessageKind::kCompressedImage) {
      continue;
    }
    auto given = options.camera_ids.find(info.topic);
    if (given != options.camera_ids.end()) {
      impl->camera_ids[info.topic] = given->second;
    } else if (!impl->camera_ids.count(info.topic)) {
      impl->camera_ids[info.topic] = next_id++;
    }
  }

  BagReadStats stats;
  try {
    // Undecodable connections of the selected topics: counted from the index, never read.
    rosbag::Bag& bag = *impl_->bag;
    rosbag::View unsupported(
        bag,
        [is_selected](const rosbag::ConnectionInfo* c) {
          return is_selected(c->topic) && !decodableKind(c->datatype, c->md5sum);
        },
        t0, t1);
    for (const rosbag::ConnectionInfo* c : unsupported.getConnections()) {
      const uint32_t id = c->id;
      rosbag::View one(
          bag, [id](const rosbag::ConnectionInfo* ci) { return ci->id == id; }, t0, t1);
      stats.topics[c->topic].skipped_unsupported += one.size();
    }
    impl->view = std::make_unique<rosbag::View>(
        bag,
        [is_selected](const rosbag::ConnectionInfo* c) {
          return is_selected(c->topic) && decodableKind(c->datatype, c->md5sum).has_value();
        },
        t0, t1);
    impl->it = impl->view->begin();
    impl->end = impl->view->end();
  } catch (const std::exception& e) {
    return Error{"reading ROS bag '" + impl_->path + "' failed: " + e.what()};
  }
  BagMessageStream stream(std::move(impl));
  stream.stats_ = std::move(stats);
  return stream;
}

Result<std::vector<BagMessage>> BagReader::readAll(const BagReadOptions& options,
                                                   BagReadStats* stats) const {
  auto stream = read(options);
  if (!stream.ok()) return Error{stream.error()};
  std::vector<BagMessage> messages;
  while (auto msg = stream->next()) messages.push_back(std::move(*msg));
  if (stats) *stats = stream->stats();
  if (stream->failed()) return Error{stream->error()};
  return messages;
}

}  // namespace omnilivo
