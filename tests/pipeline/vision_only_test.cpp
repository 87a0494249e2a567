// Packets without LiDAR points (a dropout) still get the vision update when the visual map has
// points: on the synthetic multi-camera room (synthetic_livo.h), the packets of a 1-s window have
// their points removed; with vision on each of them is `vision_only` (a pose from the cameras,
// no new visual points, the visual map kept, a smaller position covariance than IMU only), with
// vision off `empty_scan` (IMU only), and the LiDAR update resumes after the window.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <variant>
#include <vector>

#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/pipeline/room_livo_setup.h"
#include "tests/pipeline/synthetic_livo.h"

namespace omnilivo {
namespace {

using testing_lio::SyntheticLivo;
using testing_lio::SyntheticLivoOptions;

SyntheticLivoOptions roomSequence() { return testing_lio::noisyRoom(3); }

EstimatorConfig config(bool vision) { return testing_lio::roomConfig(vision); }

/// The camera-triggered packets of the stream (as with vision on).
std::vector<MeasurementPacket> cameraPackets(const SyntheticLivo& seq) {
  PacketAssembler assembler(packetConfigFor(seq.rig(), config(true)));
  for (const SensorMeasurement& m : seq.stream()) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) assembler.pushImu(*imu);
    if (const auto* scan = std::get_if<LidarScan>(&m)) assembler.pushScan(*scan);
    if (const auto* image = std::get_if<CameraFrame>(&m)) assembler.pushImage(*image);
  }
  assembler.flush();
  return assembler.popAll();
}

/// Trace of the position block of the estimator's covariance.
double positionVariance(const Estimator& e) {
  const StateBlock& pos = e.layout().pos();
  return e.covariance().block(pos.offset, pos.offset, pos.size, pos.size).trace();
}

double positionError(const SyntheticLivo& seq, const Estimator& e) {
  return (e.state().p_w - seq.lio().poseAt(e.state().t_ns).translation()).norm();
}

TEST(VisionOnly, PacketsWithoutPointsGetTheVisionUpdate) {
  const SyntheticLivo seq(roomSequence());
  const std::vector<MeasurementPacket> packets = cameraPackets(seq);
  ASSERT_GT(packets.size(), 35u);
  const int64_t t0 = packets.front().t_sync_ns;
  const int64_t gap_begin = t0 + 2'500'000'000, gap_end = t0 + 3'500'000'000;
  Estimator full(config(true), seq.rig());
  Estimator lio(config(false), seq.rig());
  int gap_frames = 0, after_gap = 0;
  int visual_points_before = -1;
  double full_max_m = 0.0, lio_max_m = 0.0;
  double full_pos_var = 0.0, lio_pos_var = 0.0;  // at the last frame without points
  for (const MeasurementPacket& original : packets) {
    const bool in_gap = original.t_sync_ns >= gap_begin && original.t_sync_ns < gap_end;
    MeasurementPacket packet = original;
    if (in_gap) packet.points.clear();
    const FrameResult f = full.processPacket(packet);
    const FrameResult l = lio.processPacket(packet);
    if (!in_gap) {
      if (original.t_sync_ns < gap_begin) visual_points_before = f.stats.vision.visual_map_points;
      if (original.t_sync_ns >= gap_end) {
        EXPECT_EQ(f.stats.outcome, FrameOutcome::kUpdated) << f.warning;
        ++after_gap;
      }
      continue;
    }
    ++gap_frames;
    EXPECT_EQ(l.stats.outcome, FrameOutcome::kEmptyScan);
    EXPECT_FALSE(l.hasPose());
    EXPECT_EQ(f.stats.outcome, FrameOutcome::kVisionOnly) << f.warning;
    EXPECT_TRUE(f.hasPose());
    EXPECT_NE(f.warning.find("without LiDAR points"), std::string::npos) << f.warning;
    EXPECT_TRUE(f.stats.vision.ran);
    EXPECT_GT(f.stats.vision.points, 20);
    EXPECT_EQ(f.stats.vision.new_points, 0);
    EXPECT_EQ(f.stats.vision.visual_map_points, visual_points_before);
    EXPECT_EQ(f.state.t_ns, packet.t_sync_ns);
    full_max_m = std::max(full_max_m, positionError(seq, full));
    lio_max_m = std::max(lio_max_m, positionError(seq, lio));
    full_pos_var = positionVariance(full);
    lio_pos_var = positionVariance(lio);
  }
  std::printf(
      "  1-s window without points, %d frames: max position error vision %.4f m, "
      "IMU only %.4f m; position std at its end vision %.4f m, IMU only %.4f m\n",
      gap_frames, full_max_m, lio_max_m, std::sqrt(full_pos_var), std::sqrt(lio_pos_var));
  EXPECT_GE(gap_frames, 9);
  EXPECT_GE(after_gap, 3);
  EXPECT_EQ(full.report().count(FrameOutcome::kVisionOnly), gap_frames);
  EXPECT_EQ(full.report().poses(), lio.report().poses() + gap_frames);
  // The cameras' rows are information the IMU-only prior does not have.
  EXPECT_LT(full_pos_var, lio_pos_var);
}

TEST(VisionOnly, ALockedOutScanGetsTheVisionUpdate) {
  const SyntheticLivo seq(roomSequence());
  const std::vector<MeasurementPacket> packets = cameraPackets(seq);
  ASSERT_GT(packets.size(), 30u);
  const int64_t t_cut = packets.front().t_sync_ns + 2'500'000'000;
  Estimator full(config(true), seq.rig());
  Estimator lio(config(false), seq.rig());
  int cut = 0;
  for (const MeasurementPacket& original : packets) {
    MeasurementPacket packet = original;
    // Fewer points than lidar.min_residuals: the LiDAR update is skipped (map lock-out).
    const bool few = original.t_sync_ns >= t_cut && cut < 3;
    if (few) packet.points.resize(10);
    const FrameResult f = full.processPacket(packet);
    const FrameResult l = lio.processPacket(packet);
    if (!few) continue;
    ++cut;
    EXPECT_EQ(l.stats.outcome, FrameOutcome::kTooFewResiduals) << l.warning;
    EXPECT_EQ(f.stats.outcome, FrameOutcome::kVisionOnly) << f.warning;
    EXPECT_NE(f.warning.find("found a plane"), std::string::npos) << f.warning;
    EXPECT_GT(f.stats.vision.points, 20);
    EXPECT_EQ(f.stats.vision.new_points, 0);
  }
  EXPECT_EQ(cut, 3);
  EXPECT_EQ(full.report().count(FrameOutcome::kVisionOnly), 3);
}

}  // namespace
}  // namespace omnilivo
