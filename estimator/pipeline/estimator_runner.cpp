#include "estimator/pipeline/estimator_runner.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

#include "estimator/core/process_memory.h"

namespace omnilivo {
namespace {

int64_t secondsToNs(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

}  // namespace

double RunSummary::mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double RunSummary::percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double rank = std::ceil(q * static_cast<double>(v.size()));
  const size_t i = static_cast<size_t>(std::clamp(rank, 1.0, static_cast<double>(v.size()))) - 1;
  return v[i];
}

PacketBuilderConfig packetConfigFor(const RigCalib& rig, const EstimatorConfig& config) {
  PacketBuilderConfig c = config.packets;
  if (config.vision.enabled && !rig.cameras.empty()) {
    c.num_cameras = static_cast<int>(rig.cameras.size());
  } else {
    c.num_cameras = 0;
    c.trigger_source = TriggerSource::kLidarScanEnd;
  }
  return c;
}

RunSummary runEstimator(const MeasurementSource& source, const RigCalib& rig,
                        const EstimatorConfig& config, const FrameCallback& on_frame,
                        const RunOptions& options) {
  RunSummary summary;
  summary.map_cloud = LioMapCloud(config.map_cloud);
  const PacketBuilderConfig packet_config = packetConfigFor(rig, config);
  PacketAssembler assembler(packet_config);
  Estimator estimator(config, rig);
  summary.config_warning = estimator.configWarning();

  // t_imu = t_sensor + offset (rig.h): every stamp is moved onto the IMU clock.
  const int64_t lidar_offset_ns = secondsToNs(rig.lidar.time_offset_s);
  std::vector<int64_t> camera_offset_ns;
  for (const CameraCalib& cam : rig.cameras)
    camera_offset_ns.push_back(secondsToNs(cam.time_offset_s));

  auto drain = [&]() {
    while (!summary.stopped_by_callback) {
      std::optional<MeasurementPacket> packet = assembler.pop();
      if (!packet) return;
      FrameResult frame = estimator.processPacket(*packet);
      if (frame.hasPose()) {
        summary.frame_ms.push_back(frame.stats.timings.total_ms);
        if (frame.stats.outcome == FrameOutcome::kUpdated) {
          summary.update_ms.push_back(frame.stats.timings.update_ms);
        }
        if (options.keep_trajectory) {
          StampedPose pose;
          pose.t_ns = frame.state.t_ns;
          pose.T_w_b.linear() = frame.state.R_w_b;
          pose.T_w_b.translation() = frame.state.p_w;
          summary.trajectory.push_back(pose);
        }
        if (options.keep_map_cloud) summary.map_cloud.add(frame.scan_w, frame.scan_intensity);
      }
      MemoryStats& memory = frame.stats.memory;
      memory = estimator.memoryBreakdown();
      memory.map_cloud_bytes = static_cast<int64_t>(summary.map_cloud.approxMemoryBytes());
      memory.map_cloud_points = static_cast<int64_t>(summary.map_cloud.size());
      memory.rss_bytes = residentSetBytes();
      summary.last_memory = memory;
      if (on_frame && !on_frame(frame)) summary.stopped_by_callback = true;
    }
  };

  SensorMeasurement m;
  while (!summary.stopped_by_callback && source(m)) {
    ++summary.measurements;
    if (auto* imu = std::get_if<ImuSample>(&m)) {
      assembler.pushImu(*imu);
    } else if (auto* scan = std::get_if<LidarScan>(&m)) {
      scan->t_ns += lidar_offset_ns;
      assembler.pushScan(*scan);
    } else if (auto* image = std::get_if<CameraFrame>(&m)) {
      if (packet_config.num_cameras == 0) {
        ++summary.images_dropped;
      } else {
        if (image->cam_id >= 0 && image->cam_id < static_cast<int>(camera_offset_ns.size())) {
          image->t_ns += camera_offset_ns[static_cast<size_t>(image->cam_id)];
        }
        assembler.pushImage(*image);
      }
    }
    drain();
  }
  if (!summary.stopped_by_callback) {
    assembler.flush();
    drain();
  }
  summary.packets = assembler.report();
  summary.estimator = estimator.report();
  return summary;
}

}  // namespace omnilivo
