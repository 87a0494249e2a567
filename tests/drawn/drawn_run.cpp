#include "tests/drawn/drawn_run.h"

#include <chrono>
#include <deque>
#include <ios>
#include <sstream>
#include <string>
#include <utility>

#include "estimator/io/estimator_config_yaml.h"
#include "estimator/pipeline/estimator_runner.h"
#include "sim/scenario/scenario_yaml.h"

namespace omnilivo::drawn {
namespace {

DrawnRunTally& tally() {
  static DrawnRunTally t;
  return t;
}

Eigen::Isometry3d poseOf(const PoseDerivatives& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R_w_b;
  T.translation() = s.p_w;
  return T;
}

/// The simulator's settings for a drawn run: cameras rendered (gray only, as a bag without
/// --rgb-topics carries), the drawn read noise, one render thread (the machine is shared).
SequenceOptions sequenceOptions(const DrawnRunOptions& options) {
  SequenceOptions o;
  o.cameras = true;
  o.rgb = false;
  o.image_noise_sigma_dn = options.image_noise_sigma_dn;
  o.render_threads = 1;
  return o;
}

}  // namespace

std::string presetPath(const DrawnRunOptions& options) {
  if (!options.preset.empty() && options.preset.front() == '/') return options.preset;
  return std::string(OMNILIVO_SOURCE_DIR) + "/" + options.preset;
}

Eigen::Isometry3d DrawnRun::truthAt(int64_t t_ns) const {
  return poseOf(trajectory->State(static_cast<double>(t_ns - t0_ns) * 1e-9));
}

Trajectory DrawnRun::estimate() const {
  Trajectory out;
  for (const DrawnFrame& f : frames) {
    if (!f.has_pose) continue;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = f.state.R_w_b;
    T.translation() = f.state.p_w;
    out.push_back(StampedPose{f.stats.t_ns, T});
  }
  return out;
}

Trajectory DrawnRun::truthAtEstimates() const {
  Trajectory out;
  for (const DrawnFrame& f : frames) {
    if (f.has_pose) out.push_back(StampedPose{f.stats.t_ns, f.T_w_b_true});
  }
  return out;
}

namespace {

/// What a run depends on: the scenario's YAML, the mounts bit for bit (a YAML number can stand for
/// two neighbouring doubles of a rotation), and the options.
std::string runKey(const Scenario& scenario, const DrawnRunOptions& options) {
  std::ostringstream key;
  key << scenarioToYaml(scenario) << "\n"
      << options.preset << " " << options.vision << " " << std::hexfloat
      << options.image_noise_sigma_dn << " " << options.record_tracks;
  auto bits = [&key](const Eigen::Isometry3d& T) {
    for (int i = 0; i < 16; ++i) key << " " << T.matrix().data()[i];
  };
  for (const ScenarioCamera& c : scenario.rig.cameras) bits(c.T_b_c);
  bits(scenario.lidar.T_b_l);
  return key.str();
}

/// The last few runs by key: shrinking reruns a case after changing a draw the scenario does not
/// use (a camera beyond the count, the yaw of a ring), and a run is deterministic.
class RunCache {
 public:
  const DrawnRun* find(const std::string& key) const {
    for (const auto& [k, run] : runs_) {
      if (k == key) return &run;
    }
    return nullptr;
  }
  void add(std::string key, const DrawnRun& run) {
    if (runs_.size() >= kSize) runs_.pop_front();
    runs_.emplace_back(std::move(key), run);
  }

 private:
  static constexpr size_t kSize = 4;
  std::deque<std::pair<std::string, DrawnRun>> runs_;
};

RunCache& cache() {
  static RunCache c;
  return c;
}

DrawnRun simulateAndEstimate(const Scenario& scenario, const DrawnRunOptions& options) {
  const auto t_start = std::chrono::steady_clock::now();
  DrawnRun run;
  Result<EstimatorConfig> config = loadEstimatorConfig(presetPath(options));
  if (!config.ok()) {
    run.error = config.error();
    return run;
  }
  run.config = std::move(config).value();
  run.config.vision.enabled = options.vision;
  run.config.vision.record_tracks = options.record_tracks;
  Result<std::unique_ptr<SequenceSimulator>> created =
      SequenceSimulator::create(scenario, sequenceOptions(options));
  if (!created.ok()) {
    run.error = created.error();
    return run;
  }
  SequenceSimulator& sim = **created;
  run.scenario = sim.scenario();
  run.rig = sim.rig();
  run.t0_ns = sim.t_begin_ns();
  run.trajectory = std::make_shared<SplineTrajectory>(sim.trajectory());
  run.noise =
      DrawnNoise{run.scenario.imu, run.scenario.lidar.range_noise_m, options.image_noise_sigma_dn};

  const MeasurementSource source = [&](SensorMeasurement& m) {
    SimStep step;
    if (!sim.next(step)) return false;
    if (step.camera) run.camera_truth.push_back(std::move(*step.camera));
    m = std::move(step.measurement);
    return true;
  };
  const FrameCallback on_frame = [&](const FrameResult& f) {
    DrawnFrame d;
    d.stats = f.stats;
    d.has_pose = f.hasPose();
    if (d.has_pose) {
      d.state = f.state;
      d.covariance = f.covariance;
    }
    const PoseDerivatives truth =
        run.trajectory->State(static_cast<double>(f.stats.t_ns - run.t0_ns) * 1e-9);
    d.T_w_b_true = poseOf(truth);
    d.v_w_true = truth.v_w;
    run.frames.push_back(std::move(d));
    return true;
  };
  RunOptions run_options;
  run_options.keep_trajectory = false;
  run_options.keep_map_cloud = false;
  const RunSummary summary = runEstimator(source, run.rig, run.config, on_frame, run_options);
  if (!sim.error().empty()) run.error = "simulation: " + sim.error();
  run.report = summary.estimator;
  run.config_warning = summary.config_warning;
  run.faults = sim.fault_stats();
  run.sequence = sim.stats();
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return run;
}

}  // namespace

DrawnRun runDrawnUncached(const Scenario& scenario, const DrawnRunOptions& options) {
  DrawnRun run = simulateAndEstimate(scenario, options);
  ++tally().runs;
  tally().wall_s += run.wall_s;
  return run;
}

DrawnRun runDrawn(const Scenario& scenario, const DrawnRunOptions& options) {
  std::string key = runKey(scenario, options);
  if (const DrawnRun* cached = cache().find(key)) {
    ++tally().reused;
    return *cached;
  }
  DrawnRun run = simulateAndEstimate(scenario, options);
  ++tally().runs;
  tally().wall_s += run.wall_s;
  if (run.ok()) cache().add(std::move(key), run);
  return run;
}

DrawnRunTally drawnRunTally() { return tally(); }

void countDrawnRun(double wall_s) {
  ++tally().runs;
  tally().wall_s += wall_s;
}

}  // namespace omnilivo::drawn
