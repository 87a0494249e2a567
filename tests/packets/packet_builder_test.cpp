// Fixed cases of the packet builder (paper Eq. 1-3): empty input, a single trigger, ties,
// backwards timestamps, bad points, LIO-only triggers, late images, silent streams.

#include <limits>

#include <gtest/gtest.h>

#include "estimator/packets/packet_builder.h"

namespace omnilivo {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr int64_t kSec = 1'000'000'000;

ImuSample imuAt(int64_t t) {
  ImuSample s;
  s.t_ns = t;
  s.accel_b = Eigen::Vector3d(0, 0, 9.81);
  return s;
}

CameraFrame imageAt(int cam, int64_t t) {
  CameraFrame f;
  f.cam_id = cam;
  f.t_ns = t;
  f.gray = cv::Mat(2, 2, CV_8UC1, cv::Scalar(cam));
  return f;
}

LidarPoint pointAt(int64_t offset, float id) {
  LidarPoint p;
  p.p_l = Eigen::Vector3f(1.f, 2.f, 3.f);
  p.intensity = id;
  p.t_offset_ns = offset;
  return p;
}

std::vector<ImuSample> imuRange(int64_t from, int64_t to, int64_t step) {
  std::vector<ImuSample> v;
  for (int64_t t = from; t <= to; t += step) v.push_back(imuAt(t));
  return v;
}

TEST(PacketBuilder, EmptyInputGivesNoPackets) {
  for (int cams : {0, 1, 3}) {
    PacketBuilderConfig cfg;
    cfg.num_cameras = cams;
    PacketReport report;
    EXPECT_TRUE(buildPackets(PacketInputs{}, cfg, &report).empty());
    EXPECT_EQ(report.packets, 0);
    EXPECT_EQ(report.points_in, 0);
    EXPECT_EQ(report.pointsDroppedTotal(), 0);
    EXPECT_EQ(report.missing_images_per_camera, std::vector<int64_t>(cams, 0));
    EXPECT_TRUE(buildPackets(PacketInputs{}, cfg, nullptr).empty());

    PacketAssembler assembler(cfg);
    EXPECT_FALSE(assembler.pop().has_value());
    assembler.flush();
    assembler.flush();
    EXPECT_FALSE(assembler.hasReady());
    EXPECT_TRUE(assembler.popAll().empty());
    assembler.pushImu(imuAt(5));
    assembler.pushScan(LidarScan{});
    assembler.pushImage(imageAt(0, 5));
    EXPECT_EQ(assembler.report().pushes_after_flush, 3);
    EXPECT_FALSE(assembler.hasReady());
  }
}

TEST(PacketBuilder, OnlyImuOrOnlyPointsGiveNoPackets) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 2;
  PacketInputs in;
  in.imu = imuRange(0, kSec, 5 * kMs);
  LidarScan scan;
  scan.t_ns = 100 * kMs;
  scan.points = {pointAt(0, 0), pointAt(10 * kMs, 1)};
  in.scans = {scan};
  PacketReport report;
  EXPECT_TRUE(buildPackets(in, cfg, &report).empty());
  EXPECT_EQ(report.points_in, 2);
  EXPECT_EQ(report.dropped(PointDropReason::kBeforeFirstTrigger), 2);
}

TEST(PacketBuilder, SingleTrigger) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 2;
  PacketInputs in;
  in.images = {imageAt(1, kSec + kMs / 2), imageAt(0, kSec)};
  in.imu = imuRange(kSec - 50 * kMs + 3 * kMs, kSec + 50 * kMs, 5 * kMs);  // ..., 998, 1003, ...
  LidarScan scan;
  scan.t_ns = kSec - 40 * kMs;
  scan.points = {pointAt(80 * kMs, 0), pointAt(0, 1), pointAt(40 * kMs, 2)};
  in.scans = {scan};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 1u);
  const MeasurementPacket& p = packets[0];
  EXPECT_EQ(p.t_sync_ns, kSec);  // lower median of {1 s, 1 s + 0.5 ms}
  EXPECT_EQ(p.t_prev_sync_ns, kSec);
  ASSERT_EQ(p.images.size(), 2u);
  EXPECT_EQ(p.images[0].cam_id, 0);
  EXPECT_EQ(p.images[1].cam_id, 1);
  EXPECT_TRUE(p.missing_cameras.empty());
  ASSERT_EQ(p.points.size(), 3u);  // sorted by time, re-timed to t_sync
  EXPECT_EQ(p.points[0].point.intensity, 1.f);
  EXPECT_EQ(p.points[0].t_ns, kSec - 40 * kMs);
  EXPECT_EQ(p.points[0].point.t_offset_ns, -40 * kMs);
  EXPECT_EQ(p.points[1].point.t_offset_ns, 0);
  EXPECT_EQ(p.points[2].point.t_offset_ns, 40 * kMs);
  ASSERT_EQ(p.imu.size(), 2u);  // the samples straddling the trigger
  EXPECT_EQ(p.imu[0].t_ns, kSec - 2 * kMs);
  EXPECT_EQ(p.imu[1].t_ns, kSec + 3 * kMs);
  EXPECT_EQ(report.points_assigned, 3);
  EXPECT_EQ(report.packets_imu_incomplete, 0);
}

TEST(PacketBuilder, TieGoesToEarlierTrigger) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 1;
  PacketInputs in;
  in.images = {imageAt(0, kSec), imageAt(0, kSec + 100 * kMs)};
  LidarScan scan;
  scan.t_ns = kSec;
  scan.points = {pointAt(50 * kMs, 0), pointAt(50 * kMs + 1, 1), pointAt(50 * kMs - 1, 2)};
  in.scans = {scan};
  const auto packets = buildPackets(in, cfg, nullptr);
  ASSERT_EQ(packets.size(), 2u);
  ASSERT_EQ(packets[0].points.size(), 2u);
  EXPECT_EQ(packets[0].points[0].point.intensity, 2.f);
  EXPECT_EQ(packets[0].points[1].point.intensity, 0.f);
  EXPECT_EQ(packets[0].points[1].point.t_offset_ns, 50 * kMs);
  ASSERT_EQ(packets[1].points.size(), 1u);
  EXPECT_EQ(packets[1].points[0].point.intensity, 1.f);
  EXPECT_EQ(packets[1].points[0].point.t_offset_ns, -50 * kMs + 1);
  EXPECT_EQ(packets[1].t_prev_sync_ns, kSec);
}

TEST(PacketBuilder, BackwardsTimestampsAreSkippedAndCounted) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 2;
  PacketInputs in;
  in.imu = {imuAt(kSec - 10 * kMs), imuAt(kSec),
            imuAt(kSec - 5 * kMs),  imuAt(kSec),
            imuAt(kSec + 10 * kMs), imuAt(kSec + 110 * kMs)};
  in.images = {imageAt(0, kSec),
               imageAt(1, kSec),
               imageAt(0, kSec - 30 * kMs),  // backwards
               imageAt(1, kSec),             // repeated stamp
               imageAt(0, kSec + 100 * kMs),
               imageAt(1, kSec + 100 * kMs)};
  LidarScan a, b, c;
  a.t_ns = kSec;
  a.points = {pointAt(10 * kMs, 0), pointAt(60 * kMs, 1)};
  b.t_ns = kSec - kMs;  // backwards: the whole scan is skipped
  b.points = {pointAt(0, 2), pointAt(5, 3), pointAt(6, 4)};
  c.t_ns = kSec;  // same stamp as `a` is accepted
  c.points = {pointAt(20 * kMs, 5)};
  in.scans = {a, b, c};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(report.imu_backwards, 2);
  EXPECT_EQ(report.images_backwards_per_camera, (std::vector<int64_t>{1, 1}));
  EXPECT_EQ(report.scans_backwards, 1);
  EXPECT_EQ(report.dropped(PointDropReason::kScanBackwards), 3);
  EXPECT_EQ(report.points_in, 6);
  EXPECT_EQ(report.points_assigned, 3);
  EXPECT_EQ(packets[0].points.size(), 2u);
  EXPECT_EQ(packets[1].points.size(), 1u);
  ASSERT_EQ(packets[0].imu.size(), 1u);  // first packet: [t_sync, t_sync]
  EXPECT_EQ(packets[0].imu[0].t_ns, kSec);
  ASSERT_EQ(packets[1].imu.size(), 3u);
  EXPECT_EQ(packets[1].imu[0].t_ns, kSec);  // shared with packet 0
  EXPECT_EQ(packets[1].imu[1].t_ns, kSec + 10 * kMs);
  EXPECT_EQ(packets[1].imu[2].t_ns, kSec + 110 * kMs);
  EXPECT_EQ(report.imu_gaps.size(), 1u);  // 1.01 s -> 1.11 s
}

TEST(PacketBuilder, BadPointsAreDroppedWithReason) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 1;
  cfg.max_point_to_trigger_ns = 30 * kMs;
  PacketInputs in;
  in.images = {imageAt(0, kSec), imageAt(0, kSec + 200 * kMs)};
  LidarScan scan;
  scan.t_ns = kSec - 100 * kMs;
  scan.points = {pointAt(0, 0),  // 100 ms before the first trigger
                 pointAt(100 * kMs, 1),
                 pointAt(-1, 2),
                 pointAt(200 * kMs, 3),  // in the gap
                 pointAt(std::numeric_limits<int64_t>::max(), 4),
                 pointAt(500 * kMs, 5)};
  scan.points.push_back(pointAt(100 * kMs, 6));
  scan.points.back().p_l.x() = std::numeric_limits<float>::quiet_NaN();
  in.scans = {scan};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(report.dropped(PointDropReason::kBeforeFirstTrigger), 1);
  EXPECT_EQ(report.dropped(PointDropReason::kBadTimeOffset), 2);
  EXPECT_EQ(report.dropped(PointDropReason::kNonFinite), 1);
  EXPECT_EQ(report.dropped(PointDropReason::kOutsideTriggerWindow), 2);  // gap + after last
  EXPECT_EQ(report.points_assigned, 1);
  EXPECT_EQ(packets[0].points.size(), 1u);
  EXPECT_TRUE(packets[1].points.empty());
  EXPECT_STREQ(toString(PointDropReason::kOutsideTriggerWindow), "outside_trigger_window");
}

TEST(PacketBuilder, LioOnlyTriggersAtScanEnds) {
  PacketBuilderConfig cfg;  // no cameras: automatic LiDAR triggers
  PacketInputs in;
  for (int s = 0; s < 3; ++s) {
    LidarScan scan;
    scan.t_ns = kSec + s * 100 * kMs;
    scan.points = {pointAt(0, 10.f * s), pointAt(99 * kMs, 10.f * s + 1)};
    in.scans.push_back(scan);
  }
  in.images = {imageAt(0, kSec)};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 3u);
  EXPECT_EQ(packets[0].t_sync_ns, kSec + 99 * kMs);
  EXPECT_EQ(packets[1].t_sync_ns, kSec + 199 * kMs);
  EXPECT_EQ(packets[2].t_sync_ns, kSec + 299 * kMs);
  EXPECT_EQ(report.images_ignored, 1);
  EXPECT_EQ(report.points_assigned, 6);
  // Eq. (2) holds in LIO mode too: a scan's first point is nearest to the previous scan's end.
  EXPECT_EQ(packets[0].points.size(), 3u);
  EXPECT_EQ(packets[1].points.size(), 2u);
  EXPECT_EQ(packets[2].points.size(), 1u);

  cfg.num_cameras = 1;
  cfg.trigger_source = TriggerSource::kLidarScanEnd;  // vision off with a camera present
  EXPECT_EQ(buildPackets(in, cfg, nullptr).size(), 3u);
}

TEST(PacketBuilder, LateAndMissingImagesAreReported) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 3;  // quorum 2
  PacketInputs in;
  in.images = {imageAt(0, kSec),
               imageAt(1, kSec + kMs),
               imageAt(2, kSec + 20 * kMs),
               imageAt(0, kSec + 100 * kMs),
               imageAt(2, kSec + 100 * kMs),
               imageAt(1, kSec + 5 * kMs - 1)};  // a lone image: not a trigger
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(packets[0].t_sync_ns, kSec);
  EXPECT_EQ(packets[0].missing_cameras, std::vector<int>{2});
  EXPECT_EQ(packets[1].missing_cameras, std::vector<int>{1});
  EXPECT_EQ(report.missing_images_per_camera, (std::vector<int64_t>{0, 1, 1}));
  ASSERT_EQ(report.unmatched_images.size(), 2u);
  EXPECT_EQ(report.unmatched_images[0], (UnmatchedImage{1, kSec + 5 * kMs - 1}));
  EXPECT_EQ(report.unmatched_images[1], (UnmatchedImage{2, kSec + 20 * kMs}));
}

TEST(PacketBuilder, InvalidCameraIdsAreCounted) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 2;
  PacketInputs in;
  in.images = {imageAt(-1, kSec), imageAt(2, kSec), imageAt(0, kSec)};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 1u);
  EXPECT_EQ(report.images_invalid_camera, 2);
  EXPECT_EQ(packets[0].missing_cameras, std::vector<int>{1});
}

/// 10 Hz triggers of `cams` cameras (camera 1 silent when `dead_camera`), 10 Hz scans, 200 Hz
/// IMU, pushed in time order; returns how many packets popped before flush() and in total.
std::pair<size_t, size_t> runRegularStream(int cams, bool dead_camera, int64_t lag_ns) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = cams;
  cfg.max_stream_lag_ns = lag_ns;
  PacketAssembler assembler(cfg);
  size_t before_flush = 0;
  for (int64_t t = 0; t <= 3 * kSec; t += 5 * kMs) {
    assembler.pushImu(imuAt(kSec + t));
    if (t % (100 * kMs) == 0) {
      for (int c = 0; c < cams; ++c) {
        if (!(dead_camera && c == 1)) assembler.pushImage(imageAt(c, kSec + t));
      }
      LidarScan scan;
      scan.t_ns = kSec + t - 100 * kMs;
      for (int i = 0; i < 10; ++i) scan.points.push_back(pointAt(i * 10 * kMs, float(t / kMs + i)));
      assembler.pushScan(scan);
    }
    before_flush += assembler.popAll().size();
  }
  assembler.flush();
  return {before_flush, before_flush + assembler.popAll().size()};
}

TEST(PacketAssembler, ReleasesPacketsWhileStreaming) {
  const auto [before, total] = runRegularStream(2, false, 1 * kSec);
  EXPECT_EQ(total, 31u);
  EXPECT_GE(before, 28u);  // only the last packets wait for flush()
}

TEST(PacketAssembler, SilentCameraDoesNotStallWithLagRule) {
  const auto [before, total] = runRegularStream(2, true, 1 * kSec);
  EXPECT_EQ(total, 31u);
  EXPECT_GE(before, 15u);  // held back by ~1 s of lag, then released
  const auto [before_no_lag, total_no_lag] = runRegularStream(2, true, 0);
  EXPECT_EQ(before_no_lag, 0u);  // without the rule the silent camera holds everything back
  EXPECT_EQ(total_no_lag, 31u);
}

TEST(PacketAssembler, LateArrivalIsDroppedAndCounted) {
  PacketBuilderConfig cfg;
  cfg.num_cameras = 1;
  cfg.max_stream_lag_ns = 100 * kMs;
  PacketAssembler assembler(cfg);
  assembler.pushImu(imuAt(2 * kSec));
  assembler.pushImu(imuAt(kSec));  // backwards, not late
  assembler.pushImage(imageAt(0, kSec));
  LidarScan scan;
  scan.t_ns = kSec;
  scan.points = {pointAt(0, 0)};
  assembler.pushScan(scan);
  assembler.flush();
  EXPECT_EQ(assembler.report().imu_backwards, 1);
  EXPECT_EQ(assembler.report().images_late_arrival, 1);
  EXPECT_EQ(assembler.report().scans_late_arrival, 1);
  EXPECT_EQ(assembler.report().dropped(PointDropReason::kLateArrival), 1);
}

TEST(PacketBuilder, ExtremeTimestampsDoNotCrash) {
  const int64_t kMax = std::numeric_limits<int64_t>::max();
  const int64_t kMin = std::numeric_limits<int64_t>::min();
  PacketBuilderConfig cfg;
  cfg.num_cameras = 2;
  cfg.max_point_to_trigger_ns = kUnboundedNs;
  cfg.imu_boundary_reach_ns = kUnboundedNs;
  PacketInputs in;
  in.imu = {imuAt(kMin), imuAt(-1), imuAt(kMax - 1), imuAt(kMax)};
  in.images = {imageAt(0, kMin), imageAt(1, kMin + 1), imageAt(0, kMax - 1), imageAt(1, kMax)};
  LidarScan scan;
  scan.t_ns = kMin;
  scan.points = {pointAt(0, 0), pointAt(kMax, 1)};
  LidarScan late;
  late.t_ns = kMax;
  late.points = {pointAt(0, 2), pointAt(1, 3)};
  in.scans = {scan, late};
  PacketReport report;
  const auto packets = buildPackets(in, cfg, &report);
  ASSERT_EQ(packets.size(), 2u);
  EXPECT_EQ(report.points_assigned + report.pointsDroppedTotal(), 4);
  EXPECT_EQ(report.dropped(PointDropReason::kBadTimeOffset), 1);

  cfg.max_stream_lag_ns = 0;  // pushed stream after stream: no lag rule
  PacketAssembler assembler(cfg);
  for (const auto& s : in.imu) assembler.pushImu(s);
  for (const auto& f : in.images) assembler.pushImage(f);
  for (const auto& s : in.scans) assembler.pushScan(s);
  assembler.flush();
  EXPECT_EQ(assembler.popAll().size(), 2u);
  EXPECT_EQ(assembler.report(), report);
}

}  // namespace
}  // namespace omnilivo
