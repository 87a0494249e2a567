#include "sim/sequence/sequence_simulator.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <utility>

#include "estimator/core/wall_clock.h"
#include "sim/sensors/lidar_pattern.h"
#include "sim/sensors/lidar_raycaster.h"
#include "sim/world/scene_mesh.h"

namespace omnilivo {
namespace {

constexpr int64_t kNever = std::numeric_limits<int64_t>::max();

Result<std::shared_ptr<const ScanPattern>> makePattern(const ScenarioLidar& l) {
  if (l.pattern == LidarPattern::kMid360) {
    Mid360PatternConfig c;
    c.points_per_second = static_cast<double>(l.points_per_scan) * l.rate_hz;
    c.frame_rate_hz = l.rate_hz;
    c.elevation_min_deg = l.min_elevation_deg;
    c.elevation_max_deg = l.max_elevation_deg;
    c.lines = l.rings;
    auto p = Mid360Pattern::create(c);
    if (!p.ok()) return Error{p.error()};
    return std::shared_ptr<const ScanPattern>(std::move(p).value());
  }
  SpinningPatternConfig c;
  c.rings = l.rings;
  c.elevation_min_deg = l.min_elevation_deg;
  c.elevation_max_deg = l.max_elevation_deg;
  c.columns_per_rev = std::max(1, l.points_per_scan / std::max(1, l.rings));
  c.rotation_hz = l.rate_hz;
  auto p = SpinningPattern::create(c);
  if (!p.ok()) return Error{p.error()};
  return std::shared_ptr<const ScanPattern>(std::move(p).value());
}

Result<std::unique_ptr<LidarSimulator>> makeLidar(const MujocoWorld& world, const Scenario& s) {
  const std::string who = "scenario '" + s.name + "', lidar: ";
  Result<SceneMesh> mesh = buildSceneMesh(world.model(), world.data());
  if (!mesh.ok()) return Error{who + mesh.error()};
  Result<std::unique_ptr<RayCaster>> caster = RayCaster::create(std::move(mesh).value());
  if (!caster.ok()) return Error{who + caster.error()};
  Result<std::shared_ptr<const ScanPattern>> pattern = makePattern(s.lidar);
  if (!pattern.ok()) return Error{who + pattern.error()};
  LidarSimConfig c;
  c.min_range_m = s.lidar.min_range_m;
  c.max_range_m = s.lidar.max_range_m;
  c.range_noise_sigma_m = s.lidar.range_noise_m;
  c.seed = sensorSeed(s.seed, "lidar");
  auto sim = LidarSimulator::create(std::shared_ptr<const RayCaster>(std::move(caster).value()),
                                    *pattern, c);
  if (!sim.ok()) return Error{who + sim.error()};
  return std::move(sim).value();
}

Status checkLights(const MujocoWorld& world, const Scenario& s) {
  const std::vector<std::string> names = world.lightNames();
  for (size_t i = 0; i < s.lighting.size(); ++i) {
    if (std::find(names.begin(), names.end(), s.lighting[i].light) != names.end()) continue;
    std::string known;
    for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
    return Error{"scenario '" + s.name + "', lighting[" + std::to_string(i) + "].light: '" +
                 s.lighting[i].light + "' is not a light of " + world.path() +
                 " (it has: " + known + ")"};
  }
  return Status::success();
}

}  // namespace

Result<std::unique_ptr<SequenceSimulator>> SequenceSimulator::create(
    const Scenario& scenario, const SequenceOptions& options) {
  Result<Scenario> resolved = resolveScenario(scenario, options);
  if (!resolved.ok()) return Error{resolved.error()};
  std::unique_ptr<SequenceSimulator> sim(new SequenceSimulator());
  sim->scenario_ = std::move(resolved).value();
  sim->options_ = options;
  sim->rig_ = sequenceRig(sim->scenario_, options);
  const Scenario& s = sim->scenario_;

  Result<SplineTrajectory> trajectory = buildTrajectory(s);
  if (!trajectory.ok()) return Error{trajectory.error()};
  sim->trajectory_ = std::make_unique<SplineTrajectory>(std::move(trajectory).value());

  Result<std::unique_ptr<MujocoWorld>> world = MujocoWorld::load(s.scene);
  if (!world.ok()) return Error{world.error()};
  sim->world_ = std::move(world).value();
  Status lights = checkLights(*sim->world_, s);
  if (!lights.ok()) return Error{lights.error()};
  for (const LightSchedule& l : s.lighting) sim->light_names_.push_back(l.light);

  if (options.lidar) {
    Result<std::unique_ptr<LidarSimulator>> lidar = makeLidar(*sim->world_, s);
    if (!lidar.ok()) return Error{lidar.error()};
    sim->lidar_ = std::move(lidar).value();
    const int64_t d_ns = std::llround(s.duration_s() * 1e9);
    sim->scan_count_ = d_ns / sim->lidar_->frame_period_ns();
  }
  if (options.cameras && !s.rig.cameras.empty()) {
    CameraRigOptions co;
    co.nominal_exposure_us = options.nominal_exposure_us > 0 ? options.nominal_exposure_us
                                                             : s.rig.cameras[0].exposure_us;
    co.noise_sigma_dn = options.image_noise_sigma_dn;
    co.rgb = options.rgb;
    co.render_threads = options.render_threads;
    co.msaa_samples = options.msaa_samples;
    auto cameras = CameraRigSimulator::create(sim->world_.get(), s, sim->rig_, co);
    if (!cameras.ok()) return Error{"scenario '" + s.name + "': " + cameras.error()};
    sim->cameras_ = std::move(cameras).value();
    if (!(s.rig.camera_rate_hz > 0)) return Error{"scenario '" + s.name + "': camera rate <= 0"};
    sim->trigger_count_ =
        static_cast<int64_t>(std::floor(s.duration_s() * s.rig.camera_rate_hz + 1e-9)) + 1;
  }
  sim->imu_ = std::make_unique<ImuSimulator>(*sim->trajectory_, s.imu, sensorSeed(s.seed, "imu"),
                                             options.t0_ns);
  sim->faults_ = std::make_unique<FaultInjector>(s.faults, s.seed,
                                                 s.imu.rate_hz > 0.0 ? 1.0 / s.imu.rate_hz : 0.0);
  sim->last_t_ns_ = options.t0_ns;
  sim->fetchImu();
  return sim;
}

int64_t SequenceSimulator::stamp(double t_s) const {
  return options_.t0_ns + static_cast<int64_t>(std::llround(t_s * 1e9));
}

double SequenceSimulator::toScenarioSeconds(int64_t t_ns) const {
  return static_cast<double>(t_ns - options_.t0_ns) * 1e-9;
}

int64_t SequenceSimulator::t_end_ns() const { return stamp(duration_s()); }

double SequenceSimulator::done_s() const {
  return std::clamp(toScenarioSeconds(last_t_ns_), 0.0, duration_s());
}

bool SequenceSimulator::fail(const std::string& message) {
  error_ = message;
  return false;
}

bool SequenceSimulator::fetchImu() {
  imu_step_.reset();
  const double rate = scenario_.imu.rate_hz;
  if (!(rate > 0.0)) return false;
  const auto t0 = std::chrono::steady_clock::now();
  double t_s = 0.0;
  int64_t t_true_ns = 0;
  std::optional<ImuSimSample> sample;
  do {  // skipping the samples an imu_drop fault drops
    // The time formula of ImuSimulator::next, so the truth is evaluated where the sample was.
    t_s = trajectory_->t_begin() + static_cast<double>(imu_k_) * (1.0 / rate);
    if (t_s > duration_s() + 1e-9) return false;
    sample = imu_->next();
    if (!sample) return false;
    ++imu_k_;
    t_true_ns = sample->sample.t_ns;
  } while (!faults_->empty() && !faults_->applyImu(&sample->sample));
  const PoseDerivatives state = trajectory_->State(t_s);
  ImuTruth truth;
  truth.t_ns = t_true_ns;  // the true time (a jittered sample's stamp differs)
  truth.T_w_b.linear() = state.R_w_b;
  truth.T_w_b.translation() = state.p_w;
  truth.v_w = state.v_w;
  truth.omega_b = state.omega_b;
  truth.gyro_bias = sample->gyro_bias;
  truth.accel_bias = sample->accel_bias;
  imu_step_.emplace();
  imu_step_->measurement = sample->sample;
  imu_step_->imu = truth;
  stats_.imu_seconds += secondsSince(t0);
  return true;
}

bool SequenceSimulator::emitScan(SimStep& step) {
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t t_start = options_.t0_ns + scan_k_ * lidar_->frame_period_ns();
  const Eigen::Isometry3d T_b_l = scenario_.lidar.T_b_l;
  const PoseAtTime T_w_l_at = [&](int64_t t_ns) {
    const PoseDerivatives s = trajectory_->State(toScenarioSeconds(t_ns));
    Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
    T_w_b.linear() = s.R_w_b;
    T_w_b.translation() = s.p_w;
    return T_w_b * T_b_l;
  };
  LidarScan scan = lidar_->scan(scan_k_, t_start, T_w_l_at);
  for (LidarPoint& p : scan.points) {
    p.intensity = std::clamp(std::round(p.intensity), 0.f, 255.f);
  }
  ++scan_k_;
  ++stats_.scans;
  stats_.points += static_cast<int64_t>(scan.points.size());
  stats_.lidar_seconds += secondsSince(t0);
  last_t_ns_ = scan.t_ns;
  step = SimStep{};
  step.measurement = std::move(scan);
  return true;
}

bool SequenceSimulator::runTrigger() {
  const double t_s = static_cast<double>(trigger_k_) / scenario_.rig.camera_rate_hz;
  const PoseDerivatives state = trajectory_->State(t_s);
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
  T_w_b.linear() = state.R_w_b;
  T_w_b.translation() = state.p_w;
  std::vector<CameraFrame> frames;
  std::vector<CameraTruth> truths;
  Status s = cameras_->trigger(trigger_k_, t_s, stamp(t_s), T_w_b, &frames, &truths);
  if (!s.ok()) return fail(s.error());
  ++trigger_k_;
  for (size_t i = 0; i < frames.size(); ++i) {
    faults_->applyCamera(t_s, &frames[i]);
    SimStep step;
    step.measurement = std::move(frames[i]);
    step.camera = std::move(truths[i]);
    pending_.push_back(std::move(step));
  }
  // Offset stamps: pending frames by stamp (stable: cam_id order at equal stamps).
  std::stable_sort(pending_.begin(), pending_.end(), [](const SimStep& a, const SimStep& b) {
    return std::get<CameraFrame>(a.measurement).t_ns < std::get<CameraFrame>(b.measurement).t_ns;
  });
  stats_.images += static_cast<int64_t>(frames.size());
  stats_.render_seconds = cameras_->render_seconds();
  stats_.formation_seconds = cameras_->formation_seconds();
  return true;
}

bool SequenceSimulator::next(SimStep& step) {
  if (!error_.empty()) return false;
  for (;;) {
    const int64_t t_imu = imu_step_ ? std::get<ImuSample>(imu_step_->measurement).t_ns : kNever;
    const int64_t t_scan = lidar_ && scan_k_ < scan_count_
                               ? options_.t0_ns + scan_k_ * lidar_->frame_period_ns()
                               : kNever;
    // A trigger runs when its earliest frame is due (camera_time_offset < 0 stamps it early).
    const int64_t t_trig =
        cameras_ && trigger_k_ < trigger_count_
            ? stamp(static_cast<double>(trigger_k_) / scenario_.rig.camera_rate_hz) +
                  faults_->minCameraOffsetNs()
            : kNever;
    const int64_t t_frame =
        pending_.empty() ? kNever : std::get<CameraFrame>(pending_.front().measurement).t_ns;
    if (t_imu == kNever && t_scan == kNever && t_trig == kNever && t_frame == kNever) {
      return false;
    }
    // At equal stamps: IMU, LiDAR, then the frames of a trigger already run, then a new trigger.
    if (t_imu <= t_scan && t_imu <= t_frame && t_imu <= t_trig) {
      step = std::move(*imu_step_);
      last_t_ns_ = t_imu;
      ++stats_.imu_samples;
      fetchImu();
      return true;
    }
    if (t_scan <= t_frame && t_scan <= t_trig) {
      const double t_begin_s = toScenarioSeconds(t_scan);
      if (!faults_->empty() &&
          faults_->dropScan(t_begin_s, t_begin_s + lidar_->frame_period_ns() * 1e-9)) {
        ++scan_k_;  // lidar_dropout: not cast at all (scans are seeded per index)
        continue;
      }
      return emitScan(step);
    }
    if (t_frame <= t_trig) {
      step = std::move(pending_.front());
      pending_.pop_front();
      last_t_ns_ = std::max(last_t_ns_, t_frame);
      return true;
    }
    if (!runTrigger()) return false;
    last_t_ns_ = std::max(last_t_ns_, t_trig);
  }
}

bool SequenceSimulator::next(SensorMeasurement& m) {
  SimStep step;
  if (!next(step)) return false;
  m = std::move(step.measurement);
  return true;
}

MeasurementSource SequenceSimulator::asSource() {
  return [this](SensorMeasurement& m) { return next(m); };
}

Result<SimulatedSequence> simulateSequence(const Scenario& scenario,
                                           const SequenceOptions& options) {
  Result<std::unique_ptr<SequenceSimulator>> sim = SequenceSimulator::create(scenario, options);
  if (!sim.ok()) return Error{sim.error()};
  SimulatedSequence out;
  out.scenario = (*sim)->scenario();
  out.rig = (*sim)->rig();
  out.light_names = (*sim)->light_names();
  SimStep step;
  while ((*sim)->next(step)) {
    if (step.imu) out.imu_truth.push_back(*step.imu);
    if (step.camera) out.camera_truth.push_back(*step.camera);
    out.measurements.push_back(std::move(step.measurement));
  }
  if (!(*sim)->error().empty()) return Error{(*sim)->error()};
  out.stats = (*sim)->stats();
  out.fault_stats = (*sim)->fault_stats();
  return out;
}

}  // namespace omnilivo
