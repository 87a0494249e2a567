// Cross-checks against an independent implementation: Debian's python3-rosbag reads the bags
// BagWriter writes (topics, types, md5sums, counts, values, CustomMsg through rosbag's dynamic
// message classes built from our definition text), and BagReader reads bags python writes.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/io/rosbag/bag_writer.h"
#include "tests/io/rosbag/rosbag_test_util.h"

namespace omnilivo {
namespace {

using nlohmann::json;
using rosbag_test::makeFrame;
using rosbag_test::makeScan;
using rosbag_test::runBagTool;
using rosbag_test::ScopedTempDir;

constexpr int64_t kInteropT0 = 1700000000LL * 1000000000LL + 5000;

json runJson(const std::string& args) {
  const auto r = runBagTool(args);
  EXPECT_EQ(r.exit_code, 0) << "bag_tool.py " << args << " failed:\n" << r.output;
  try {
    return json::parse(r.output);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "bag_tool.py printed no JSON: " << e.what() << "\n" << r.output;
    return json::object();
  }
}

class PythonReadsOurBag : public testing::TestWithParam<BagCompression> {};

TEST_P(PythonReadsOurBag, TopicsTypesMd5sCountsAndValues) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/ours.bag";
  LidarScan custom = makeScan(kInteropT0 + 1000, 50, 11);
  LidarScan ouster = makeScan(kInteropT0 + 2000, 40, 12);
  LidarScan livox = makeScan(kInteropT0 + 3000, 30, 13);
  const CameraFrame mono = makeFrame(0, kInteropT0 + 4000, 16, 8, false);
  const CameraFrame rgb = makeFrame(1, kInteropT0 + 4000, 16, 8, true);
  {
    auto w = BagWriter::open(path, {GetParam()});
    ASSERT_TRUE(w.ok()) << w.error();
    for (int i = 0; i < 3; ++i) {
      ImuSample imu;
      imu.t_ns = kInteropT0 + i * 5000000LL;
      imu.gyro_b = Eigen::Vector3d(0.5, -0.25, 0.125 * i);
      imu.accel_b = Eigen::Vector3d(0.0, 1.0, 9.80665);
      ASSERT_TRUE(w->writeImu("/livox/imu", imu).ok());
    }
    ASSERT_TRUE(w->writeLivoxCustom("/livox/lidar", custom, 5).ok());
    ASSERT_TRUE(w->writeLidar("/os_cloud_node/points", ouster, LidarType::kOuster).ok());
    ASSERT_TRUE(w->writeLidar("/livox/points", livox, LidarType::kLivoxPointCloud2).ok());
    ASSERT_TRUE(w->writeImage("/cam0/image", mono, RawImageEncoding::kMono8).ok());
    ASSERT_TRUE(w->writeImage("/cam1/image", rgb, RawImageEncoding::kRgb8).ok());
    ASSERT_TRUE(
        w->writeCompressedImage("/cam0/image/compressed", mono, CompressedImageFormat::kJpeg).ok());
    ASSERT_TRUE(
        w->writeCompressedImage("/cam1/image/compressed", rgb, CompressedImageFormat::kPng).ok());
    ASSERT_TRUE(w->close().ok());
  }
  const json d = runJson("dump '" + path + "'");
  ASSERT_TRUE(d.contains("topics"));
  const json& t = d["topics"];
  const std::map<std::string, std::pair<std::string, std::string>> expected = {
      {"/livox/imu", {"sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2"}},
      {"/livox/lidar", {"livox_ros_driver/CustomMsg", "e4d6829bdfe657cb6c21a746c86b21a6"}},
      {"/os_cloud_node/points", {"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181"}},
      {"/livox/points", {"sensor_msgs/PointCloud2", "1158d486dd51d683ce2f1be655c3c181"}},
      {"/cam0/image", {"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743"}},
      {"/cam1/image", {"sensor_msgs/Image", "060021388200f6f0f447d0fcd9c64743"}},
      {"/cam0/image/compressed",
       {"sensor_msgs/CompressedImage", "8f7a12909da2c9d3332d540a0977563f"}},
      {"/cam1/image/compressed",
       {"sensor_msgs/CompressedImage", "8f7a12909da2c9d3332d540a0977563f"}},
  };
  ASSERT_EQ(t.size(), expected.size()) << t.dump(1);
  for (const auto& [topic, type_md5] : expected) {
    SCOPED_TRACE(topic);
    ASSERT_TRUE(t.contains(topic));
    EXPECT_EQ(t[topic]["type"], type_md5.first);
    EXPECT_EQ(t[topic]["md5"], type_md5.second);
    // genpy's md5 of the stored definition text: the definition really is that message.
    EXPECT_EQ(t[topic]["definition_md5"], type_md5.second);
    EXPECT_EQ(t[topic]["count"], topic == "/livox/imu" ? 3 : 1);
    ASSERT_TRUE(t[topic].contains("first"));
  }

  const json& imu = t["/livox/imu"]["first"];
  EXPECT_EQ(imu["stamp_ns"].get<int64_t>(), kInteropT0);
  EXPECT_EQ(imu["gyro"][1].get<double>(), -0.25);
  EXPECT_EQ(imu["accel"][2].get<double>(), 9.80665);
  EXPECT_EQ(imu["orientation_covariance0"].get<double>(), -1.0);

  const json& cm = t["/livox/lidar"]["first"];
  EXPECT_EQ(cm["timebase"].get<int64_t>(), custom.t_ns);
  EXPECT_EQ(cm["stamp_ns"].get<int64_t>(), custom.t_ns);
  EXPECT_EQ(cm["point_num"], 50);
  EXPECT_EQ(cm["num_points"], 50);
  EXPECT_EQ(cm["lidar_id"], 5);
  const json& p0 = cm["first_point"];
  EXPECT_EQ(p0["offset_time"].get<int64_t>(), custom.points[0].t_offset_ns);
  EXPECT_EQ(p0["x"].get<float>(), custom.points[0].p_l.x());
  EXPECT_EQ(p0["z"].get<float>(), custom.points[0].p_l.z());
  EXPECT_EQ(p0["reflectivity"].get<int>(), static_cast<int>(custom.points[0].intensity));
  EXPECT_EQ(p0["line"].get<int>(), custom.points[0].ring);

  const json& os = t["/os_cloud_node/points"]["first"];
  EXPECT_EQ(os["width"], 40);
  EXPECT_EQ(os["point_step"], 48);
  EXPECT_EQ(os["first_point"]["t"].get<int64_t>(), ouster.points[0].t_offset_ns);
  EXPECT_EQ(os["first_point"]["y"].get<float>(), ouster.points[0].p_l.y());
  EXPECT_EQ(os["first_point"]["ring"].get<int>(), ouster.points[0].ring);

  const json& lv = t["/livox/points"]["first"];
  EXPECT_EQ(lv["point_step"], 26);
  EXPECT_NEAR(lv["first_point"]["timestamp"].get<double>(),
              static_cast<double>(livox.t_ns + livox.points[0].t_offset_ns), 256.0);

  const json& m0 = t["/cam0/image"]["first"];
  EXPECT_EQ(m0["encoding"], "mono8");
  EXPECT_EQ(m0["width"], 16);
  EXPECT_EQ(m0["height"], 8);
  EXPECT_EQ(m0["first_bytes"][1].get<int>(), mono.gray.at<uint8_t>(0, 1));
  EXPECT_EQ(m0["data_sum"].get<int64_t>(), static_cast<int64_t>(cv::sum(mono.gray)[0]));
  const json& m1 = t["/cam1/image"]["first"];
  EXPECT_EQ(m1["encoding"], "rgb8");
  EXPECT_EQ(m1["step"], 48);
  EXPECT_EQ(m1["first_bytes"][3].get<int>(), rgb.rgb.at<cv::Vec3b>(0, 1)[0]);
  const json& j = t["/cam0/image/compressed"]["first"];
  EXPECT_EQ(j["magic"][0], 0xFF);
  EXPECT_EQ(j["magic"][1], 0xD8);
  const json& png = t["/cam1/image/compressed"]["first"];
  EXPECT_EQ(png["magic"][1], 'P');
  EXPECT_NE(png["format"].get<std::string>().find("png"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Compressions, PythonReadsOurBag,
                         testing::Values(BagCompression::kNone, BagCompression::kBz2,
                                         BagCompression::kLz4));

class WeReadPythonsBag : public testing::TestWithParam<std::string> {};

TEST_P(WeReadPythonsBag, EveryKindDecodesAndBadOnesAreSkips) {
  const ScopedTempDir tmp;
  const std::string path = tmp.path() + "/python.bag";
  const json w = runJson("write '" + path + "' " + GetParam());
  ASSERT_TRUE(w.contains("clouds"));
  auto reader = BagReader::open(path);
  ASSERT_TRUE(reader.ok()) << reader.error();
  std::map<std::string, BagTopicInfo> topics;
  for (const auto& info : reader->topics()) topics[info.topic] = info;
  EXPECT_EQ(topics["/livox/lidar"].datatype, "livox_ros_driver/CustomMsg");
  EXPECT_EQ(topics["/livox/lidar"].md5sum, "e4d6829bdfe657cb6c21a746c86b21a6");
  EXPECT_EQ(topics["/chatter"].datatype, "std_msgs/String");
  EXPECT_FALSE(topics["/chatter"].kind.has_value());
  EXPECT_EQ(topics["/bad/points"].message_count, 2u);

  BagReadOptions options;
  std::vector<std::string> log;
  options.log = [&](const std::string& line) { log.push_back(line); };
  options.camera_ids = {{"/cam0/image", 0}, {"/cam1/image", 1}, {"/cam2/image", 2}};
  BagReadStats stats;
  auto messages = reader->readAll(options, &stats);
  ASSERT_TRUE(messages.ok()) << messages.error();

  EXPECT_EQ(stats.topics["/chatter"].skipped_unsupported, 1u);
  EXPECT_EQ(stats.topics["/bad/points"].skipped_malformed, 2u);
  EXPECT_EQ(stats.topics["/cam2/image"].skipped_malformed, 1u);  // bayer_rggb8
  EXPECT_NE(stats.topics["/cam2/image"].first_error.find("bayer_rggb8"), std::string::npos);
  EXPECT_EQ(log.size(), 3u);

  std::map<std::string, std::vector<const BagMessage*>> by_topic;
  for (const auto& m : *messages) by_topic[m.topic].push_back(&m);

  ASSERT_EQ(by_topic["/imu"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const auto& imu = std::get<ImuSample>(by_topic["/imu"][i]->measurement);
    const json& e = w["imu"][i];
    EXPECT_EQ(imu.t_ns, e["t_ns"].get<int64_t>());
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(imu.gyro_b[k], e["gyro"][k].get<double>());
      EXPECT_EQ(imu.accel_b[k], e["accel"][k].get<double>());
    }
  }

  ASSERT_EQ(by_topic["/cam0/image"].size(), 1u);
  const auto& mono = std::get<CameraFrame>(by_topic["/cam0/image"][0]->measurement);
  EXPECT_EQ(mono.gray.cols, 4);
  EXPECT_EQ(mono.gray.rows, 3);
  EXPECT_EQ(mono.gray.at<uint8_t>(2, 3), 21);
  EXPECT_EQ(mono.t_ns, w["t0"].get<int64_t>() + 1000000);
  const auto& bgr = std::get<CameraFrame>(by_topic["/cam1/image"][0]->measurement);
  EXPECT_EQ(bgr.cam_id, 1);
  EXPECT_EQ(bgr.rgb.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));  // BGR (255,0,0) is blue
  EXPECT_EQ(bgr.rgb.at<cv::Vec3b>(1, 1), cv::Vec3b(30, 20, 10));

  const json& c = w["clouds"];
  const int64_t stamp = c["stamp"].get<int64_t>();
  for (const char* topic : {"/ouster/points", "/ouster_be/points", "/velodyne_points",
                            "/hesai/pandar", "/livox/points", "/livox/lidar"}) {
    SCOPED_TRACE(topic);
    ASSERT_EQ(by_topic[topic].size(), 1u);
    const auto& scan = std::get<LidarScan>(by_topic[topic][0]->measurement);
    ASSERT_EQ(scan.points.size(), 2u);
    const double tol =
        std::string(topic) == "/hesai/pandar" || std::string(topic) == "/livox/points" ? 300.0
        : std::string(topic) == "/velodyne_points"                                     ? 10.0
                                                                                       : 0.0;
    for (int i = 0; i < 2; ++i) {
      const json& p = c["points"][i];
      EXPECT_EQ(scan.points[i].p_l.x(), p["x"].get<float>());
      EXPECT_EQ(scan.points[i].p_l.y(), p["y"].get<float>());
      EXPECT_EQ(scan.points[i].p_l.z(), p["z"].get<float>());
      EXPECT_EQ(scan.points[i].intensity, p["intensity"].get<float>());
      EXPECT_EQ(scan.points[i].ring, p["ring"].get<int>());
      const int64_t error_ns =
          (scan.t_ns + scan.points[i].t_offset_ns) - (stamp + c["offsets"][i].get<int64_t>());
      EXPECT_LE(std::abs(static_cast<double>(error_ns)), tol);
      EXPECT_GE(scan.points[i].t_offset_ns, 0);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, WeReadPythonsBag, testing::Values("none", "bz2", "lz4"));

}  // namespace
}  // namespace omnilivo
