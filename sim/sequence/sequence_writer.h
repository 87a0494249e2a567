#pragma once
// Writes a simulated sequence to a directory, streaming (one measurement in memory at a time):
//   DIR/sequence.bag           ROS1 bag: sensor_msgs/Imu on the IMU topic (m/s^2), the LiDAR as
//                              livox_ros_driver/CustomMsg or sensor_msgs/PointCloud2 with
//                              per-point time, one sensor_msgs/Image (mono8) per camera
//   DIR/calib.yaml             the rig calibration whose topics name the bag's topics, so that
//                              `omnilivo run DIR/sequence.bag --calib DIR/calib.yaml` reads it
//   DIR/groundtruth.tum, DIR/groundtruth_state.csv, DIR/exposure.csv  (sequence_truth_writer.h)
//   DIR/scenario.yaml          the resolved scenario (seed, size, scaled cameras) as simulated
// The bag carries neither CameraFrame::exposure_us nor rgb (sensor_msgs/Image has no exposure;
// rgb only with rgb_topics, and RGB is not even formed without them); exposure.csv has the
// exposures. Errors name the file. A corrupt_message fault appends its broken message to the
// closed bag (sim/faults/bag_corruption.h); one past the simulated time (a shorter run) is left
// out.

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "estimator/core/status.h"
#include "estimator/io/rosbag/bag_writer.h"
#include "estimator/types/rig.h"
#include "sim/scenario/scenario.h"
#include "sim/sequence/sequence_options.h"
#include "sim/sequence/sequence_simulator.h"

namespace omnilivo {

enum class LidarBagFormat {
  kLivoxCustom,  // livox_ros_driver/CustomMsg (FAST-LIVO2 / Omni-LIVO's Livox input)
  kPointCloud2,  // sensor_msgs/PointCloud2: livox_ros_driver2 layout for a MID360 pattern,
                 // `offset_time` (ns, exact) for a spinning one
};

struct SequenceWriterOptions {
  LidarBagFormat lidar_format = LidarBagFormat::kLivoxCustom;
  BagCompression compression = BagCompression::kLz4;
  bool rgb_topics = false;  // also <camera topic>_rgb (rgb8) per camera, not in calib.yaml
};

struct SequenceWriteSummary {
  std::string dir;
  std::vector<std::string> files;           // every file written
  std::map<std::string, int64_t> messages;  // per bag topic
  int64_t imu_samples = 0, scans = 0, points = 0, images = 0;
  uintmax_t bag_bytes = 0, total_bytes = 0;
  bool stopped = false;          // the progress callback stopped it early
  double sim_seconds = 0.0;      // simulated (the done part when stopped)
  double wall_seconds = 0.0;     // whole call
  double setup_seconds = 0.0;    // scene load, BVH build, renderer start
  double write_seconds = 0.0;    // inside the bag and truth writers
  SequenceStats sensors;         // time spent per sensor
  RigCalib rig;                  // as written to calib.yaml
  FaultStats faults;             // what the scenario's faults did
  int64_t corrupt_messages = 0;  // appended to the bag
};

/// Called after every measurement with the simulated seconds done and in total; returning false
/// stops the simulation early (the files written so far are closed and stay valid).
using SequenceProgress = std::function<bool(double done_s, double total_s)>;

/// The rig of a written sequence: `rig` with the LiDAR type of the chosen bag format.
RigCalib rigForBagFormat(RigCalib rig, LidarPattern pattern, LidarBagFormat format);

/// Simulates `scenario` and writes it to `dir` (created if missing; files in it are replaced).
Result<SequenceWriteSummary> writeSequence(const Scenario& scenario,
                                           const SequenceOptions& sim_options,
                                           const SequenceWriterOptions& options,
                                           const std::string& dir,
                                           const SequenceProgress& progress = {});

}  // namespace omnilivo
