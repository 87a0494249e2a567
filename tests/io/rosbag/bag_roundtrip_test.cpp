// BagWriter -> BagReader round trips in C++, real and broken bag files, reader options.
#include <filesystem>
#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/io/rosbag/bag_writer.h"
#include "tests/io/rosbag/rosbag_test_util.h"
#include "tests/support/shared_data.h"

namespace omnilivo {
namespace {

using rosbag_test::makeFrame;
using rosbag_test::makeScan;
using rosbag_test::matEqual;
using rosbag_test::ScopedTempDir;

constexpr int64_t kT0 = 1700000000LL * 1000000000LL + 123456789;

struct LidarTopic {
  std::string topic;
  bool custom;  // CustomMsg, else PointCloud2 in `convention`
  PointTimeConvention convention;
  double time_tolerance_ns;
};

const std::vector<LidarTopic>& lidarTopics() {
  static const std::vector<LidarTopic> topics = {
      {"/livox/lidar", true, PointTimeConvention::kNone, 0},
      {"/livox/points", false, PointTimeConvention::kLivoxTimestampNs, 300},
      {"/ouster/points", false, PointTimeConvention::kOusterT, 0},
      {"/velodyne_points", false, PointTimeConvention::kVelodyneTime, 10},
      {"/hesai/pandar", false, PointTimeConvention::kHesaiTimestampS, 300},
      {"/generic/points", false, PointTimeConvention::kOffsetTimeNs, 0},
  };
  return topics;
}

/// What the sample bag holds, to compare against.
struct SampleBag {
  std::vector<ImuSample> imu;
  std::vector<CameraFrame> mono, rgb, png, jpeg;
  std::vector<LidarScan> scans;  // one per lidarTopics() entry
};

SampleBag writeSampleBag(const std::string& path, BagCompression compression) {
  SampleBag s;
  auto writer = BagWriter::open(path, {compression, 64 * 1024});
  EXPECT_TRUE(writer.ok()) << writer.error();
  for (int i = 0; i < 20; ++i) {
    ImuSample imu;
    imu.t_ns = kT0 + i * 5000000LL;
    imu.gyro_b = Eigen::Vector3d(0.01 * i, -0.02, 0.5);
    imu.accel_b = Eigen::Vector3d(0.1, 0.2 * i, 9.81);
    EXPECT_TRUE(writer->writeImu("/imu", imu).ok());
    s.imu.push_back(imu);
  }
  for (int k = 0; k < 2; ++k) {
    const int64_t t = kT0 + 50000000LL * k + 1000;
    s.mono.push_back(makeFrame(0, t, 40, 30, false));
    s.rgb.push_back(makeFrame(1, t, 40, 30, true));
    s.png.push_back(makeFrame(2, t, 40, 30, true));
    s.jpeg.push_back(makeFrame(3, t, 40, 30, false));
    EXPECT_TRUE(
        writer->writeImage("/cam0/image_raw", s.mono.back(), RawImageEncoding::kMono8).ok());
    EXPECT_TRUE(writer->writeImage("/cam1/image_raw", s.rgb.back(), RawImageEncoding::kRgb8).ok());
    EXPECT_TRUE(writer
                    ->writeCompressedImage("/cam2/image/compressed", s.png.back(),
                                           CompressedImageFormat::kPng)
                    .ok());
    EXPECT_TRUE(writer
                    ->writeCompressedImage("/cam3/image/compressed", s.jpeg.back(),
                                           CompressedImageFormat::kJpeg, 95)
                    .ok());
  }
  uint64_t seed = 1;
  for (const auto& lt : lidarTopics()) {
    LidarScan scan = makeScan(kT0 + 7000000, 300, seed++);
    const Status st = lt.custom ? writer->writeLivoxCustom(lt.topic, scan, 1)
                                : writer->writePointCloud2(lt.topic, scan, lt.convention);
    EXPECT_TRUE(st.ok()) << st.error();
    s.scans.push_back(scan);
  }
  EXPECT_TRUE(writer->close().ok());
  return s;
}

void expectScansEqual(const LidarScan& a, const LidarScan& b, double tol_ns) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].p_l, b.points[i].p_l) << i;
    EXPECT_EQ(a.points[i].intensity, b.points[i].intensity) << i;
    EXPECT_EQ(a.points[i].ring, b.points[i].ring) << i;
    const int64_t error_ns =
        (b.t_ns + b.points[i].t_offset_ns) - (a.t_ns + a.points[i].t_offset_ns);
    EXPECT_LE(std::abs(static_cast<double>(error_ns)), tol_ns) << i;
    EXPECT_GE(b.points[i].t_offset_ns, 0) << i;
  }
}

class BagRoundTrip : public testing::TestWithParam<BagCompression> {};

TEST_P(BagRoundTrip, EveryMessageKindReadsBackEqual) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/sample.bag";
  const SampleBag s = writeSampleBag(path, GetParam());

  auto reader = BagReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error();
  std::map<std::string, BagTopicInfo> topics;
  for (const auto& t : reader->topics()) topics[t.topic] = t;
  ASSERT_EQ(topics.size(), 5u + lidarTopics().size());
  EXPECT_EQ(topics["/imu"].datatype, "sensor_msgs/Imu");
  EXPECT_EQ(topics["/imu"].md5sum, "6a62c6daae103f4ff57a132d6f95cec2");
  EXPECT_EQ(topics["/imu"].message_count, 20u);
  EXPECT_EQ(topics["/cam2/image/compressed"].datatype, "sensor_msgs/CompressedImage");
  EXPECT_EQ(topics["/livox/lidar"].datatype, "livox_ros_driver/CustomMsg");
  EXPECT_EQ(topics["/livox/lidar"].md5sum, "e4d6829bdfe657cb6c21a746c86b21a6");
  EXPECT_EQ(topics["/livox/lidar"].kind, BagMessageKind::kLivoxCustom);
  EXPECT_EQ(topics["/ouster/points"].datatype, "sensor_msgs/PointCloud2");
  EXPECT_EQ(reader->begin_ns(), kT0);

  BagReadOptions options;
  options.camera_ids = {{"/cam0/image_raw", 0},
                        {"/cam1/image_raw", 1},
                        {"/cam2/image/compressed", 2},
                        {"/cam3/image/compressed", 3}};
  BagReadStats stats;
  auto messages = reader->readAll(options, &stats);
  ASSERT_TRUE(messages.ok()) << messages.error();
  EXPECT_EQ(stats.skipped_malformed(), 0u);
  EXPECT_EQ(stats.skipped_unsupported(), 0u);
  EXPECT_EQ(stats.decoded(), 20u + 8 + lidarTopics().size());

  std::vector<ImuSample> imu;
  std::map<std::string, std::vector<CameraFrame>> frames;
  std::map<std::string, LidarScan> scans;
  int64_t last_t = 0;
  for (const auto& m : *messages) {
    EXPECT_GE(m.t_bag_ns, last_t) << "not in time order";
    last_t = m.t_bag_ns;
    if (auto* p = std::get_if<ImuSample>(&m.measurement)) imu.push_back(*p);
    if (auto* p = std::get_if<CameraFrame>(&m.measurement)) frames[m.topic].push_back(*p);
    if (auto* p = std::get_if<LidarScan>(&m.measurement)) scans[m.topic] = *p;
  }
  ASSERT_EQ(imu.size(), s.imu.size());
  for (size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(imu[i].t_ns, s.imu[i].t_ns);
    EXPECT_EQ(imu[i].gyro_b, s.imu[i].gyro_b);
    EXPECT_EQ(imu[i].accel_b, s.imu[i].accel_b);
  }
  ASSERT_EQ(frames["/cam0/image_raw"].size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const auto& mono = frames["/cam0/image_raw"][k];
    EXPECT_EQ(mono.cam_id, 0);
    EXPECT_EQ(mono.t_ns, s.mono[k].t_ns);
    EXPECT_TRUE(matEqual(mono.gray, s.mono[k].gray));
    EXPECT_TRUE(mono.rgb.empty());
    const auto& rgb = frames["/cam1/image_raw"][k];
    EXPECT_EQ(rgb.cam_id, 1);
    EXPECT_TRUE(matEqual(rgb.rgb, s.rgb[k].rgb));
    EXPECT_TRUE(matEqual(rgb.gray, s.rgb[k].gray));
    const auto& png = frames["/cam2/image/compressed"][k];
    EXPECT_EQ(png.cam_id, 2);
    EXPECT_TRUE(matEqual(png.rgb, s.png[k].rgb));
    const auto& jpeg = frames["/cam3/image/compressed"][k];
    EXPECT_EQ(jpeg.cam_id, 3);
    EXPECT_EQ(jpeg.t_ns, s.jpeg[k].t_ns);
    ASSERT_EQ(jpeg.gray.size(), s.jpeg[k].gray.size());
    EXPECT_LT(cv::norm(jpeg.gray, s.jpeg[k].gray, cv::NORM_L1) / jpeg.gray.total(), 3.0);
  }
  for (size_t i = 0; i < lidarTopics().size(); ++i) {
    SCOPED_TRACE(lidarTopics()[i].topic);
    ASSERT_TRUE(scans.count(lidarTopics()[i].topic));
    expectScansEqual(s.scans[i], scans[lidarTopics()[i].topic], lidarTopics()[i].time_tolerance_ns);
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, BagRoundTrip,
                         testing::Values(BagCompression::kNone, BagCompression::kBz2,
                                         BagCompression::kLz4));

TEST(BagReader, TfExampleBagListsAndSkipsItsTopics) {
  if (!test_shared::present("tf_example.bag")) {
    GTEST_SKIP() << test_shared::skipMessage("tf_example.bag");
  }
  const std::string path = test_shared::path("tf_example.bag");
  auto reader = BagReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error();
  ASSERT_EQ(reader->topics().size(), 2u);
  std::map<std::string, BagTopicInfo> topics;
  for (const auto& t : reader->topics()) topics[t.topic] = t;
  for (const char* name : {"/tf", "/tf_static"}) {
    ASSERT_TRUE(topics.count(name)) << name;
    EXPECT_EQ(topics[name].datatype, "tf2_msgs/TFMessage");
    EXPECT_EQ(topics[name].md5sum, "94810edda583a504dfda3829e70d7eec");
    EXPECT_FALSE(topics[name].kind.has_value());
    EXPECT_FALSE(topics[name].not_decoded_reason.empty());
  }
  EXPECT_EQ(topics["/tf"].message_count, 517u);
  EXPECT_EQ(topics["/tf_static"].message_count, 1u);

  BagReadStats stats;
  auto messages = reader->readAll({}, &stats);
  ASSERT_TRUE(messages.ok()) << messages.error();
  EXPECT_TRUE(messages->empty());
  EXPECT_EQ(stats.topics["/tf"].skipped_unsupported, 517u);
  EXPECT_EQ(stats.topics["/tf_static"].skipped_unsupported, 1u);
  EXPECT_EQ(stats.skipped_malformed(), 0u);
}

TEST(BagReader, MissingGarbageAndTruncatedFilesAreErrorsNamingTheFile) {
  const ScopedTempDir tmp;
  const std::string& dir = tmp.path();
  auto missing = BagReader::open(dir + "/nope.bag");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find(dir + "/nope.bag"), std::string::npos) << missing.error();

  const std::string garbage = dir + "/garbage.bag";
  std::ofstream(garbage) << "this is not a bag file at all\n";
  auto g = BagReader::open(garbage);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().find(garbage), std::string::npos) << g.error();

  const std::string empty = dir + "/empty.bag";
  std::ofstream(empty).close();
  auto e = BagReader::open(empty);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().find(empty), std::string::npos) << e.error();

  // Truncations of a valid bag at several lengths: each fails to open, or (when only message
  // data is cut) fails while reading; never a crash, always the file's name.
  const std::string full = dir + "/full.bag";
  writeSampleBag(full, BagCompression::kLz4);
  const auto size = std::filesystem::file_size(full);
  std::ifstream in(full, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (double fraction : {0.01, 0.3, 0.5, 0.9, 0.999}) {
    const std::string cut = dir + "/cut.bag";
    std::ofstream(cut, std::ios::binary)
        .write(bytes.data(), static_cast<std::streamsize>(size * fraction));
    auto r = BagReader::open(cut);
    if (r.ok()) {
      auto all = r->readAll();
      ASSERT_FALSE(all.ok()) << "truncated to " << fraction << " read without error";
      EXPECT_NE(all.error().find(cut), std::string::npos) << all.error();
    } else {
      EXPECT_NE(r.error().find(cut), std::string::npos) << r.error();
    }
  }
}

TEST(BagReader, CorruptRecordHeaderIsAnErrorNotACrash) {
  // rosbag_storage itself would read past its buffer here (ros::Header::parse trusts lengths).
  const ScopedTempDir tmp;
  const std::string& dir = tmp.path();
  const std::string path = dir + "/sample.bag";
  writeSampleBag(path, BagCompression::kBz2);
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  const uint32_t huge_field = 983049;
  f.seekp(13 + 4);  // version line, bag header's header_len, then its first field length
  f.write(reinterpret_cast<const char*>(&huge_field), 4);
  f.close();
  auto r = BagReader::open(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find(path), std::string::npos) << r.error();
  EXPECT_NE(r.error().find("corrupt"), std::string::npos) << r.error();
}

TEST(BagReader, RandomlyCorruptedBagsNeverCrash) {
  const ScopedTempDir tmp;
  const std::string& dir = tmp.path();
  std::mt19937_64 rng(20240611);
  int opened = 0, detected = 0;  // detected: open or read failed, or messages were skipped
  for (BagCompression c : {BagCompression::kNone, BagCompression::kLz4, BagCompression::kBz2}) {
    const std::string clean = dir + "/clean.bag";
    writeSampleBag(clean, c);
    std::ifstream in(clean, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    for (int trial = 0; trial < 30; ++trial) {
      std::string corrupt = bytes;
      const int flips = std::uniform_int_distribution<int>(1, 4)(rng);
      for (int i = 0; i < flips; ++i) {
        corrupt[std::uniform_int_distribution<size_t>(0, corrupt.size() - 1)(rng)] =
            static_cast<char>(std::uniform_int_distribution<int>(0, 255)(rng));
      }
      const std::string path = dir + "/corrupt.bag";
      std::ofstream(path, std::ios::binary).write(corrupt.data(), corrupt.size());
      auto reader = BagReader::open(path);
      if (!reader.ok()) {
        ++detected;
        EXPECT_NE(reader.error().find(path), std::string::npos) << reader.error();
        continue;
      }
      ++opened;
      BagReadOptions options;
      options.log = [](const std::string&) {};
      BagReadStats stats;
      auto all = reader->readAll(options, &stats);  // ok (maybe with skips) or an error
      if (!all.ok()) {
        EXPECT_NE(all.error().find(path), std::string::npos) << all.error();
      }
      if (!all.ok() || stats.skipped_malformed() > 0) ++detected;
    }
  }
  EXPECT_GT(opened, 0);
  EXPECT_GT(detected, 0);
}

TEST(BagReader, MalformedPointCloudsAreCountedSkips) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/bad_clouds.bag";
  {
    // Written with rosbag directly: BagWriter never produces such clouds.
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    auto enc = encodePointCloud2(makeScan(kT0, 10, 7), PointTimeConvention::kOusterT);
    ASSERT_TRUE(enc.ok());
    sensor_msgs::PointCloud2 good;
    good.header.stamp = ros::Time(1700000000, 0);
    good.height = 1, good.width = enc->layout.width;
    for (const auto& f : enc->layout.fields) {
      sensor_msgs::PointField pf;
      pf.name = f.name, pf.offset = f.offset, pf.datatype = f.datatype, pf.count = 1;
      good.fields.push_back(pf);
    }
    good.point_step = enc->layout.point_step, good.row_step = enc->layout.row_step;
    good.data = enc->data;
    auto bad_offset = good;
    bad_offset.fields[0].offset = good.point_step - 2;  // x float32 past the point
    auto bad_row_step = good;
    bad_row_step.row_step = good.row_step - 1;
    auto bad_size = good;
    bad_size.data.resize(good.data.size() / 2);
    const ros::Time t(1700000000, 0);
    bag.write("/points", t, good);
    bag.write("/points", t + ros::Duration(0.1), bad_offset);
    bag.write("/points", t + ros::Duration(0.2), bad_row_step);
    bag.write("/points", t + ros::Duration(0.3), bad_size);
    bag.write("/points", t + ros::Duration(0.4), good);
    bag.close();
  }
  auto reader = BagReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error();
  BagReadOptions options;
  std::vector<std::string> log;
  options.log = [&](const std::string& line) { log.push_back(line); };
  BagReadStats stats;
  auto messages = reader->readAll(options, &stats);
  ASSERT_TRUE(messages.ok()) << messages.error();
  EXPECT_EQ(messages->size(), 2u);
  EXPECT_EQ(stats.topics["/points"].decoded, 2u);
  EXPECT_EQ(stats.topics["/points"].skipped_malformed, 3u);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_NE(log[0].find("'x'"), std::string::npos) << log[0];
  EXPECT_NE(log[1].find("row_step"), std::string::npos) << log[1];
  EXPECT_NE(log[2].find("data size"), std::string::npos) << log[2];
  EXPECT_NE(log[0].find(path), std::string::npos) << log[0];
}

TEST(BagWriter, RejectsWhatABagCannotHold) {
  const ScopedTempDir tmp;
  const std::string& dir = tmp.path();
  auto writer = BagWriter::open(dir + "/w.bag");
  ASSERT_TRUE(writer.ok()) << writer.error();
  ImuSample imu;
  imu.t_ns = 0;  // rosbag refuses record times below 1 ns
  EXPECT_FALSE(writer->writeImu("/imu", imu).ok());
  imu.t_ns = -5;
  EXPECT_FALSE(writer->writeImu("/imu", imu).ok());
  imu.t_ns = kT0;
  EXPECT_TRUE(writer->writeImu("/imu", imu).ok());
  const Status mixed = writer->writeImage("/imu", makeFrame(0, kT0, 4, 4, false));
  ASSERT_FALSE(mixed.ok());
  EXPECT_NE(mixed.error().find("sensor_msgs/Imu"), std::string::npos) << mixed.error();
  EXPECT_FALSE(writer->writeImage("/cam", CameraFrame{}).ok());  // empty image
  LidarScan scan = makeScan(kT0, 3, 1);
  scan.points[1].t_offset_ns = -1;
  EXPECT_FALSE(writer->writeLivoxCustom("/livox/lidar", scan).ok());
  EXPECT_TRUE(writer->writeLidar("/velodyne", scan, LidarType::kVelodyne).ok());
  EXPECT_TRUE(writer->close().ok());
  EXPECT_FALSE(writer->writeImu("/imu", imu).ok());  // closed

  auto bad_dir = BagWriter::open(dir + "/no/such/dir/w.bag");
  ASSERT_FALSE(bad_dir.ok());
  EXPECT_NE(bad_dir.error().find("no/such/dir"), std::string::npos) << bad_dir.error();

  auto reader = BagReader::open(dir + "/w.bag");
  ASSERT_TRUE(reader.ok()) << reader.error();
  EXPECT_EQ(reader->topics().size(), 2u);  // /imu and /velodyne only
}

TEST(BagReader, OptionsSelectTopicsTimesAndCameraIds) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/sample.bag";
  writeSampleBag(path, BagCompression::kNone);
  auto reader = BagReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error();

  BagReadOptions options;
  options.topics = {"/imu", "/cam3/image/compressed", "/cam1/image_raw"};
  options.camera_ids = {{"/cam3/image/compressed", 7}};
  options.t_end_ns = kT0 + 20000000;  // IMU samples 0..4, first images
  auto messages = reader->readAll(options);
  ASSERT_TRUE(messages.ok()) << messages.error();
  int imu = 0;
  std::map<std::string, int> cam_ids;
  for (const auto& m : *messages) {
    EXPECT_LE(m.t_bag_ns, kT0 + 20000000);
    if (m.kind == BagMessageKind::kImu) ++imu;
    if (auto* f = std::get_if<CameraFrame>(&m.measurement)) cam_ids[m.topic] = f->cam_id;
    EXPECT_TRUE(m.topic == "/imu" || m.topic == "/cam3/image/compressed" ||
                m.topic == "/cam1/image_raw")
        << m.topic;
  }
  EXPECT_EQ(imu, 5);
  EXPECT_EQ(cam_ids["/cam3/image/compressed"], 7);
  EXPECT_EQ(cam_ids["/cam1/image_raw"], 8);  // next free id

  options = {};
  options.topics = {"/imu", "/typo"};
  auto missing = reader->read(options);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("/typo"), std::string::npos) << missing.error();

  RigCalib rig;
  rig.imu.topic = "/imu";
  rig.lidar.topic = "/livox/lidar";
  rig.cameras.resize(2);
  rig.cameras[0].topic = "/cam2/image/compressed";
  rig.cameras[1].topic = "/cam0/image_raw";
  auto from_rig = reader->readAll(readOptionsForRig(rig));
  ASSERT_TRUE(from_rig.ok()) << from_rig.error();
  std::map<std::string, int> counts;
  for (const auto& m : *from_rig) {
    ++counts[m.topic];
    if (auto* f = std::get_if<CameraFrame>(&m.measurement)) {
      EXPECT_EQ(f->cam_id, m.topic == "/cam2/image/compressed" ? 0 : 1);
    }
  }
  EXPECT_EQ(counts.size(), 4u);
  EXPECT_EQ(counts["/livox/lidar"], 1);

  // A stream outlives its reader.
  std::optional<BagMessageStream> stream;
  {
    auto r2 = BagReader::open(path);
    ASSERT_TRUE(r2.ok());
    auto s2 = r2->read();
    ASSERT_TRUE(s2.ok());
    stream.emplace(std::move(s2).value());
  }
  int n = 0;
  while (stream->next()) ++n;
  EXPECT_FALSE(stream->failed()) << stream->error();
  EXPECT_EQ(n, 20 + 8 + static_cast<int>(lidarTopics().size()));
}

}  // namespace
}  // namespace omnilivo
