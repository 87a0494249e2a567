// rosbag_storage 1.15 facts this writer relies on (checked on Debian 12):
//  - Bag::write(topic, time, msg) throws BagException for time < ros::TIME_MIN (1 ns), so t_ns 0
//    cannot be a record time; we reject t_ns < 1 up front.
//  - Without a connection header, connections are keyed by topic alone: a second message type on
//    the same topic would silently be recorded under the first type's connection, so the writer
//    refuses it.
//  - The connection's type, md5sum and message_definition come from ros::message_traits of the
//    message (livox_custom_msg.h supplies them for CustomMsg).
//  - Compression is chosen per chunk with Bag::setCompression (Uncompressed, BZ2, LZ4); the
//    index is written by Bag::close(), and a bag not closed is unindexed (unreadable without
//    `rosbag reindex`).
#include "estimator/io/rosbag/bag_writer.h"

#include <cmath>
#include <map>

#include <rosbag/bag.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/PointCloud2.h>

#include "estimator/io/rosbag/livox_custom_msg.h"
#include "estimator/io/rosbag/ros_time.h"

namespace omnilivo {

using rosbag_time::toRosTime;

struct BagWriter::Impl {
  std::string path;
  rosbag::Bag bag;
  bool open = false;
  std::map<std::string, std::string> topic_types;
  std::map<std::string, uint32_t> seq;

  Error fail(const std::string& topic, const std::string& what) const {
    return Error{"writing ROS bag '" + path + "', topic '" + topic + "': " + what};
  }

  template <class Msg>
  Status write(const std::string& topic, int64_t t_ns, const std::string& frame_id, Msg& msg) {
    if (!open) return fail(topic, "the bag is closed");
    if (topic.empty()) return fail(topic, "empty topic name");
    const auto stamp = toRosTime(t_ns);
    if (!stamp || t_ns < 1) {
      return fail(topic, "time " + std::to_string(t_ns) +
                             " ns is outside what a ROS1 bag record can hold [1 ns, 2^32 s)");
    }
    const std::string type = ros::message_traits::DataType<Msg>::value();
    const auto [it, inserted] = topic_types.emplace(topic, type);
    if (!inserted && it->second != type) {
      return fail(topic, "already holds " + it->second + ", cannot also write " + type);
    }
    msg.header.stamp = *stamp;
    msg.header.frame_id = frame_id;
    msg.header.seq = seq[topic]++;
    try {
      bag.write(topic, *stamp, msg);
    } catch (const std::exception& e) {
      return fail(topic, e.what());
    }
    return Status::success();
  }
};

BagWriter::BagWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
BagWriter::BagWriter(BagWriter&&) noexcept = default;
BagWriter& BagWriter::operator=(BagWriter&&) noexcept = default;
BagWriter::~BagWriter() {
  if (impl_) (void)close();
}

Result<BagWriter> BagWriter::open(const std::string& path, const BagWriterOptions& options) {
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  try {
    impl->bag.open(path, rosbag::bagmode::Write);
    switch (options.compression) {
      case BagCompression::kNone:
        impl->bag.setCompression(rosbag::compression::Uncompressed);
        break;
      case BagCompression::kBz2:
        impl->bag.setCompression(rosbag::compression::BZ2);
        break;
      case BagCompression::kLz4:
        impl->bag.setCompression(rosbag::compression::LZ4);
        break;
    }
    impl->bag.setChunkThreshold(options.chunk_threshold_bytes);
  } catch (const std::exception& e) {
    return Error{"cannot create ROS bag '" + path + "': " + e.what()};
  }
  impl->open = true;
  return BagWriter(std::move(impl));
}

Status BagWriter::close() {
  if (!impl_ || !impl_->open) return Status::success();
  impl_->open = false;
  try {
    impl_->bag.close();
  } catch (const std::exception& e) {
    return Error{"closing ROS bag '" + impl_->path + "': " + e.what()};
  }
  return Status::success();
}

Status BagWriter::writeImu(const std::string& topic, const ImuSample& imu,
                           const std::string& frame_id) {
  if (!imu.gyro_b.allFinite() || !imu.accel_b.allFinite()) {
    return impl_->fail(topic, "non-finite IMU sample at t=" + std::to_string(imu.t_ns));
  }
  sensor_msgs::Imu msg;
  msg.orientation.w = 1.0;
  msg.orientation_covariance[0] = -1.0;  // REP 145: no orientation estimate
  msg.angular_velocity.x = imu.gyro_b.x();
  msg.angular_velocity.y = imu.gyro_b.y();
  msg.angular_velocity.z = imu.gyro_b.z();
  msg.linear_acceleration.x = imu.accel_b.x();
  msg.linear_acceleration.y = imu.accel_b.y();
  msg.linear_acceleration.z = imu.accel_b.z();
  return impl_->write(topic, imu.t_ns, frame_id, msg);
}

Status BagWriter::writeImage(const std::string& topic, const CameraFrame& frame,
                             RawImageEncoding encoding, const std::string& frame_id) {
  auto raw = encodeRawImage(frame, encoding);
  if (!raw.ok()) return impl_->fail(topic, raw.error());
  sensor_msgs::Image msg;
  msg.height = raw->height;
  msg.width = raw->width;
  msg.encoding = raw->encoding;
  msg.is_bigendian = 0;
  msg.step = raw->step;
  msg.data = std::move(raw->data);
  return impl_->write(topic, frame.t_ns, frame_id, msg);
}

Status BagWriter::writeCompressedImage(const std::string& topic, const CameraFrame& frame,
                                       CompressedImageFormat format, int jpeg_quality,
                                       const std::string& frame_id) {
  auto compressed = encodeCompressedImage(frame, format, jpeg_quality);
  if (!compressed.ok()) return impl_->fail(topic, compressed.error());
  sensor_msgs::CompressedImage msg;
  msg.format = compressed->format;
  msg.data = std::move(compressed->data);
  return impl_->write(topic, frame.t_ns, frame_id, msg);
}

Status BagWriter::writePointCloud2(const std::string& topic, const LidarScan& scan,
                                   PointTimeConvention convention, const std::string& frame_id) {
  auto cloud = encodePointCloud2(scan, convention);
  if (!cloud.ok()) return impl_->fail(topic, cloud.error());
  sensor_msgs::PointCloud2 msg;
  msg.height = cloud->layout.height;
  msg.width = cloud->layout.width;
  for (const auto& f : cloud->layout.fields) {
    sensor_msgs::PointField field;
    field.name = f.name;
    field.offset = f.offset;
    field.datatype = f.datatype;
    field.count = f.count;
    msg.fields.push_back(field);
  }
  msg.is_bigendian = cloud->layout.is_bigendian;
  msg.point_step = cloud->layout.point_step;
  msg.row_step = cloud->layout.row_step;
  msg.is_dense = cloud->layout.is_dense;
  msg.data = std::move(cloud->data);
  return impl_->write(topic, cloud->stamp_ns, frame_id, msg);
}

Status BagWriter::writeLivoxCustom(const std::string& topic, const LidarScan& scan,
                                   uint8_t lidar_id, const std::string& frame_id) {
  livox_ros_driver::CustomMsg msg;
  msg.timebase = static_cast<uint64_t>(std::max<int64_t>(scan.t_ns, 0));
  msg.point_num = static_cast<uint32_t>(scan.points.size());
  msg.lidar_id = lidar_id;
  msg.points.reserve(scan.points.size());
  for (size_t i = 0; i < scan.points.size(); ++i) {
    const LidarPoint& p = scan.points[i];
    if (!p.p_l.allFinite() || !std::isfinite(p.intensity)) {
      return impl_->fail(topic, "point " + std::to_string(i) + " is not finite");
    }
    if (p.t_offset_ns < 0 || p.t_offset_ns > static_cast<int64_t>(UINT32_MAX)) {
      return impl_->fail(topic, "point " + std::to_string(i) + " t_offset_ns " +
                                    std::to_string(p.t_offset_ns) +
                                    " does not fit CustomPoint::offset_time (uint32 ns)");
    }
    livox_ros_driver::CustomPoint q;
    q.offset_time = static_cast<uint32_t>(p.t_offset_ns);
    q.x = p.p_l.x();
    q.y = p.p_l.y();
    q.z = p.p_l.z();
    q.reflectivity = static_cast<uint8_t>(std::lround(std::clamp(p.intensity, 0.f, 255.f)));
    q.line = p.ring;
    msg.points.push_back(q);
  }
  return impl_->write(topic, scan.t_ns, frame_id, msg);
}

Status BagWriter::writeLidar(const std::string& topic, const LidarScan& scan, LidarType type,
                             const std::string& frame_id) {
  if (type == LidarType::kLivoxCustom) return writeLivoxCustom(topic, scan, 0, frame_id);
  return writePointCloud2(topic, scan, pointCloud2ConventionFor(type), frame_id);
}

}  // namespace omnilivo
