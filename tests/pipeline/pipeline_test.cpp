// The LIO pipeline end to end on the synthetic room sequence (synthetic_lio.h): accuracy against
// the analytic ground truth, bad input skipped and counted, bit-identical reruns.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>

#include "estimator/core/so3.h"
#include "estimator/packets/packet_builder.h"
#include "estimator/pipeline/estimator.h"
#include "estimator/pipeline/estimator_runner.h"
#include "tests/pipeline/synthetic_lio.h"
#include "validation/metrics/evaluate.h"

namespace omnilivo {
namespace {

using testing_lio::MotionSample;
using testing_lio::SyntheticLio;
using testing_lio::SyntheticLioOptions;

SyntheticLioOptions lowNoise() {
  SyntheticLioOptions o;
  o.range_noise_m = 0.005;
  o.gyro_noise_std = 2e-3;
  o.accel_noise_std = 2e-2;
  return o;
}

EstimatorConfig testConfig() {
  EstimatorConfig c;
  c.imu_init.window_s = 0.5;
  c.imu_init.min_samples = 50;
  return c;
}

double finalPositionError(const SyntheticLio& seq, const Trajectory& est) {
  if (est.empty()) return std::numeric_limits<double>::infinity();
  const StampedPose& last = est.back();
  return (last.T_w_b.translation() - seq.poseAt(last.t_ns).translation()).norm();
}

/// Mean stage timings and point counts over the frames with a pose.
struct StageMeans {
  StageTimings sum;
  double points_in = 0, points_used = 0, residuals = 0, iterations = 0;
  int n = 0;
  FrameCallback callback() {
    return [this](const FrameResult& f) {
      if (!f.hasPose()) return true;
      const StageTimings& t = f.stats.timings;
      sum.propagate_ms += t.propagate_ms;
      sum.undistort_ms += t.undistort_ms;
      sum.downsample_ms += t.downsample_ms;
      sum.update_ms += t.update_ms;
      sum.map_insert_ms += t.map_insert_ms;
      sum.prune_ms += t.prune_ms;
      sum.total_ms += t.total_ms;
      points_in += f.stats.points_in;
      points_used += f.stats.points_used;
      residuals += f.stats.residuals;
      iterations += f.stats.iterations;
      ++n;
      return true;
    };
  }
};

void printTimings(const char* label, const RunSummary& s, const StageMeans* stages = nullptr) {
  std::printf(
      "[ %s ] frames with pose %zu, per frame: mean %.2f ms, p95 %.2f ms; "
      "LiDAR update: mean %.2f ms, p95 %.2f ms\n",
      label, s.frame_ms.size(), RunSummary::mean(s.frame_ms),
      RunSummary::percentile(s.frame_ms, 0.95), RunSummary::mean(s.update_ms),
      RunSummary::percentile(s.update_ms, 0.95));
  if (stages == nullptr || stages->n == 0) return;
  const double n = stages->n;
  const StageTimings& t = stages->sum;
  std::printf(
      "[ %s ] mean ms: propagate %.2f undistort %.2f downsample %.2f update %.2f "
      "map_insert %.2f prune %.2f; points in %.0f used %.0f residuals %.0f, "
      "iterations %.2f\n",
      label, t.propagate_ms / n, t.undistort_ms / n, t.downsample_ms / n, t.update_ms / n,
      t.map_insert_ms / n, t.prune_ms / n, stages->points_in / n, stages->points_used / n,
      stages->residuals / n, stages->iterations / n);
}

TEST(SyntheticLio, ImuMatchesTheAnalyticMotion) {
  const SyntheticLio seq;
  const int64_t h_ns = 10'000;  // 10 us central differences
  const double h = 1e-5;
  for (double t_s : {0.5, 1.2, 2.0, 3.3, 4.7}) {
    const int64_t t = seq.options().t0_ns + static_cast<int64_t>(t_s * 1e9);
    const MotionSample m = seq.motionAt(t);
    const MotionSample a = seq.motionAt(t - h_ns), b = seq.motionAt(t + h_ns);
    const Eigen::Vector3d omega_num = so3::log(a.R_w_b.transpose() * b.R_w_b) / (2.0 * h);
    EXPECT_LT((omega_num - m.omega_b).norm(), 1e-6) << t_s;
    EXPECT_LT(((b.p_w - a.p_w) / (2.0 * h) - m.v_w).norm(), 1e-6) << t_s;
    EXPECT_LT(((b.v_w - a.v_w) / (2.0 * h) - m.a_w).norm(), 1e-6) << t_s;
  }
}

TEST(SyntheticLio, PointsLieOnTheScene) {
  const SyntheticLio seq;
  const std::vector<LidarScan> scans = seq.scans();
  ASSERT_GE(scans.size(), 50u);
  const LidarScan& scan = scans[30];
  ASSERT_GT(scan.points.size(), 3000u);
  const Eigen::Isometry3d& T_b_l = seq.rig().lidar.T_b_l;
  for (size_t i = 0; i < scan.points.size(); i += 97) {
    const LidarPoint& p = scan.points[i];
    const Eigen::Isometry3d T_w_l =
        seq.poseAt(scan.t_ns + p.t_offset_ns, /*relative_to_start=*/false) * T_b_l;
    const Eigen::Vector3d d_w = T_w_l.linear() * p.p_l.cast<double>().normalized();
    EXPECT_NEAR(SyntheticLio::castRay(T_w_l.translation(), d_w), p.p_l.cast<double>().norm(), 1e-4);
  }
}

TEST(EstimatorPipeline, LioOnSyntheticRoomIsAccurate) {
  const SyntheticLio seq(lowNoise());
  StageMeans stages;
  const RunSummary s =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), testConfig(), stages.callback());
  std::printf("%s", formatReport(s.estimator).c_str());
  printTimings("synthetic room, low noise", s, &stages);
  EXPECT_TRUE(s.config_warning.empty()) << s.config_warning;

  // 60 scans; the first ~0.5 s go to the IMU initialisation, every later frame gets a pose.
  EXPECT_EQ(s.estimator.count(FrameOutcome::kMapInitialized), 1);
  EXPECT_GE(s.estimator.count(FrameOutcome::kUpdated), 50);
  EXPECT_EQ(s.estimator.count(FrameOutcome::kTooFewResiduals), 0);
  EXPECT_EQ(s.estimator.count(FrameOutcome::kImuGap), 0);
  EXPECT_EQ(static_cast<int64_t>(s.trajectory.size()), s.estimator.poses());

  const double final_error = finalPositionError(seq, s.trajectory);
  std::printf("[ synthetic room ] final position error %.4f m\n", final_error);
  EXPECT_LT(final_error, 0.05);

  auto eval = evaluate(seq.truthAt(s.trajectory), s.trajectory);
  ASSERT_TRUE(eval.ok()) << eval.error();
  std::printf("[ synthetic room ] ATE (SE3-aligned) rmse %.4f m, max %.4f m, rot rmse %.3f deg\n",
              eval->ate.translation_m.rmse, eval->ate.translation_m.max,
              eval->ate.rotation_deg.rmse);
  EXPECT_LT(eval->ate.translation_m.rmse, 0.03);
  EXPECT_LT(eval->ate.rotation_deg.rmse, 0.5);
  // The exported map holds the registered scans, bounded by its grid.
  EXPECT_GT(s.map_cloud.size(), 1000u);
}

TEST(EstimatorPipeline, NoiseFreeSequenceIsNearlyExact) {
  const SyntheticLio seq;
  const RunSummary s = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), testConfig());
  printTimings("synthetic room, noise free", s);
  ASSERT_GE(s.trajectory.size(), 50u);
  const double final_error = finalPositionError(seq, s.trajectory);
  std::printf("[ synthetic room, noise free ] final position error %.5f m\n", final_error);
  // Without noise the error left is the filter's own (linearisation, map discretisation): the
  // bound is about 3x the measured final error.
  EXPECT_LT(final_error, 0.005);
}

TEST(EstimatorPipeline, Mid360SizedScans) {
  // About 20k points per scan, as a MID360 delivers (figures printed, not asserted).
  SyntheticLioOptions o = lowNoise();
  o.points_per_scan = 20000;
  o.duration_s = 4.0;
  const SyntheticLio seq(o);
  StageMeans stages;
  const RunSummary s =
      runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), testConfig(), stages.callback());
  printTimings("synthetic room, 20k points", s, &stages);
  ASSERT_GE(s.trajectory.size(), 30u);
  EXPECT_LT(finalPositionError(seq, s.trajectory), 0.05);
}

TEST(EstimatorPipeline, TwoRunsAreBitIdentical) {
  const SyntheticLio seq(lowNoise());
  const RunSummary a = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), testConfig());
  const RunSummary b = runEstimator(testing_lio::sourceOf(seq.stream()), seq.rig(), testConfig());
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  ASSERT_GT(a.trajectory.size(), 10u);
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].t_ns, b.trajectory[i].t_ns);
    EXPECT_TRUE(a.trajectory[i].T_w_b.matrix() == b.trajectory[i].T_w_b.matrix()) << i;
  }
  ASSERT_EQ(a.map_cloud.size(), b.map_cloud.size());
  for (size_t i = 0; i < a.map_cloud.size(); ++i) {
    EXPECT_TRUE(a.map_cloud.points()[i] == b.map_cloud.points()[i]);
  }
}

TEST(EstimatorPipeline, BadInputIsSkippedAndCounted) {
  const SyntheticLio seq(lowNoise());
  std::vector<SensorMeasurement> stream;
  int scan_index = 0;
  LidarScan older;
  const int64_t gap_begin = seq.options().t0_ns + 3'500'000'000;
  const int64_t gap_end = gap_begin + 150'000'000;
  int nan_points = 0;
  for (const SensorMeasurement& m : seq.stream()) {
    if (const auto* imu = std::get_if<ImuSample>(&m)) {
      if (imu->t_ns > gap_begin && imu->t_ns < gap_end) continue;  // a 150 ms IMU hole
      stream.push_back(m);
      continue;
    }
    LidarScan scan = std::get<LidarScan>(m);
    ++scan_index;
    if (scan_index == 20) older = scan;
    if (scan_index == 25) {
      for (LidarPoint& p : scan.points) p.p_l.setConstant(std::numeric_limits<float>::quiet_NaN());
      nan_points = static_cast<int>(scan.points.size());
    }
    stream.push_back(scan);
    if (scan_index == 22) stream.push_back(older);                         // time going backwards
    if (scan_index == 40) stream.push_back(LidarScan{scan.t_ns + 1, {}});  // an empty scan
  }
  const RunSummary s = runEstimator(testing_lio::sourceOf(stream), seq.rig(), testConfig());
  std::printf("%s", formatReport(s.estimator).c_str());
  EXPECT_EQ(s.packets.scans_backwards, 1);
  EXPECT_GE(s.packets.dropped(PointDropReason::kNonFinite), nan_points);
  EXPECT_GE(s.estimator.count(FrameOutcome::kImuGap), 1);
  EXPECT_FALSE(s.packets.imu_gaps.empty());
  // The run went on after each of them and still tracks.
  EXPECT_GE(s.estimator.count(FrameOutcome::kUpdated), 40);
  EXPECT_LT(finalPositionError(seq, s.trajectory), 0.10);
}

// Packets handed to the Estimator directly (no packet builder in between).
class EstimatorPackets : public ::testing::Test {
 protected:
  void SetUp() override {
    PacketInputs in;
    in.imu = seq_.imu();
    in.scans = seq_.scans();
    PacketBuilderConfig pc;
    pc.trigger_source = TriggerSource::kLidarScanEnd;
    packets_ = buildPackets(in, pc);
    ASSERT_GT(packets_.size(), 40u);
  }
  SyntheticLio seq_{lowNoise()};
  std::vector<MeasurementPacket> packets_;
};

TEST_F(EstimatorPackets, FirstFrameInitialisesTheMapAndBadPacketsAreSkipped) {
  Estimator estimator(testConfig(), seq_.rig());
  size_t k = 0;
  // Until the IMU is initialised nothing produces a pose; then the first frame builds the map.
  for (; k < packets_.size(); ++k) {
    const FrameResult f = estimator.processPacket(packets_[k]);
    if (f.stats.outcome == FrameOutcome::kWaitingImuInit) continue;
    EXPECT_EQ(f.stats.outcome, FrameOutcome::kMapInitialized) << f.warning;
    EXPECT_TRUE(f.hasPose());
    ++k;
    break;
  }
  ASSERT_LT(k, 15u);
  for (; k < 20; ++k) {
    EXPECT_EQ(estimator.processPacket(packets_[k]).stats.outcome, FrameOutcome::kUpdated);
  }
  const NavState before = estimator.state();

  // Older than the state: skipped, the state is untouched.
  FrameResult f = estimator.processPacket(packets_[10]);
  EXPECT_EQ(f.stats.outcome, FrameOutcome::kOlderThanState);
  EXPECT_FALSE(f.hasPose());
  EXPECT_FALSE(f.warning.empty());
  EXPECT_EQ(estimator.state().t_ns, before.t_ns);
  EXPECT_TRUE(estimator.state().p_w == before.p_w);

  // All-NaN points: skipped (the state is carried to t_sync by the IMU).
  MeasurementPacket nan_packet = packets_[k++];
  for (TimedPoint& p : nan_packet.points) {
    p.point.p_l.setConstant(std::numeric_limits<float>::quiet_NaN());
  }
  f = estimator.processPacket(nan_packet);
  EXPECT_EQ(f.stats.outcome, FrameOutcome::kNoValidPoints);
  EXPECT_EQ(estimator.state().t_ns, nan_packet.t_sync_ns);

  // No points at all.
  MeasurementPacket empty_packet = packets_[k++];
  empty_packet.points.clear();
  EXPECT_EQ(estimator.processPacket(empty_packet).stats.outcome, FrameOutcome::kEmptyScan);

  // No IMU at all: nothing can be propagated.
  MeasurementPacket no_imu = packets_[k];
  no_imu.imu.clear();
  EXPECT_EQ(estimator.processPacket(no_imu).stats.outcome, FrameOutcome::kPropagationFailed);

  // A packet whose IMU has a hole.
  MeasurementPacket holed = packets_[k++];
  ASSERT_GT(holed.imu.size(), 10u);
  holed.imu.erase(holed.imu.begin() + 2, holed.imu.end() - 2);
  EXPECT_EQ(estimator.processPacket(holed).stats.outcome, FrameOutcome::kImuGap);

  // NaN IMU samples inside a packet are dropped by the propagation and counted.
  MeasurementPacket nan_imu = packets_[k++];
  nan_imu.imu[3].gyro_b.setConstant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(estimator.processPacket(nan_imu).stats.outcome, FrameOutcome::kUpdated);
  EXPECT_EQ(estimator.report().imu_samples_non_finite, 1);

  // The rest of the sequence is processed normally.
  int updated = 0;
  for (; k < packets_.size(); ++k) {
    updated += estimator.processPacket(packets_[k]).stats.outcome == FrameOutcome::kUpdated;
  }
  EXPECT_GE(updated, static_cast<int>(packets_.size() - k) - 1);
  const EstimatorReport& r = estimator.report();
  EXPECT_EQ(r.count(FrameOutcome::kOlderThanState), 1);
  EXPECT_EQ(r.count(FrameOutcome::kNoValidPoints), 1);
  EXPECT_EQ(r.count(FrameOutcome::kEmptyScan), 1);
  EXPECT_EQ(r.count(FrameOutcome::kPropagationFailed), 1);
  EXPECT_EQ(r.count(FrameOutcome::kImuGap), 1);
  // Every packet once, plus the repeated old one and the IMU-less copy of the holed one.
  EXPECT_EQ(r.packets, static_cast<int64_t>(packets_.size()) + 2);
  const std::string text = formatReport(r);
  EXPECT_NE(text.find("older_than_state"), std::string::npos) << text;
  EXPECT_LT((estimator.state().p_w - seq_.poseAt(estimator.state().t_ns).translation()).norm(),
            0.1);
}

TEST_F(EstimatorPackets, CovarianceStaysSymmetricPositiveDefinite) {
  Estimator estimator(testConfig(), seq_.rig());
  for (const MeasurementPacket& p : packets_) {
    const FrameResult f = estimator.processPacket(p);
    if (!f.hasPose()) continue;
    const Eigen::MatrixXd& P = f.covariance;
    ASSERT_EQ(P.rows(), estimator.layout().dim());
    EXPECT_TRUE(P.isApprox(P.transpose(), 1e-12));
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(P);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TEST_F(EstimatorPackets, ImuInitFailureIsReportedNotCrashed) {
  EstimatorConfig c = testConfig();
  c.imu_init.fallback = ImuInitFallback::kFail;
  c.imu_init.max_gyro_norm_std = 1e-9;  // nothing is ever static enough
  c.imu_init.max_accel_norm_std = 1e-9;
  Estimator estimator(c, seq_.rig());
  for (size_t k = 0; k < packets_.size(); ++k) {
    EXPECT_FALSE(estimator.processPacket(packets_[k]).hasPose());
  }
  EXPECT_FALSE(estimator.initialized());
  EXPECT_GT(estimator.report().count(FrameOutcome::kImuInitFailed), 0);
  EXPECT_FALSE(estimator.report().imu_init_message.empty());
}

}  // namespace
}  // namespace omnilivo
