#pragma once
// Drives the Estimator from a stream of raw measurements, with no disk: the source (a bag
// reader, the simulator) hands out IMU samples, scans and images in arrival order; the rig's
// time offsets are applied, the PacketAssembler forms the packets of Eq. (1)-(3), the Estimator
// processes them, and a callback sees every FrameResult (to write files, draw progress...).
// With vision off, packets are triggered by LiDAR scan ends and images are dropped (counted).

#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "estimator/lidar/map/map_cloud.h"
#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "estimator/types/trajectory.h"

namespace omnilivo {

/// One raw measurement (the same type as the bag reader's Measurement).
using SensorMeasurement = std::variant<ImuSample, LidarScan, CameraFrame>;
/// Fills `m` and returns true, or returns false at the end of the stream.
using MeasurementSource = std::function<bool(SensorMeasurement& m)>;
/// Sees every packet's result in order; returning false stops the run (e.g. a write failed).
using FrameCallback = std::function<bool(const FrameResult& frame)>;

struct RunOptions {
  bool keep_trajectory = true;  // RunSummary::trajectory
  bool keep_map_cloud = true;   // RunSummary::map_cloud (config.map_cloud bounds it)
};

struct RunSummary {
  PacketReport packets;
  EstimatorReport estimator;
  std::string config_warning;
  int64_t measurements = 0;
  int64_t images_dropped = 0;  // vision off: images are not used
  bool stopped_by_callback = false;
  Trajectory trajectory;  // LiDAR-corrected poses T_w_b(t_sync), in order
  LioMapCloud map_cloud;
  std::vector<double> frame_ms;   // processPacket time of every frame with a pose
  std::vector<double> update_ms;  // LiDAR update time of every updated frame
  MemoryStats last_memory;        // after the last frame

  /// Mean and 95th percentile (nearest rank) of a sample; 0 for an empty one.
  static double mean(const std::vector<double>& v);
  static double percentile(std::vector<double> v, double q);
};

/// The packet builder config actually used for `rig` and `config` (num_cameras, triggers).
PacketBuilderConfig packetConfigFor(const RigCalib& rig, const EstimatorConfig& config);

/// Runs the whole stream through the estimator.
RunSummary runEstimator(const MeasurementSource& source, const RigCalib& rig,
                        const EstimatorConfig& config, const FrameCallback& on_frame = {},
                        const RunOptions& options = {});

}  // namespace omnilivo
