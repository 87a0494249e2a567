// `omnilivo run BAG --calib CALIB.yaml [--config PRESET.yaml] [--vision on|off] -o DIR`: the
// estimator on a ROS1 bag. Streams the bag's IMU and LiDAR messages (topics from the
// calibration) through the packet builder into the Estimator (runEstimator,
// estimator/pipeline/estimator_runner.h) and writes
//   DIR/trajectory.tum   flushed per pose
//   DIR/frames.csv       flushed per row
//   DIR/covariance.csv   the pose covariance blocks of every pose (estimator/pipeline/frame_log.h),
//                        flushed per row
//   DIR/map.pcd, .ply    at the end
// With vision on the camera topics are read too, and DIR/colored_map.pcd and .ply are written as
// well. A progress line on the terminal, then a summary with the skip counts and the per-frame
// times (run_summary.h). SIGINT/SIGTERM stop the run cleanly: the outputs hold what was
// processed (map included) and the exit status is 128 + signal (interrupt.h).
//
// runRun wires the stages: load the setup -> create DIR -> open the bag and the outputs -> print
// the header -> run the estimator -> write the maps -> close the outputs -> print the summary ->
// the exit status.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/csv.h"
#include "estimator/io/estimator_config_yaml.h"
#include "estimator/io/map_io.h"
#include "estimator/io/rosbag/bag_reader.h"
#include "estimator/io/tum.h"
#include "estimator/pipeline/estimator_runner.h"
#include "estimator/pipeline/frame_log.h"
#include "validation/cli/command.h"
#include "validation/cli/interrupt.h"
#include "validation/cli/progress_bar.h"
#include "validation/cli/run_summary.h"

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

// The rig and the estimator preset of a run, --vision applied.
struct RunSetup {
  RigCalib rig;
  EstimatorConfig config;
};

// The bag and the stream of its messages the run reads.
struct RunBag {
  BagReader reader;
  BagMessageStream stream;
};

// The files written as the run goes.
struct RunOutputs {
  TumWriter tum;         // DIR/trajectory.tum
  CsvWriter frames;      // DIR/frames.csv
  CsvWriter covariance;  // DIR/covariance.csv
};

// Whether closing the streamed outputs flushed them completely.
struct ClosedOutputs {
  Status tum, frames, covariance;
};

CsvCell toCell(const FrameLogValue& v) {
  if (const auto* i = std::get_if<int64_t>(&v)) return CsvCell(static_cast<long long>(*i));
  if (const auto* d = std::get_if<double>(&v)) return CsvCell(*d);
  return CsvCell(std::get<std::string>(v));
}

std::vector<CsvCell> toCells(const std::vector<FrameLogValue>& values) {
  std::vector<CsvCell> row;
  for (const FrameLogValue& v : values) row.push_back(toCell(v));
  return row;
}

// Calibration, preset (built-in defaults without --config) and --vision; `--vision on` needs
// cameras, and without --vision a calibration without cameras runs LIO only.
Result<RunSetup> loadRunSetup(const RunArgs& args) {
  auto rig = loadRigCalib(args.calib_path);
  if (!rig) return Error{rig.error()};
  EstimatorConfig config;
  if (!args.config_path.empty()) {
    auto loaded = loadEstimatorConfig(args.config_path);
    if (!loaded) return Error{loaded.error()};
    config = *loaded;
  }
  if (args.vision == "on" && rig->cameras.empty()) {
    return Error{args.calib_path + ": --vision on needs cameras in the calibration (it has none)"};
  }
  if (!args.vision.empty()) config.vision.enabled = args.vision == "on";
  // The preset's vision with a calibration without cameras: LIO only (recorded in config.yaml).
  if (rig->cameras.empty()) config.vision.enabled = false;
  return RunSetup{std::move(*rig), config};
}

Status createOutputDir(const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    return Error{out_dir + ": cannot create the output directory" +
                 (ec ? " (" + ec.message() + ")" : "")};
  }
  return Status::success();
}

// Vision off: the IMU and LiDAR topics only, no image decoding; vision on: every camera too.
Result<RunBag> openBag(const std::string& bag_path, const RunSetup& setup) {
  auto reader = BagReader::open(bag_path);
  if (!reader) return Error{reader.error()};
  BagReadOptions read_options;
  read_options.topics = {setup.rig.imu.topic, setup.rig.lidar.topic};
  if (setup.rig.imu.topic == setup.rig.lidar.topic) read_options.topics.pop_back();
  if (setup.config.vision.enabled) read_options = readOptionsForRig(setup.rig);
  auto stream = reader->read(read_options);
  if (!stream) return Error{reader->path() + ": " + stream.error()};
  return RunBag{std::move(*reader), std::move(*stream)};
}

// config.yaml (the resolved configuration, every key), trajectory.tum, frames.csv, covariance.csv.
Result<RunOutputs> openOutputs(const std::string& dir, const EstimatorConfig& config) {
  const Status config_written = writeEstimatorConfig(dir + "config.yaml", config);
  if (!config_written.ok()) return Error{config_written.error()};
  auto tum = TumWriter::open(dir + "trajectory.tum");
  if (!tum) return Error{tum.error()};
  auto frames = CsvWriter::open(dir + "frames.csv", frameLogHeader());
  if (!frames) return Error{frames.error()};
  auto covariance = CsvWriter::open(dir + "covariance.csv", covarianceLogHeader());
  if (!covariance) return Error{covariance.error()};
  return RunOutputs{std::move(*tum), std::move(*frames), std::move(*covariance)};
}

void printRunHeader(const RunArgs& args, const BagReader& reader, const EstimatorConfig& config) {
  std::printf(
      "omnilivo run\n  bag          %s  (%.1f s)\n  calibration  %s\n  preset       %s\n"
      "  output       %s\n  mode         %s\n",
      args.bag_path.c_str(), (reader.end_ns() - reader.begin_ns()) * 1e-9, args.calib_path.c_str(),
      args.config_path.empty() ? "(built-in defaults: estimator/config/default.yaml)"
                               : args.config_path.c_str(),
      args.out_dir.c_str(),
      config.vision.enabled ? "LiDAR-inertial-visual (vision on)" : "LiDAR-inertial (vision off)");
  std::fflush(stdout);
}

// One frame's rows: frames.csv always, trajectory.tum and covariance.csv for a frame with a pose.
Status writeFrame(const FrameResult& frame, const StateLayout& layout, RunOutputs* outputs) {
  Status s = outputs->frames.writeRow(toCells(frameLogRow(frame, layout)));
  if (s.ok() && frame.hasPose()) {
    StampedPose pose;
    pose.t_ns = frame.state.t_ns;
    pose.T_w_b.linear() = frame.state.R_w_b;
    pose.T_w_b.translation() = frame.state.p_w;
    s = outputs->tum.append(pose);
    if (s.ok()) s = outputs->covariance.writeRow(toCells(covarianceLogRow(frame, layout)));
  }
  return s;
}

// Runs the estimator over the bag, streaming every frame to the outputs, with a progress line on
// stderr (seconds of the bag done, frames per wall second) and the first max_warnings warnings
// of each kind of skipped frame. Reading stops at an interrupt or when writing fails.
EstimatorRun runWithProgress(const RunArgs& args, const RunSetup& setup, RunBag* bag,
                             RunOutputs* outputs, const InterruptGuard& interrupt) {
  ProgressBar progress("  running", !args.quiet);
  progress.showCount("frames");
  const int64_t begin_ns = bag->reader.begin_ns();
  const double total_s = std::max(0.0, static_cast<double>(bag->reader.end_ns() - begin_ns) * 1e-9);
  const auto bag_seconds = [&](int64_t t_ns) {
    return std::max(0.0, static_cast<double>(t_ns - begin_ns) * 1e-9);
  };
  const StateLayout layout(static_cast<int>(setup.rig.cameras.size()));
  EstimatorRun run;

  const MeasurementSource source = [&](SensorMeasurement& m) {
    if (interrupt.interrupted()) return false;
    std::optional<BagMessage> msg = bag->stream.next();
    if (!msg) return false;
    m = std::move(msg->measurement);
    return true;
  };
  const FrameCallback on_frame = [&](const FrameResult& frame) {
    ++run.frames;
    if (frame.colored_map) run.colored = frame.colored_map;
    if (!frame.warning.empty() && run.warned[frame.stats.outcome]++ < args.max_warnings) {
      progress.endLine();
      std::fprintf(stderr, "  warning: frame %lld %s (%s): %s\n",
                   static_cast<long long>(frame.stats.frame),
                   frame.hasPose() ? "without LiDAR update" : "skipped",
                   toString(frame.stats.outcome), frame.warning.c_str());
    }
    const Status s = writeFrame(frame, layout, outputs);
    if (!s.ok()) {
      run.write_error = s.error();
      return false;
    }
    progress.update(bag_seconds(frame.stats.t_ns), total_s, run.frames);
    return true;
  };

  RunOptions run_options;
  run_options.keep_trajectory = false;  // written as it goes
  const Clock::time_point t_start = Clock::now();
  run.summary = runEstimator(source, setup.rig, setup.config, on_frame, run_options);
  run.wall_s = std::chrono::duration<double>(Clock::now() - t_start).count();
  progress.update(total_s, total_s, run.frames);
  progress.finish();
  if (!run.summary.config_warning.empty()) {
    std::fprintf(stderr, "  warning: %s\n", run.summary.config_warning.c_str());
  }
  return run;
}

// The maps at the end, also after a read error or an interrupt: what was estimated so far stays
// usable. Vision on: the colored map too (empty when the estimator made none).
RunMapFiles writeMaps(const std::string& dir, const EstimatorRun& run, bool vision_enabled) {
  RunMapFiles files;
  MapCloud map;
  map.p_w = run.summary.map_cloud.points();
  map.intensity = run.summary.map_cloud.intensities();
  files.pcd = writeMapPcd(dir + "map.pcd", map);
  files.ply = writeMapPly(dir + "map.ply", map);
  files.map_points = map.size();
  if (vision_enabled) {
    MapCloud colored;
    if (run.colored) {
      colored.p_w = run.colored->points();
      colored.intensity = run.colored->intensities();
      colored.rgb = run.colored->colors();
    }
    files.colored_written = true;
    files.colored_pcd = writeMapPcd(dir + "colored_map.pcd", colored);
    files.colored_ply = writeMapPly(dir + "colored_map.ply", colored);
    files.colored_points = colored.size();
  }
  return files;
}

ClosedOutputs closeOutputs(RunOutputs* outputs) {
  ClosedOutputs closed;
  closed.tum = outputs->tum.close();
  closed.frames = outputs->frames.close();
  closed.covariance = outputs->covariance.close();
  return closed;
}

// Every failure is reported (maps, closing, writing, reading); an interrupt decides the exit
// status (128 + signal); a run without any pose fails.
int runExitCode(const RunArgs& args, const EstimatorRun& run, const RunBag& bag,
                const RunMapFiles& maps, const ClosedOutputs& closed,
                const InterruptGuard& interrupt) {
  int code = kExitOk;
  for (const Status* s : std::initializer_list<const Status*>{
           &maps.pcd, &maps.ply, &maps.colored_pcd, &maps.colored_ply, &closed.tum, &closed.frames,
           &closed.covariance}) {
    if (!s->ok()) code = reportFailure("run", s->error());
  }
  if (!run.write_error.empty()) code = reportFailure("run", run.write_error + " (run stopped)");
  if (bag.stream.failed()) {
    code = reportFailure("run", args.bag_path + ": " + bag.stream.error() + " (run stopped)");
  }
  if (interrupt.interrupted()) {
    std::fprintf(stderr,
                 "omnilivo run: interrupted by %s after %lld frames; the outputs hold what was "
                 "processed\n",
                 signalName(interrupt.signal()), static_cast<long long>(run.frames));
    return interruptExitCode(interrupt.signal());
  }
  if (run.summary.estimator.poses() == 0) {
    code = reportFailure(
        "run", "no pose was estimated" + (run.summary.estimator.imu_init_message.empty()
                                              ? std::string()
                                              : ": " + run.summary.estimator.imu_init_message));
  }
  return code;
}

int runRun(const RunArgs& args) {
  auto setup = loadRunSetup(args);
  if (!setup) return reportFailure("run", setup.error());
  const Status dir_created = createOutputDir(args.out_dir);
  if (!dir_created.ok()) return reportFailure("run", dir_created.error());
  const std::string dir = args.out_dir + "/";
  auto bag = openBag(args.bag_path, *setup);
  if (!bag) return reportFailure("run", bag.error());
  auto outputs = openOutputs(dir, setup->config);
  if (!outputs) return reportFailure("run", outputs.error());
  printRunHeader(args, bag->reader, setup->config);

  const InterruptGuard interrupt;  // SIGINT/SIGTERM: stop reading, then flush as at the end
  const EstimatorRun run = runWithProgress(args, *setup, &bag.value(), &outputs.value(), interrupt);
  const RunMapFiles maps = writeMaps(dir, run, setup->config.vision.enabled);
  const ClosedOutputs closed = closeOutputs(&outputs.value());
  printRunSummary(run, args.max_warnings, bag->stream.stats(), dir, outputs->tum.lines_written(),
                  maps);
  return runExitCode(args, run, *bag, maps, closed, interrupt);
}

}  // namespace

Command addRunCommand(CLI::App& parent) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* app = parent.add_subcommand(
      "run", "run the estimator on a ROS1 bag: trajectory.tum, frames.csv, map.pcd/.ply");
  app->add_option("bag", args->bag_path, "ROS1 bag with IMU and LiDAR topics")->required();
  app->add_option("--calib", args->calib_path, "rig calibration YAML (topics, extrinsics, IMU)")
      ->required();
  app->add_option(
      "--config", args->config_path,
      "estimator preset YAML (estimator/config/*.yaml); default: the built-in defaults, "
      "which are estimator/config/default.yaml");
  app->add_option("--vision", args->vision,
                  "vision update on|off (default: the preset's; off without cameras)")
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
