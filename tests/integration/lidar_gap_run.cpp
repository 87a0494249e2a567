#include "tests/integration/lidar_gap_run.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <variant>

#include <gtest/gtest.h>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "validation/metrics/alignment.h"

namespace omnilivo::integration {

EstimatorConfig livoSimConfig(bool vision) {
  Result<EstimatorConfig> config =
      loadEstimatorConfig(std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/livo_sim.yaml");
  EXPECT_TRUE(config.ok()) << config.error();
  EstimatorConfig c = config.ok() ? *config : EstimatorConfig{};
  c.vision.enabled = vision;
  return c;
}

std::vector<GapFrame> runThroughGap(const SimLivoSequence& seq, const EstimatorConfig& config) {
  EstimatorConfig with_cameras = config;
  with_cameras.vision.enabled = true;
  PacketAssembler assembler(packetConfigFor(seq.rig(), with_cameras));
  Estimator estimator(config, seq.rig());
  std::vector<GapFrame> frames;
  bool started = false;
  auto drain = [&]() {
    while (std::optional<MeasurementPacket> packet = assembler.pop()) {
      const FrameResult f = estimator.processPacket(*packet);
      started = started || f.stats.outcome == FrameOutcome::kMapInitialized;
      GapFrame g;
      g.t_ns = packet->t_sync_ns;
      g.outcome = f.stats.outcome;
      g.points_in = f.stats.points_in;
      g.vision_points = f.stats.vision.points;
      g.has_state = started && estimator.state().t_ns == packet->t_sync_ns;
      g.p_est = estimator.state().p_w;
      g.p_true = seq.truthAt(packet->t_sync_ns).translation();
      frames.push_back(g);
    }
  };
  for (const SensorMeasurement& m : seq.measurements()) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) {
      assembler.pushImu(*imu);
    } else if (const auto* scan = std::get_if<LidarScan>(&m)) {
      assembler.pushScan(*scan);
    } else if (const auto* image = std::get_if<CameraFrame>(&m)) {
      assembler.pushImage(*image);
    }
    drain();
  }
  assembler.flush();
  drain();
  return frames;
}

GapError gapError(const std::vector<GapFrame>& frames) {
  GapError e;
  // The gap: from the first frame without points after the map started, to the next with points.
  size_t begin = frames.size(), end = frames.size();
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].has_state) continue;
    if (begin == frames.size() && frames[i].points_in == 0) begin = i;
    if (begin != frames.size() && frames[i].points_in > 0) {
      end = i;
      break;
    }
  }
  if (begin == frames.size()) return e;
  std::vector<Eigen::Vector3d> p_est, p_true;
  for (size_t i = 0; i < begin; ++i) {
    if (frames[i].outcome != FrameOutcome::kUpdated) continue;
    p_est.push_back(frames[i].p_est);
    p_true.push_back(frames[i].p_true);
  }
  const Result<SimilarityTransform> S = alignUmeyama(p_est, p_true, /*with_scale=*/false);
  if (!S.ok()) return e;
  double sum_sq = 0.0;
  for (size_t i = 0; i < p_est.size(); ++i)
    sum_sq += (S->apply(p_est[i]) - p_true[i]).squaredNorm();
  e.pre_gap_rms_m = std::sqrt(sum_sq / static_cast<double>(p_est.size()));
  sum_sq = 0.0;
  for (size_t i = begin; i < end; ++i) {
    if (!frames[i].has_state) continue;
    const double err = (S->apply(frames[i].p_est) - frames[i].p_true).norm();
    e.max_m = std::max(e.max_m, err);
    sum_sq += err * err;
    ++e.frames;
    e.vision_only += frames[i].outcome == FrameOutcome::kVisionOnly;
  }
  if (e.frames == 0) return e;
  e.rms_m = std::sqrt(sum_sq / static_cast<double>(e.frames));
  e.ok = true;
  return e;
}

}  // namespace omnilivo::integration
