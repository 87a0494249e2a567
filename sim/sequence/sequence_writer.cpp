#include "sim/sequence/sequence_writer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <system_error>
#include <utility>

#include "estimator/core/wall_clock.h"
#include "estimator/io/calibration_yaml.h"
#include "sim/faults/bag_corruption.h"
#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_truth_writer.h"

namespace omnilivo {
namespace {

using Clock = std::chrono::steady_clock;

Status writeText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return Error{path + ": cannot create the file"};
  out << text;
  out.flush();
  if (!out) return Error{path + ": write failed"};
  return Status::success();
}

std::string scenarioFileText(const Scenario& s, const SequenceOptions& o) {
  std::ostringstream os;
  os << "# The scenario exactly as simulated by `omnilivo simulate` (overrides applied): seed "
     << s.seed << ", size " << (s.size == ScenarioSize::kCi ? "ci" : "full") << ", "
     << s.duration_s() << " s.\n";
  if (!o.cameras) os << "# Simulated without cameras (--no-cameras): calib.yaml has none.\n";
  if (!o.lidar) os << "# Simulated without the LiDAR.\n";
  os << scenarioToYaml(s) << "\n";
  return os.str();
}

/// Writes one measurement to the bag; counts per topic.
class BagSink {
 public:
  BagSink(BagWriter* bag, const RigCalib& rig, bool rgb_topics,
          std::map<std::string, int64_t>* counts)
      : bag_(bag), rig_(rig), rgb_topics_(rgb_topics), counts_(counts) {}

  Status write(const SensorMeasurement& m) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) {
      return count(rig_.imu.topic, bag_->writeImu(rig_.imu.topic, *imu, "imu"));
    }
    if (const auto* scan = std::get_if<LidarScan>(&m)) {
      return count(rig_.lidar.topic,
                   bag_->writeLidar(rig_.lidar.topic, *scan, rig_.lidar.type, "lidar"));
    }
    const CameraFrame& frame = std::get<CameraFrame>(m);
    if (frame.cam_id < 0 || static_cast<size_t>(frame.cam_id) >= rig_.cameras.size()) {
      return Error{"camera frame with cam_id " + std::to_string(frame.cam_id) + " not in the rig"};
    }
    const CameraCalib& cam = rig_.cameras[static_cast<size_t>(frame.cam_id)];
    Status s =
        count(cam.topic, bag_->writeImage(cam.topic, frame, RawImageEncoding::kMono8, cam.name));
    if (!s.ok() || !rgb_topics_ || frame.rgb.empty()) return s;
    const std::string rgb_topic = cam.topic + "_rgb";
    return count(rgb_topic, bag_->writeImage(rgb_topic, frame, RawImageEncoding::kRgb8, cam.name));
  }

 private:
  Status count(const std::string& topic, Status s) {
    if (s.ok()) ++(*counts_)[topic];
    return s;
  }
  BagWriter* bag_;
  const RigCalib& rig_;
  bool rgb_topics_;
  std::map<std::string, int64_t>* counts_;
};

/// Every corrupt_message fault names a topic of the bag.
Status checkCorruptTopics(const Scenario& s, const RigCalib& rig) {
  std::vector<std::string> topics{rig.imu.topic, rig.lidar.topic};
  for (const CameraCalib& c : rig.cameras) topics.push_back(c.topic);
  for (size_t i = 0; i < s.faults.size(); ++i) {
    const ScenarioFault& f = s.faults[i];
    if (f.type != FaultType::kCorruptMessage) continue;
    if (std::find(topics.begin(), topics.end(), f.topic) != topics.end()) continue;
    std::string known;
    for (const std::string& t : topics) known += (known.empty() ? "" : ", ") + t;
    return Error{"scenario '" + s.name + "', faults[" + std::to_string(i) + "].topic: '" + f.topic +
                 "' is not a topic of the sequence (topics: " + known + ")"};
  }
  return Status::success();
}

uintmax_t fileSize(const std::string& path) {
  std::error_code ec;
  const uintmax_t n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}

}  // namespace

RigCalib rigForBagFormat(RigCalib rig, LidarPattern pattern, LidarBagFormat format) {
  if (format == LidarBagFormat::kLivoxCustom) {
    rig.lidar.type = LidarType::kLivoxCustom;
  } else {
    rig.lidar.type =
        pattern == LidarPattern::kMid360 ? LidarType::kLivoxPointCloud2 : LidarType::kGeneric;
  }
  return rig;
}

Result<SequenceWriteSummary> writeSequence(const Scenario& scenario,
                                           const SequenceOptions& sim_options,
                                           const SequenceWriterOptions& options,
                                           const std::string& dir,
                                           const SequenceProgress& progress) {
  const Clock::time_point t_start = Clock::now();
  // RGB only costs time when no topic carries it (sensor_msgs/Image mono8 is the gray image;
  // the gray image's noise does not depend on whether RGB is formed).
  SequenceOptions effective = sim_options;
  effective.rgb = sim_options.rgb && options.rgb_topics;
  Result<std::unique_ptr<SequenceSimulator>> created =
      SequenceSimulator::create(scenario, effective);
  if (!created.ok()) return Error{created.error()};
  SequenceSimulator& sim = **created;
  const double setup_seconds = secondsSince(t_start);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) {
    return Error{dir + ": cannot create the output directory" +
                 (ec ? " (" + ec.message() + ")" : "")};
  }

  SequenceWriteSummary summary;
  summary.dir = dir;
  summary.setup_seconds = setup_seconds;
  summary.sim_seconds = sim.duration_s();
  summary.rig = rigForBagFormat(sim.rig(), sim.scenario().lidar.pattern, options.lidar_format);
  Status topics = checkCorruptTopics(sim.scenario(), summary.rig);
  if (!topics.ok()) return Error{topics.error()};

  const std::string scenario_path = dir + "/scenario.yaml";
  Status s = writeText(scenario_path, scenarioFileText(sim.scenario(), sim_options));
  if (!s.ok()) return Error{s.error()};
  const std::string calib_path = dir + "/calib.yaml";
  s = writeRigCalib(summary.rig, calib_path);
  if (!s.ok()) return Error{s.error()};

  std::vector<std::string> camera_names;
  for (const CameraCalib& c : summary.rig.cameras) camera_names.push_back(c.name);
  Result<std::unique_ptr<TruthWriter>> truth =
      TruthWriter::open(dir, camera_names, sim.light_names());
  if (!truth.ok()) return Error{truth.error()};
  const std::string bag_path = dir + "/sequence.bag";
  BagWriterOptions bag_options;
  bag_options.compression = options.compression;
  Result<BagWriter> bag = BagWriter::open(bag_path, bag_options);
  if (!bag.ok()) return Error{bag.error()};
  BagSink sink(&bag.value(), summary.rig, options.rgb_topics, &summary.messages);

  SimStep step;
  while (sim.next(step)) {
    const Clock::time_point t_write = Clock::now();
    s = sink.write(step.measurement);
    if (s.ok() && step.imu) s = (*truth)->appendImu(*step.imu);
    if (s.ok() && step.camera) s = (*truth)->appendCamera(*step.camera);
    summary.write_seconds += secondsSince(t_write);
    if (!s.ok()) return Error{s.error()};
    if (progress && !progress(sim.done_s(), sim.duration_s())) {
      summary.stopped = true;
      summary.sim_seconds = sim.done_s();
      break;
    }
  }
  if (!sim.error().empty()) return Error{sim.error()};
  const Clock::time_point t_close = Clock::now();
  s = bag->close();
  if (!s.ok()) return Error{s.error()};
  for (const ScenarioFault& f : sim.scenario().faults) {
    if (f.type != FaultType::kCorruptMessage || f.at_s > sim.done_s()) continue;
    s = appendTruncatedMessage(
        bag_path, f.topic, sim_options.t0_ns + static_cast<int64_t>(std::llround(f.at_s * 1e9)));
    if (!s.ok()) return Error{s.error()};
    ++summary.corrupt_messages;
  }
  s = (*truth)->close();
  if (!s.ok()) return Error{s.error()};
  summary.write_seconds += secondsSince(t_close);

  summary.files = {bag_path, calib_path};
  for (const std::string& p : (*truth)->paths()) summary.files.push_back(p);
  summary.files.push_back(scenario_path);
  for (const std::string& f : summary.files) summary.total_bytes += fileSize(f);
  summary.bag_bytes = fileSize(bag_path);
  summary.sensors = sim.stats();
  summary.imu_samples = summary.sensors.imu_samples;
  summary.scans = summary.sensors.scans;
  summary.points = summary.sensors.points;
  summary.images = summary.sensors.images;
  summary.faults = sim.fault_stats();
  summary.wall_seconds = secondsSince(t_start);
  return summary;
}

}  // namespace omnilivo
