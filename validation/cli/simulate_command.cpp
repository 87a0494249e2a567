// `omnilivo simulate SCENARIO.yaml -o DIR [--size ci|full] [--seed N]
//  [--lidar-format custom|pointcloud2] [--compression none|lz4|bz2] [--no-cameras] ...`:
// renders a scenario into DIR/sequence.bag + calib.yaml + ground truth
// (sim/sequence/sequence_writer.h), with a progress bar on stderr (simulated-time fraction, x real
// time, ETA), then a summary of what was written. A bad scenario file or a broken scene is a
// message and exit code 1; SIGINT stops early with the files closed and valid (exit 130).

#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "validation/cli/command.h"

#ifdef OMNILIVO_HAVE_SIM
#include <sys/resource.h>

#include <filesystem>

#include "estimator/io/calibration_yaml.h"
#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_writer.h"
#include "validation/cli/interrupt.h"
#include "validation/cli/progress_bar.h"
#endif

namespace omnilivo::cli {
namespace {

struct SimulateArgs {
  std::string scenario_path;
  std::string out_dir;
  std::string size;  // "", "ci", "full"
  std::optional<uint64_t> seed;
  std::string lidar_format = "custom";
  std::string compression = "lz4";
  bool no_cameras = false;
  bool rgb_topics = false;
  std::optional<double> duration_s;
  double image_scale = 1.0;
  int max_image_width = 0;
  int lidar_points = 0;
  int msaa = -1;
  double image_noise_dn = 1.0;
  bool quiet = false;
};

#ifdef OMNILIVO_HAVE_SIM

std::string megabytes(uintmax_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

void printSummary(const SequenceWriteSummary& s, const std::string& compression) {
  std::printf("%s %s\n", s.stopped ? "stopped early, wrote" : "wrote", s.dir.c_str());
  std::printf("  %-24s %s (%s)\n", "sequence.bag", megabytes(s.bag_bytes).c_str(),
              compression.c_str());
  for (const auto& [topic, n] : s.messages) {
    std::printf("    %-28s %8lld messages\n", topic.c_str(), static_cast<long long>(n));
  }
  std::printf("  %-24s %zu cameras, LiDAR %s on %s, IMU on %s\n", "calib.yaml",
              s.rig.cameras.size(), lidarTypeName(s.rig.lidar.type), s.rig.lidar.topic.c_str(),
              s.rig.imu.topic.c_str());
  std::printf("  %-24s %lld poses (IMU rate)\n", "groundtruth.tum",
              static_cast<long long>(s.imu_samples));
  std::printf("  %-24s %lld rows (t, p, q, v, omega, bg, ba)\n", "groundtruth_state.csv",
              static_cast<long long>(s.imu_samples));
  std::printf("  %-24s %lld rows (per camera frame)\n", "exposure.csv",
              static_cast<long long>(s.images));
  std::printf("  %-24s the resolved scenario\n", "scenario.yaml");
  std::printf("  total %s in %zu files\n", megabytes(s.total_bytes).c_str(), s.files.size());
  std::printf("counts: %lld IMU samples, %lld scans (%lld points), %lld images\n",
              static_cast<long long>(s.imu_samples), static_cast<long long>(s.scans),
              static_cast<long long>(s.points), static_cast<long long>(s.images));
  const double rtf = s.wall_seconds > 0 ? s.sim_seconds / s.wall_seconds : 0.0;
  std::printf("simulated %.2f s in %.2f s wall = %.2fx real time\n", s.sim_seconds, s.wall_seconds,
              rtf);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double cpu = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
                     1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  std::printf("cpu time %.2f s (all threads; wall exceeds it when the machine is shared)\n", cpu);
  const SequenceStats& t = s.sensors;
  std::printf(
      "wall time: setup %.2f s, rendering %.2f s, image formation %.2f s, ray casting %.2f s, "
      "IMU %.2f s, writing %.2f s\n",
      s.setup_seconds, t.render_seconds, t.formation_seconds, t.lidar_seconds, t.imu_seconds,
      s.write_seconds);
}

int runSimulate(const SimulateArgs& args) {
  std::optional<ScenarioSize> size;
  if (args.size == "ci") size = ScenarioSize::kCi;
  if (args.size == "full") size = ScenarioSize::kFull;
  Result<Scenario> scenario = loadScenarioYaml(args.scenario_path, size);
  if (!scenario.ok()) return reportFailure("simulate", scenario.error());

  SequenceOptions sim;
  sim.seed = args.seed;
  sim.duration_s = args.duration_s;
  sim.cameras = !args.no_cameras;
  sim.image_scale = args.image_scale;
  sim.max_image_width = args.max_image_width;
  sim.lidar_points_per_scan = args.lidar_points;
  sim.msaa_samples = args.msaa;
  sim.image_noise_sigma_dn = args.image_noise_dn;
  SequenceWriterOptions out;
  out.lidar_format = args.lidar_format == "pointcloud2" ? LidarBagFormat::kPointCloud2
                                                        : LidarBagFormat::kLivoxCustom;
  out.compression = args.compression == "none"  ? BagCompression::kNone
                    : args.compression == "bz2" ? BagCompression::kBz2
                                                : BagCompression::kLz4;
  out.rgb_topics = args.rgb_topics;

  const Scenario& sc = *scenario;
  std::printf("omnilivo simulate\n  scenario  %s ('%s', seed %llu, size %s)\n  scene     %s\n",
              args.scenario_path.c_str(), sc.name.c_str(),
              static_cast<unsigned long long>(args.seed.value_or(sc.seed)),
              sc.size == ScenarioSize::kCi ? "ci" : "full", sc.scene.c_str());
  std::printf("  sensors   %zu cameras%s, LiDAR %s, IMU %.0f Hz\n  output    %s\n",
              sc.rig.cameras.size(), args.no_cameras ? " (off: --no-cameras)" : "",
              sc.lidar.pattern == LidarPattern::kMid360 ? "mid360" : "spinning", sc.imu.rate_hz,
              args.out_dir.c_str());
  std::fflush(stdout);

  InterruptGuard interrupt;
  ProgressBar bar("  simulating", !args.quiet);
  const SequenceProgress progress = [&](double done_s, double total_s) {
    bar.update(done_s, total_s);
    return !interrupt.interrupted();
  };
  Result<SequenceWriteSummary> summary = writeSequence(sc, sim, out, args.out_dir, progress);
  bar.finish();
  if (!summary.ok()) return reportFailure("simulate", summary.error());
  printSummary(*summary, args.compression);
  if (summary->stopped && interrupt.interrupted()) {
    std::fprintf(stderr, "omnilivo simulate: stopped by %s\n", signalName(interrupt.signal()));
    return interruptExitCode(interrupt.signal());
  }
  return kExitOk;
}

#else

int runSimulate(const SimulateArgs&) {
  return reportFailure("simulate",
                       "this omnilivo was built without the simulator (OMNILIVO_BUILD_SIM=OFF)");
}

#endif

}  // namespace

Command addSimulateCommand(CLI::App& parent) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* app = parent.add_subcommand(
      "simulate", "render a scenario into a ROS1 bag, calibration and ground truth");
  app->add_option("scenario", args->scenario_path, "scenario YAML (scenes/scenarios/*.yaml)")
      ->required();
  app->add_option("-o,--output", args->out_dir, "output directory")->required();
  app->add_option("--size", args->size, "ci or full (default: the file's size)")
      ->check(CLI::IsMember({"ci", "full"}));
  app->add_option("--seed", args->seed, "override the scenario's seed");
  app->add_option("--lidar-format", args->lidar_format, "custom (Livox CustomMsg) or pointcloud2")
      ->check(CLI::IsMember({"custom", "pointcloud2"}));
  app->add_option("--compression", args->compression, "bag chunk compression")
      ->check(CLI::IsMember({"none", "lz4", "bz2"}));
  app->add_flag("--no-cameras", args->no_cameras, "no rendering: IMU + LiDAR only (fast)");
  app->add_flag("--rgb-topics", args->rgb_topics, "also write <camera topic>_rgb (rgb8)");
  app->add_option("--duration", args->duration_s, "override the duration [s]")
      ->check(CLI::PositiveNumber);
  app->add_option("--image-scale", args->image_scale, "scale every camera's resolution, (0, 1]")
      ->check(CLI::Range(1e-3, 1.0));
  app->add_option("--max-width", args->max_image_width, "scale cameras down to this width")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--lidar-points", args->lidar_points, "override the LiDAR points per scan")
      ->check(CLI::NonNegativeNumber);
  app->add_option("--msaa", args->msaa, "render multisamples (default: the scene's, MuJoCo 4)")
      ->check(CLI::Range(0, 16));
  app->add_option("--image-noise", args->image_noise_dn, "image read noise sigma [8-bit DN]")
      ->check(CLI::Range(0.0, 255.0));
  app->add_flag("-q,--quiet", args->quiet, "no progress bar");
  return Command{app, [args] { return runSimulate(*args); }};
}

}  // namespace omnilivo::cli
