// `omnilivo run BAG --calib CALIB.yaml [--config PRESET.yaml] [--vision on|off] -o DIR`: the
// estimator on a ROS1 bag. Streams the bag's IMU and LiDAR messages (topics from the
// calibration) through the packet builder into the Estimator (estimator/pipeline/estimator_runner.h) and
// writes DIR/trajectory.tum (flushed per pose), DIR/frames.csv (flushed per row),
// DIR/covariance.csv (the pose covariance blocks of every pose, estimator/pipeline/frame_log.h; flushed
// per row), DIR/map.pcd and
// DIR/map.ply at the end (vision on: the camera topics are read too, and DIR/colored_map.pcd and
// DIR/colored_map.ply are written as well); a progress line on the terminal, then a summary with
// the skip counts and the per-frame times. SIGINT/SIGTERM stop the run cleanly: the outputs hold
// what was processed (map included) and the exit status is 128 + signal (interrupt.h).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "estimator/pipeline/estimator_runner.h"
#include "estimator/pipeline/frame_log.h"
#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/io/map_io.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/io/tum.h"
#include "validation/cli/command.h"
#include "validation/cli/interrupt.h"
#include "validation/cli/progress_bar.h"

namespace omnilivo::cli {
namespace {

using Clock = std::chrono::steady_clock;

struct RunArgs {
  std::string bag_path;
  std::string calib_path;
  std::string config_path;
  std::string vision;  // "", "on", "off"
  std::string out_dir;
  int max_warnings = 5;  // per kind of skip
  bool quiet = false;
};

CsvCell toCell(const FrameLogValue& v) {
  if (const auto* i = std::get_if<int64_t>(&v)) return CsvCell(static_cast<long long>(*i));
  if (const auto* d = std::get_if<double>(&v)) return CsvCell(*d);
  return CsvCell(std::get<std::string>(v));
}

void printPacketReport(const PacketReport& r) {
  auto line = [](const char* label, int64_t v) {
    if (v != 0) std::printf("  %-28s %lld\n", label, static_cast<long long>(v));
  };
  std::printf("packets (Eq. 1-3)\n");
  line("packets", r.packets);
  line("points in", r.points_in);
  line("points assigned", r.points_assigned);
  for (int i = 0; i < kNumPointDropReasons; ++i) {
    const std::string label =
        std::string("points dropped: ") + toString(static_cast<PointDropReason>(i));
    line(label.c_str(), r.points_dropped[static_cast<size_t>(i)]);
  }
  line("scans backwards (skipped)", r.scans_backwards);
  line("scans late (skipped)", r.scans_late_arrival);
  line("imu backwards (skipped)", r.imu_backwards);
  line("imu non-finite (skipped)", r.imu_non_finite);
  line("imu late (skipped)", r.imu_late_arrival);
  line("imu gaps", static_cast<int64_t>(r.imu_gaps.size()));
  line("packets with imu incomplete", r.packets_imu_incomplete);
  line("images ignored", r.images_ignored);
  line("images unmatched (skipped)", static_cast<int64_t>(r.unmatched_images.size()));
  line("images backwards (skipped)", [&] {
    int64_t n = 0;
    for (int64_t v : r.images_backwards_per_camera) n += v;
    return n;
  }());
  for (size_t c = 0; c < r.missing_images_per_camera.size(); ++c) {
    const std::string label = "packets missing camera " + std::to_string(c);
    line(label.c_str(), r.missing_images_per_camera[c]);
  }
  line("triggers non-monotonic", r.triggers_non_monotonic);
}

int runRun(const RunArgs& args) {
  const auto rig = loadRigCalib(args.calib_path);
  if (!rig) return reportFailure("run", rig.error());
  EstimatorConfig config;
  if (!args.config_path.empty()) {
    auto loaded = loadEstimatorConfig(args.config_path);
    if (!loaded) return reportFailure("run", loaded.error());
    config = *loaded;
  }
  if (!args.vision.empty()) config.vision.enabled = args.vision == "on";
  if (config.vision.enabled && rig->cameras.empty()) {
    return reportFailure(
        "run", args.calib_path + ": --vision on needs cameras in the calibration (it has none)");
  }

  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec || !std::filesystem::is_directory(args.out_dir)) {
    return reportFailure("run", args.out_dir + ": cannot create the output directory" +
                                    (ec ? " (" + ec.message() + ")" : ""));
  }
  const std::string dir = args.out_dir + "/";

  auto reader = BagReader::open(args.bag_path);
  if (!reader) return reportFailure("run", reader.error());
  BagReadOptions read_options;  // vision off: IMU and LiDAR only, no image decoding
  read_options.topics = {rig->imu.topic, rig->lidar.topic};
  if (rig->imu.topic == rig->lidar.topic) read_options.topics.pop_back();
  if (config.vision.enabled) read_options = readOptionsForRig(*rig);  // + every camera topic
  auto stream = reader->read(read_options);
  if (!stream) return reportFailure("run", reader->path() + ": " + stream.error());

  auto tum = TumWriter::open(dir + "trajectory.tum");
  if (!tum) return reportFailure("run", tum.error());
  auto csv = CsvWriter::open(dir + "frames.csv", frameLogHeader());
  if (!csv) return reportFailure("run", csv.error());
  auto cov_csv = CsvWriter::open(dir + "covariance.csv", covarianceLogHeader());
  if (!cov_csv) return reportFailure("run", cov_csv.error());

  std::printf(
      "omnilivo run\n  bag          %s  (%.1f s)\n  calibration  %s\n  preset       %s\n"
      "  output       %s\n  mode         %s\n",
      args.bag_path.c_str(), (reader->end_ns() - reader->begin_ns()) * 1e-9,
      args.calib_path.c_str(),
      args.config_path.empty() ? "(built-in defaults)" : args.config_path.c_str(),
      args.out_dir.c_str(),
      config.vision.enabled ? "LiDAR-inertial-visual (vision on)" : "LiDAR-inertial (vision off)");
  std::fflush(stdout);

  // Seconds of the bag done (the last frame's stamp) and frames per wall second, on stderr.
  ProgressBar progress("  running", !args.quiet);
  progress.showCount("frames");
  const double total_s =
      std::max(0.0, static_cast<double>(reader->end_ns() - reader->begin_ns()) * 1e-9);
  const auto bag_seconds = [&](int64_t t_ns) {
    return std::max(0.0, static_cast<double>(t_ns - reader->begin_ns()) * 1e-9);
  };
  const StateLayout layout(static_cast<int>(rig->cameras.size()));
  std::map<FrameOutcome, int64_t> warned;
  std::string write_error;
  int64_t frames = 0;
  std::shared_ptr<const ColoredMap> colored;  // vision on: the estimator's colored map

  const InterruptGuard interrupt;  // SIGINT/SIGTERM: stop reading, then flush as at the end
  const MeasurementSource source = [&](SensorMeasurement& m) {
    if (interrupt.interrupted()) return false;
    std::optional<BagMessage> msg = stream->next();
    if (!msg) return false;
    m = std::move(msg->measurement);
    return true;
  };
  const FrameCallback on_frame = [&](const FrameResult& frame) {
    ++frames;
    if (frame.colored_map) colored = frame.colored_map;
    if (!frame.warning.empty() && warned[frame.stats.outcome]++ < args.max_warnings) {
      progress.endLine();
      std::fprintf(stderr, "  warning: frame %lld skipped (%s): %s\n",
                   static_cast<long long>(frame.stats.frame), toString(frame.stats.outcome),
                   frame.warning.c_str());
    }
    std::vector<CsvCell> row;
    for (const FrameLogValue& v : frameLogRow(frame, layout)) row.push_back(toCell(v));
    Status s = csv->writeRow(row);
    if (s.ok() && frame.hasPose()) {
      StampedPose pose;
      pose.t_ns = frame.state.t_ns;
      pose.T_w_b.linear() = frame.state.R_w_b;
      pose.T_w_b.translation() = frame.state.p_w;
      s = tum->append(pose);
      if (s.ok()) {
        std::vector<CsvCell> cov_row;
        for (const FrameLogValue& v : covarianceLogRow(frame, layout)) cov_row.push_back(toCell(v));
        s = cov_csv->writeRow(cov_row);
      }
    }
    if (!s.ok()) {
      write_error = s.error();
      return false;
    }
    progress.update(bag_seconds(frame.stats.t_ns), total_s, frames);
    return true;
  };

  RunOptions run_options;
  run_options.keep_trajectory = false;  // written as it goes
  const Clock::time_point t_start = Clock::now();
  const RunSummary summary = runEstimator(source, *rig, config, on_frame, run_options);
  const double wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  progress.update(total_s, total_s, frames);
  progress.finish();
  if (!summary.config_warning.empty()) {
    std::fprintf(stderr, "  warning: %s\n", summary.config_warning.c_str());
  }

  // The map at the end (also after a read error: what was estimated so far stays usable).
  MapCloud map;
  map.p_w = summary.map_cloud.points();
  map.intensity = summary.map_cloud.intensities();
  const Status pcd = writeMapPcd(dir + "map.pcd", map);
  const Status ply = writeMapPly(dir + "map.ply", map);
  Status colored_pcd, colored_ply;
  MapCloud colored_cloud;
  if (config.vision.enabled) {
    if (colored) {
      colored_cloud.p_w = colored->points();
      colored_cloud.intensity = colored->intensities();
      colored_cloud.rgb = colored->colors();
    }
    colored_pcd = writeMapPcd(dir + "colored_map.pcd", colored_cloud);
    colored_ply = writeMapPly(dir + "colored_map.ply", colored_cloud);
  }
  const Status tum_closed = tum->close();
  const Status csv_closed = csv->close();
  const Status cov_closed = cov_csv->close();

  std::printf("\nsummary (%.1f s wall, %lld measurements)\n", wall_s,
              static_cast<long long>(summary.measurements));
  std::printf("frames\n%s", formatReport(summary.estimator).c_str());
  for (const auto& [outcome, n] : warned) {
    if (n > args.max_warnings) {
      std::printf("  (%lld more '%s' warnings not shown)\n",
                  static_cast<long long>(n - args.max_warnings), toString(outcome));
    }
  }
  printPacketReport(summary.packets);
  const BagReadStats& bag_stats = stream->stats();
  std::printf("bag\n  %-28s %llu\n", "messages decoded",
              static_cast<unsigned long long>(bag_stats.decoded()));
  if (bag_stats.skipped_malformed()) {
    std::printf("  %-28s %llu\n", "messages malformed (skipped)",
                static_cast<unsigned long long>(bag_stats.skipped_malformed()));
  }
  std::printf("time per frame (frames with a pose)\n");
  std::printf("  %-28s mean %.2f ms  p95 %.2f ms  (n=%zu)\n", "whole frame",
              RunSummary::mean(summary.frame_ms), RunSummary::percentile(summary.frame_ms, 0.95),
              summary.frame_ms.size());
  std::printf("  %-28s mean %.2f ms  p95 %.2f ms\n", "LiDAR update",
              RunSummary::mean(summary.update_ms), RunSummary::percentile(summary.update_ms, 0.95));
  std::printf("outputs\n  %strajectory.tum (%zu poses)\n  %sframes.csv\n  %scovariance.csv\n",
              dir.c_str(), tum->lines_written(), dir.c_str(), dir.c_str());
  if (pcd.ok()) std::printf("  %smap.pcd (%zu points)\n", dir.c_str(), map.size());
  if (ply.ok()) std::printf("  %smap.ply\n", dir.c_str());
  if (config.vision.enabled && colored_pcd.ok()) {
    std::printf("  %scolored_map.pcd/.ply (%zu colored points)\n", dir.c_str(),
                colored_cloud.size());
  }

  int code = kExitOk;
  for (const Status* s : std::initializer_list<const Status*>{
           &pcd, &ply, &colored_pcd, &colored_ply, &tum_closed, &csv_closed, &cov_closed}) {
    if (!s->ok()) code = reportFailure("run", s->error());
  }
  if (!write_error.empty()) code = reportFailure("run", write_error + " (run stopped)");
  if (stream->failed())
    code = reportFailure("run", args.bag_path + ": " + stream->error() + " (run stopped)");
  if (interrupt.interrupted()) {
    std::fprintf(stderr,
                 "omnilivo run: interrupted by %s after %lld frames; the outputs hold what was "
                 "processed\n",
                 signalName(interrupt.signal()), static_cast<long long>(frames));
    return interruptExitCode(interrupt.signal());
  }
  if (summary.estimator.poses() == 0) {
    code = reportFailure(
        "run", "no pose was estimated" + (summary.estimator.imu_init_message.empty()
                                              ? std::string()
                                              : ": " + summary.estimator.imu_init_message));
  }
  return code;
}

}  // namespace

Command addRunCommand(CLI::App& parent) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* app = parent.add_subcommand(
      "run", "run the estimator on a ROS1 bag: trajectory.tum, frames.csv, map.pcd/.ply");
  app->add_option("bag", args->bag_path, "ROS1 bag with IMU and LiDAR topics")->required();
  app->add_option("--calib", args->calib_path, "rig calibration YAML (topics, extrinsics, IMU)")
      ->required();
  app->add_option("--config", args->config_path,
                  "estimator preset YAML (estimator/config/*.yaml); default: built-in defaults");
  app->add_option("--vision", args->vision, "vision update on|off (default: the preset's)")
      ->check(CLI::IsMember({"on", "off"}));
  app->add_option("-o,--output", args->out_dir, "output directory (created if missing)")
      ->required();
  app->add_option("--max-warnings", args->max_warnings, "warnings shown per kind of skip")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app->add_flag("-q,--quiet", args->quiet, "no progress line");
  return Command{app, [args] { return runRun(*args); }};
}

}  // namespace omnilivo::cli
