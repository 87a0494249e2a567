// Timing of the LIO estimator per frame: MID360-like scans of ~20k points
// cast by the Embree LiDAR simulator (scenario `turning`, cupola scene, cameras off), run through
// Estimator::processPacket on one thread. Prints, per frame, the CPU and wall time of the whole
// processPacket (mean, p95) and its stages (wall, from FrameStats) in a pass that runs nothing
// else, and the best mean of three such passes (per map-error model); then each stage's CPU time
// in a second pass, and the undistortion of a 20k-point scan on its own (CPU, repeated). Asserts
// behaviour only, never time.
//   ./tests/test_bench --gtest_filter='LioFrameBench.*'
// CPU time (CLOCK_THREAD_CPUTIME_ID) is the one-core cost; on a shared machine the wall time
// also holds the time the thread waited for a core.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <string>
#include <vector>

#include "estimator/core/imu_propagation.h"
#include "estimator/core/imu_undistort.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/update/lidar_update.h"
#include "estimator/lidar/update/scan_preprocess.h"
#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_simulator.h"

namespace omnilivo {
namespace {

double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double wallMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

struct Stats {
  double mean = 0.0, p95 = 0.0, max = 0.0;
};

/// Mean, 95th percentile (nearest rank) and max; zeros for an empty sample.
Stats summarize(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  for (double x : v) s.mean += x / static_cast<double>(v.size());
  const size_t rank = static_cast<size_t>(std::ceil(0.95 * static_cast<double>(v.size())));
  s.p95 = v[std::clamp<size_t>(rank, 1, v.size()) - 1];
  s.max = v.back();
  return s;
}

void print(const char* what, const std::vector<double>& v) {
  const Stats s = summarize(v);
  std::printf("[bench] %-44s mean %6.2f ms  p95 %6.2f ms  max %6.2f ms  (%zu)\n", what, s.mean,
              s.p95, s.max, v.size());
}

/// The packets of a simulated sequence, as estimator_runner.cpp forms them with vision off.
std::vector<MeasurementPacket> packetsOf(const SimulatedSequence& seq) {
  PacketBuilderConfig config;
  config.num_cameras = 0;
  config.trigger_source = TriggerSource::kLidarScanEnd;
  PacketAssembler assembler(config);
  const int64_t lidar_offset_ns = std::llround(seq.rig.lidar.time_offset_s * 1e9);
  for (const SensorMeasurement& m : seq.measurements) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) assembler.pushImu(*imu);
    if (const auto* scan = std::get_if<LidarScan>(&m)) {
      LidarScan s = *scan;
      s.t_ns += lidar_offset_ns;
      assembler.pushScan(s);
    }
  }
  assembler.flush();
  return assembler.popAll();
}

TEST(LioFrameBench, Mid360ScansFromTheEmbreeSimulator) {
  const std::string path = std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios/turning.yaml";
  Result<Scenario> scenario = loadScenarioYaml(path);
  ASSERT_TRUE(scenario.ok()) << scenario.error();
  SequenceOptions options;
  options.cameras = false;
  options.duration_s = 8.0;
  options.lidar_points_per_scan = 20000;
  Result<SimulatedSequence> seq = simulateSequence(*scenario, options);
  ASSERT_TRUE(seq.ok()) << seq.error();
  const std::vector<MeasurementPacket> packets = packetsOf(*seq);
  ASSERT_GT(packets.size(), 50u);

  EstimatorConfig config;  // the defaults (estimator/config/default.yaml says the same)
  config.imu_init.window_s = 0.5;
  std::vector<double> cpu, wall, update, undistort, downsample, insert, propagate, points_in;
  std::vector<double> used;
  // Pass 1, processPacket alone: nothing else runs between frames, so the map is as cold or
  // warm in the caches as in `omnilivo run` (the stage re-runs of pass 2 would warm it for the
  // call after them, which would then look cheaper).
  {
    Estimator alone(config, seq->rig);
    for (const MeasurementPacket& p : packets) {
      const double c0 = threadCpuMs(), w0 = wallMs();
      const FrameResult f = alone.processPacket(p);
      const double c1 = threadCpuMs(), w1 = wallMs();
      if (f.stats.outcome != FrameOutcome::kUpdated) continue;
      cpu.push_back(c1 - c0);
      wall.push_back(w1 - w0);
      const StageTimings& t = f.stats.timings;
      update.push_back(t.update_ms);
      undistort.push_back(t.undistort_ms);
      downsample.push_back(t.downsample_ms);
      insert.push_back(t.map_insert_ms + t.prune_ms);
      propagate.push_back(t.propagate_ms);
      points_in.push_back(f.stats.points_in);
      used.push_back(f.stats.points_used);
    }
  }
  // Pass 1 again with the presets' map-error model (estimator/config/default.yaml: the
  // initial_frame tilt gauge and the tracked map epochs, lidar/update/map_epochs.h).
  EstimatorConfig presets = config;
  presets.imu_init.prior.tilt_gauge = TiltGauge::kInitialFrame;
  presets.map.map_error_epochs = true;
  // One whole pass of processPacket alone (a fresh estimator): CPU ms of the updated frames.
  const auto cpuOfPass = [&](const EstimatorConfig& c) {
    std::vector<double> out;
    Estimator alone(c, seq->rig);
    for (const MeasurementPacket& p : packets) {
      const double c0 = threadCpuMs();
      const FrameResult f = alone.processPacket(p);
      if (f.stats.outcome == FrameOutcome::kUpdated) out.push_back(threadCpuMs() - c0);
    }
    return out;
  };
  const std::vector<double> cpu_epochs = cpuOfPass(presets);
  // Two more passes of each: the best of three means filters out the minutes in which a shared
  // machine runs slow; the frames are the same, only their time differs.
  double best_mean = summarize(cpu).mean, best_mean_epochs = summarize(cpu_epochs).mean;
  for (int rep = 0; rep < 2; ++rep) {
    best_mean = std::min(best_mean, summarize(cpuOfPass(config)).mean);
    best_mean_epochs = std::min(best_mean_epochs, summarize(cpuOfPass(presets)).mean);
  }
  // Pass 2, the same frames again with each stage timed on its own.
  Estimator estimator(config, seq->rig);
  // One-core cost of each stage: before the estimator processes a packet, the same stages are
  // re-run on copies of its state (the functions and settings estimator.cpp uses) under the
  // thread CPU clock; the map is only read.
  std::vector<double> cpu_propagate, cpu_undistort, cpu_downsample, cpu_update, cpu_insert;
  VoxelMap shadow(config.map);  // receives the same registered scans, to time insertScan + prune
  std::vector<ScanPoint> prepared;
  const Eigen::Isometry3d& T_b_l = seq->rig.lidar.T_b_l;
  const double min_range = std::max(seq->rig.lidar.min_range_m, config.preprocess.min_range_m);
  const double max_range = std::min(seq->rig.lidar.max_range_m, config.preprocess.max_range_m);
  PropagationConfig propagation = config.propagation;
  propagation.noise.gyroscope_noise_density = seq->rig.imu.gyroscope_noise_density;
  propagation.noise.accelerometer_noise_density = seq->rig.imu.accelerometer_noise_density;
  propagation.noise.gyroscope_random_walk = seq->rig.imu.gyroscope_random_walk;
  propagation.noise.accelerometer_random_walk = seq->rig.imu.accelerometer_random_walk;
  int updated_before = 0;
  std::vector<ScanPoint> last_scan;  // the last prepared scan with its prior, for the repeat
  NavState last_prior;
  Eigen::MatrixXd last_P;
  for (const MeasurementPacket& p : packets) {
    if (updated_before > 0 && p.t_sync_ns > estimator.state().t_ns && !p.points.empty()) {
      NavState x = estimator.state();
      Eigen::MatrixXd P = estimator.covariance();
      ImuTrajectory trajectory;
      double c = threadCpuMs();
      propagateTo(x, P, p.imu, p.t_sync_ns, estimator.layout(), propagation, &trajectory);
      cpu_propagate.push_back(threadCpuMs() - c);
      c = threadCpuMs();
      // As estimator.cpp: downsample the raw points, undistort only the kept ones.
      const RawSelection selection =
          selectAndDownsample(p.points, min_range, max_range, config.preprocess.point_stride, T_b_l,
                              config.preprocess.downsample_voxel_m, config.preprocess.max_points);
      std::vector<TimedPoint> points;
      points.reserve(selection.kept.size());
      for (int i : selection.kept) points.push_back(p.points[static_cast<size_t>(i)]);
      const double gate = threadCpuMs() - c;
      c = threadCpuMs();
      const std::vector<Eigen::Vector3d> p_b =
          undistortTimedPoints(trajectory, p.t_sync_ns, points, T_b_l, config.undistort);
      cpu_undistort.push_back(threadCpuMs() - c);
      c = threadCpuMs();
      std::vector<ScanPoint> scan;
      scan.reserve(p_b.size());
      const Eigen::Isometry3d T_l_b = T_b_l.inverse();
      const LidarPointNoise noise(config.lidar.noise);
      for (const Eigen::Vector3d& q_b : p_b) {
        ScanPoint sp;
        sp.p_l = T_l_b * q_b;
        sp.cov_l = noise.covariance(sp.p_l);
        scan.push_back(sp);
      }
      cpu_downsample.push_back(gate + threadCpuMs() - c);
      prepared = scan;
      last_scan = scan;
      last_prior = x;
      last_P = P;
      c = threadCpuMs();
      lidarUpdate(x, P, estimator.layout(), estimator.map(), scan, T_b_l, config.lidar);
      cpu_update.push_back(threadCpuMs() - c);
    }
    const FrameResult f = estimator.processPacket(p);
    if (f.stats.outcome == FrameOutcome::kUpdated) ++updated_before;
    if (f.stats.outcome == FrameOutcome::kUpdated && !prepared.empty()) {
      const Eigen::Matrix<double, 6, 6> cov_pose = poseCovariance(f.covariance, estimator.layout());
      const double c = threadCpuMs();
      const Matrix6d cov_anchor_w = worldAnchorCovariance(f.state.R_w_b, f.state.p_w, cov_pose);
      shadow.insertScan(scanToWorld(prepared, T_b_l, f.state.R_w_b, f.state.p_w, &cov_pose),
                        &cov_anchor_w);
      shadow.prune(f.state.p_w);
      cpu_insert.push_back(threadCpuMs() - c);
    }
    prepared.clear();
  }
  ASSERT_GT(cpu.size(), 40u);
  std::printf(
      "[bench] turning (cupola), %zu updated frames, %.0f points in / %.0f used per "
      "frame, map %zu voxels, 1 thread\n",
      cpu.size(), summarize(points_in).mean, summarize(used).mean, estimator.map().numVoxels());
  print("processPacket, CPU", cpu);
  print("processPacket, wall", wall);
  print("processPacket with the presets' tracked map epochs, CPU", cpu_epochs);
  std::printf(
      "[bench] processPacket CPU mean, best of 3 passes: %.2f ms; with the presets' "
      "epochs %.2f ms\n",
      best_mean, best_mean_epochs);
  print("  propagate (wall)", propagate);
  print("  undistort, kept points (wall)", undistort);
  print("  range gate + downsample (wall)", downsample);
  print("  LiDAR update: associate + ESIKF (wall)", update);
  print("  map insert + prune (wall)", insert);
  std::printf("[bench] the stages again, one-core CPU (re-run on copies of the state):\n");
  print("  propagate, CPU", cpu_propagate);
  print("  undistort, kept points, CPU", cpu_undistort);
  print("  range gate + downsample + point covariance, CPU", cpu_downsample);
  print("  LiDAR update: associate + ESIKF, CPU", cpu_update);
  print("  scan to world + map insert + prune, CPU", cpu_insert);
  EXPECT_EQ(estimator.report().count(FrameOutcome::kTooFewResiduals), 0);

  // The LiDAR update of one frame repeated (the last frame's scan and prior against the final
  // map; the map already holds that scan, so this is the converged case): a steadier figure
  // than the per-frame series on a loaded machine (min and median of 40 runs).
  ASSERT_FALSE(last_scan.empty());
  std::vector<double> repeat;
  LidarUpdateResult u;
  for (int rep = 0; rep < 40; ++rep) {
    NavState x = last_prior;
    Eigen::MatrixXd P = last_P;
    const double c = threadCpuMs();
    u = lidarUpdate(x, P, estimator.layout(), estimator.map(), last_scan, T_b_l, config.lidar);
    repeat.push_back(threadCpuMs() - c);
  }
  std::sort(repeat.begin(), repeat.end());
  std::printf(
      "[bench] lidarUpdate repeated on one frame (%zu points, %d matched, %d "
      "iterations), CPU: min %.2f ms, median %.2f ms\n",
      last_scan.size(), u.residuals, u.esikf.iterations, repeat.front(), repeat[repeat.size() / 2]);

  // Undistortion alone on the packet nearest 20k points: propagate a fresh state through its
  // IMU samples (the trajectory the estimator builds), then time undistortTimedPoints.
  const MeasurementPacket* big = &packets[packets.size() / 2];
  auto off20k = [](const MeasurementPacket& p) {
    return std::abs(static_cast<double>(p.points.size()) - 20000.0);
  };
  for (const MeasurementPacket& p : packets) {
    if (off20k(p) < off20k(*big) && !p.imu.empty()) big = &p;
  }
  const StateLayout layout(0);
  NavState x;
  x.t_ns = big->imu.front().t_ns;
  Eigen::MatrixXd P = 1e-4 * Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  ImuTrajectory trajectory;
  ASSERT_TRUE(propagateTo(x, P, big->imu, big->t_sync_ns, layout, {}, &trajectory).ok);
  std::vector<double> undistort_cpu;
  size_t n = 0;
  for (int rep = 0; rep < 30; ++rep) {
    const double c0 = threadCpuMs();
    const std::vector<Eigen::Vector3d> p_b =
        undistortTimedPoints(trajectory, big->t_sync_ns, big->points, seq->rig.lidar.T_b_l);
    undistort_cpu.push_back(threadCpuMs() - c0);
    n = p_b.size();
  }
  EXPECT_EQ(n, big->points.size());
  char label[96];
  std::snprintf(label, sizeof(label), "undistortTimedPoints, %zu points, CPU", n);
  print(label, undistort_cpu);
}

}  // namespace
}  // namespace omnilivo
