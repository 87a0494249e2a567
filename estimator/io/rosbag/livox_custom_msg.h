#pragma once
// livox_ros_driver/CustomMsg and CustomPoint (not packaged in Debian) as ROS1 message types, so
// that rosbag::Bag::write produces connections byte-compatible with the Livox driver's: same
// datatype, md5sum e4d6829bdfe657cb6c21a746c86b21a6 and the full message definition (the text
// genmsg's compute_full_text gives for the driver's .msg files: the message, then `MSG:
// std_msgs/Header` and `MSG: livox_ros_driver/CustomPoint` sections after 80-'=' separators).
//
// md5 as ROS computes it for a message with dependencies (genmsg gentools.compute_md5_text):
// comments and whitespace stripped, each field of a message type replaced by that type's md5:
//   md5("uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\n"
//       "uint8 line") = 109a3cc548bb1f96626be89a5008bd6d                          (CustomPoint)
//   md5("2176decaecbce78abc3b96ef049fabed header\nuint64 timebase\nuint32 point_num\n"
//       "uint8 lidar_id\nuint8[3] rsvd\n109a3cc548bb1f96626be89a5008bd6d points")
//     = e4d6829bdfe657cb6c21a746c86b21a6                                          (CustomMsg)
// (2176deca... is std_msgs/Header's md5). Checked with genmsg and python3-rosbag in the tests.
//
// Include only in translation units that use rosbag (it pulls ROS serialization headers).

#include <cstdint>
#include <vector>

#include <ros/message_traits.h>
#include <ros/serialization.h>
#include <std_msgs/Header.h>
#include <boost/array.hpp>
#include <boost/shared_ptr.hpp>

namespace livox_ros_driver {

struct CustomPoint {
  uint32_t offset_time = 0;   // ns after CustomMsg::timebase
  float x = 0, y = 0, z = 0;  // m
  uint8_t reflectivity = 0;
  uint8_t tag = 0;
  uint8_t line = 0;
};

struct CustomMsg {
  std_msgs::Header header;
  uint64_t timebase = 0;  // ns, time of the first point
  uint32_t point_num = 0;
  uint8_t lidar_id = 0;
  boost::array<uint8_t, 3> rsvd{{0, 0, 0}};
  std::vector<CustomPoint> points;

  typedef boost::shared_ptr<CustomMsg> Ptr;
  typedef boost::shared_ptr<CustomMsg const> ConstPtr;
};

/// Wire size of one CustomPoint (no padding on the wire).
constexpr uint32_t kCustomPointSerializedSize = 19;

}  // namespace livox_ros_driver

// The text of livox_ros_driver/msg/CustomPoint.msg: CustomPoint's definition, and the last
// section of CustomMsg's full definition (#undef'd at the end of this header).
#define OMNILIVO_LIVOX_CUSTOM_POINT_MSG                               \
  "# Livox costom pointcloud format.\n"                               \
  "\n"                                                                \
  "uint32 offset_time      # offset time relative to the base time\n" \
  "float32 x               # X axis, unit:m\n"                        \
  "float32 y               # Y axis, unit:m\n"                        \
  "float32 z               # Z axis, unit:m\n"                        \
  "uint8 reflectivity      # reflectivity, 0~255\n"                   \
  "uint8 tag               # livox tag\n"                             \
  "uint8 line              # laser number in lidar\n"                 \
  "\n"

namespace ros {
namespace message_traits {

template <>
struct IsMessage<livox_ros_driver::CustomPoint> : TrueType {};
template <>
struct IsFixedSize<livox_ros_driver::CustomPoint> : TrueType {};
template <>
struct MD5Sum<livox_ros_driver::CustomPoint> {
  static const char* value() { return "109a3cc548bb1f96626be89a5008bd6d"; }
  static const char* value(const livox_ros_driver::CustomPoint&) { return value(); }
  static const uint64_t static_value1 = 0x109a3cc548bb1f96ULL;
  static const uint64_t static_value2 = 0x626be89a5008bd6dULL;
};
template <>
struct DataType<livox_ros_driver::CustomPoint> {
  static const char* value() { return "livox_ros_driver/CustomPoint"; }
  static const char* value(const livox_ros_driver::CustomPoint&) { return value(); }
};
template <>
struct Definition<livox_ros_driver::CustomPoint> {
  static const char* value() { return OMNILIVO_LIVOX_CUSTOM_POINT_MSG; }
  static const char* value(const livox_ros_driver::CustomPoint&) { return value(); }
};

template <>
struct IsMessage<livox_ros_driver::CustomMsg> : TrueType {};
template <>
struct HasHeader<livox_ros_driver::CustomMsg> : TrueType {};
template <>
struct MD5Sum<livox_ros_driver::CustomMsg> {
  static const char* value() { return "e4d6829bdfe657cb6c21a746c86b21a6"; }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
  static const uint64_t static_value1 = 0xe4d6829bdfe657cbULL;
  static const uint64_t static_value2 = 0x6c21a746c86b21a6ULL;
};
template <>
struct DataType<livox_ros_driver::CustomMsg> {
  static const char* value() { return "livox_ros_driver/CustomMsg"; }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
};
template <>
struct Definition<livox_ros_driver::CustomMsg> {
  static const char* value() {
    return "# Livox publish pointcloud msg format.\n"
           "\n"
           "Header header             # ROS standard message header\n"
           "uint64 timebase           # The time of first point\n"
           "uint32 point_num          # Total number of pointclouds\n"
           "uint8  lidar_id           # Lidar device id number\n"
           "uint8[3]  rsvd            # Reserved use\n"
           "CustomPoint[] points      # Pointcloud data\n"
           "\n"
           "\n"
           "================================================================================\n"
           "MSG: std_msgs/Header\n"
           "# Standard metadata for higher-level stamped data types.\n"
           "# This is generally used to communicate timestamped data \n"
           "# in a particular coordinate frame.\n"
           "# \n"
           "# sequence ID: consecutively increasing ID \n"
           "uint32 seq\n"
           "#Two-integer timestamp that is expressed as:\n"
           "# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called "
           "'secs')\n"
           "# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called "
           "'nsecs')\n"
           "# time-handling sugar is provided by the client library\n"
           "time stamp\n"
           "#Frame this data is associated with\n"
           "string frame_id\n"
           "\n"
           "================================================================================\n"
           "MSG: livox_ros_driver/CustomPoint\n" OMNILIVO_LIVOX_CUSTOM_POINT_MSG;
  }
  static const char* value(const livox_ros_driver::CustomMsg&) { return value(); }
};

}  // namespace message_traits

namespace serialization {

template <>
struct Serializer<livox_ros_driver::CustomPoint> {
  template <typename Stream, typename T>
  inline static void allInOne(Stream& stream, T m) {
    stream.next(m.offset_time);
    stream.next(m.x);
    stream.next(m.y);
    stream.next(m.z);
    stream.next(m.reflectivity);
    stream.next(m.tag);
    stream.next(m.line);
  }
  ROS_DECLARE_ALLINONE_SERIALIZER
};

/// Written out (not allInOne) so that reading checks the point count against the bytes left
/// before allocating.
template <>
struct Serializer<livox_ros_driver::CustomMsg> {
  template <typename Stream>
  inline static void write(Stream& stream, const livox_ros_driver::CustomMsg& m) {
    stream.next(m.header);
    stream.next(m.timebase);
    stream.next(m.point_num);
    stream.next(m.lidar_id);
    stream.next(m.rsvd);
    stream.next(static_cast<uint32_t>(m.points.size()));
    for (const auto& p : m.points) stream.next(p);
  }

  template <typename Stream>
  inline static void read(Stream& stream, livox_ros_driver::CustomMsg& m) {
    stream.next(m.header);
    stream.next(m.timebase);
    stream.next(m.point_num);
    stream.next(m.lidar_id);
    stream.next(m.rsvd);
    uint32_t count = 0;
    stream.next(count);
    if (count > stream.getLength() / livox_ros_driver::kCustomPointSerializedSize) {
      throwStreamOverrun();
    }
    m.points.resize(count);
    for (auto& p : m.points) stream.next(p);
  }

  inline static uint32_t serializedLength(const livox_ros_driver::CustomMsg& m) {
    return serializationLength(m.header) + 8 + 4 + 1 + 3 + 4 +
           static_cast<uint32_t>(m.points.size()) * livox_ros_driver::kCustomPointSerializedSize;
  }
};

}  // namespace serialization
}  // namespace ros

#undef OMNILIVO_LIVOX_CUSTOM_POINT_MSG
