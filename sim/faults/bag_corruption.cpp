// rosbag_storage facts used here: Bag opened in Append mode keeps the records and index of the
// closed bag and rewrites the index on close; a message written without a connection header on
// an existing topic gets a new connection (BagReader merges connections by topic, type, md5).
#include "sim/faults/bag_corruption.h"

#include <cstring>
#include <limits>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>

namespace omnilivo {
namespace {

/// Bytes written as a message of any type: the type's identity comes with the instance.
struct RawMessage {
  std::string datatype, md5sum, definition;
  std::vector<uint8_t> bytes;
};

}  // namespace
}  // namespace omnilivo

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<omnilivo::RawMessage> {
  static const char* value(const omnilivo::RawMessage& m) { return m.md5sum.c_str(); }
};
template <>
struct DataType<omnilivo::RawMessage> {
  static const char* value(const omnilivo::RawMessage& m) { return m.datatype.c_str(); }
};
template <>
struct Definition<omnilivo::RawMessage> {
  static const char* value(const omnilivo::RawMessage& m) { return m.definition.c_str(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<omnilivo::RawMessage> {
  template <typename Stream>
  static void write(Stream& stream, const omnilivo::RawMessage& m) {
    if (!m.bytes.empty())
      std::memcpy(stream.advance(m.bytes.size()), m.bytes.data(), m.bytes.size());
  }
  static uint32_t serializedLength(const omnilivo::RawMessage& m) {
    return static_cast<uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros

namespace omnilivo {

Status appendTruncatedMessage(const std::string& bag_path, const std::string& topic, int64_t t_ns) {
  const std::string who = "corrupt_message on '" + bag_path + "', topic '" + topic + "': ";
  if (t_ns < 1 || t_ns / 1'000'000'000 >= std::numeric_limits<uint32_t>::max()) {
    return Error{who + "time " + std::to_string(t_ns) + " ns does not fit a bag record"};
  }
  ros::Time stamp;
  stamp.fromNSec(static_cast<uint64_t>(t_ns));
  RawMessage raw;
  try {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(topic));
    bool found = false;
    uint64_t best = std::numeric_limits<uint64_t>::max();
    for (const rosbag::MessageInstance& m : view) {
      const uint64_t t = m.getTime().toNSec();
      const uint64_t d = t > stamp.toNSec() ? t - stamp.toNSec() : stamp.toNSec() - t;
      if (found && d >= best) continue;
      found = true;
      best = d;
      raw.datatype = m.getDataType();
      raw.md5sum = m.getMD5Sum();
      raw.definition = m.getMessageDefinition();
      raw.bytes.resize(m.size());
      ros::serialization::OStream out(raw.bytes.data(), static_cast<uint32_t>(raw.bytes.size()));
      m.write(out);
    }
    bag.close();
    if (!found) return Error{who + "the bag has no message on that topic"};
  } catch (const std::exception& e) {
    return Error{who + "reading: " + e.what()};
  }
  raw.bytes.resize(raw.bytes.size() / 2);  // cut off mid-message: fails to decode
  try {
    rosbag::Bag bag(bag_path, rosbag::bagmode::Append);
    bag.setCompression(rosbag::compression::Uncompressed);
    bag.write(topic, stamp, raw);
    bag.close();
  } catch (const std::exception& e) {
    return Error{who + "appending: " + e.what()};
  }
  return Status::success();
}

}  // namespace omnilivo
