// Each fault has its effect in the simulated stream, only where it should, and nothing else
// changes: a faulted sequence is compared measurement by measurement with the clean one of the
// same seed. Faults are deterministic from the seed.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "tests/sim/faults/fault_test_support.h"

namespace omnilivo::fault_test {
namespace {

constexpr double kDuration = 2.0;

ScenarioFault window(FaultType type, int camera, double start_s, double duration_s) {
  ScenarioFault f;
  f.type = type;
  f.camera = camera;
  f.start_s = start_s;
  f.duration_s = duration_s;
  return f;
}

bool allEqual(const cv::Mat& m, int value) {
  if (m.empty()) return false;
  double lo = 0, hi = 0;
  cv::minMaxLoc(m, &lo, &hi);
  return lo == value && hi == value;
}

bool sameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

struct Sequences {
  SimulatedSequence clean, faulted;
};

// The clean turning sequence and the same with image, LiDAR and camera-offset faults.
const Sequences& cameraAndLidarFaults() {
  static const Sequences* seqs = [] {
    auto* out = new Sequences;
    Scenario s = loadTurning();
    Result<SimulatedSequence> clean = simulateSequence(s, small(kDuration));
    EXPECT_TRUE(clean.ok()) << clean.error();
    s.faults.push_back(window(FaultType::kCameraBlack, 1, 0.45, 0.4));       // frames 5..8
    s.faults.push_back(window(FaultType::kCameraSaturated, 2, 0.95, 0.37));  // frames 10..13
    s.faults.push_back(window(FaultType::kLidarDropout, 0, 0.62, 0.5));      // scans 6..11
    ScenarioFault offset;
    offset.type = FaultType::kCameraTimeOffset;
    offset.camera = 0;
    offset.offset_ms = 5.0;
    s.faults.push_back(offset);
    Result<SimulatedSequence> faulted = simulateSequence(s, small(kDuration));
    EXPECT_TRUE(faulted.ok()) << faulted.error();
    if (clean.ok()) out->clean = std::move(*clean);
    if (faulted.ok()) out->faulted = std::move(*faulted);
    return out;
  }();
  return *seqs;
}

TEST(FaultStream, BlackAndSaturatedFramesOnlyInTheirWindow) {
  const Sequences& q = cameraAndLidarFaults();
  const auto clean = ofKind<CameraFrame>(q.clean.measurements);
  const auto faulted = ofKind<CameraFrame>(q.faulted.measurements);
  ASSERT_EQ(clean.size(), faulted.size());
  ASSERT_GT(clean.size(), 30u);
  const int64_t t0 = SequenceOptions{}.t0_ns;
  // Pair frames by (camera, true trigger time).
  std::map<std::pair<int, int64_t>, const CameraFrame*> by_trigger;
  for (const CameraFrame* f : clean) by_trigger[{f->cam_id, f->t_ns}] = f;
  int black = 0, saturated = 0, untouched = 0;
  for (const CameraFrame* f : faulted) {
    const int64_t t_true = f->cam_id == 0 ? f->t_ns - 5'000'000 : f->t_ns;
    const CameraFrame* c = by_trigger.at({f->cam_id, t_true});
    const double t_s = (t_true - t0) * 1e-9;
    if (f->cam_id == 1 && t_s > 0.45 && t_s < 0.85) {
      EXPECT_TRUE(allEqual(f->gray, 0)) << "camera 1 at " << t_s;
      ++black;
    } else if (f->cam_id == 2 && t_s > 0.95 && t_s < 1.32) {
      EXPECT_TRUE(allEqual(f->gray, 255)) << "camera 2 at " << t_s;
      ++saturated;
    } else {
      EXPECT_TRUE(sameMat(f->gray, c->gray)) << "camera " << f->cam_id << " at " << t_s;
      EXPECT_FALSE(allEqual(f->gray, 0) || allEqual(f->gray, 255));
      ++untouched;
    }
  }
  EXPECT_EQ(black, 4);
  EXPECT_EQ(saturated, 4);
  EXPECT_EQ(q.faulted.fault_stats.images_black, 4);
  EXPECT_EQ(q.faulted.fault_stats.images_saturated, 4);
  EXPECT_GT(untouched, 40);
}

TEST(FaultStream, OffsetCameraIsStampedExactly5msAfterItsTruth) {
  const Sequences& q = cameraAndLidarFaults();
  const auto frames = ofKind<CameraFrame>(q.faulted.measurements);
  ASSERT_EQ(frames.size(), q.faulted.camera_truth.size());
  // Frames and truths are emitted together, in stream order.
  size_t offset_frames = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const CameraTruth& truth = q.faulted.camera_truth[i];
    ASSERT_EQ(frames[i]->cam_id, truth.cam_id);
    const int64_t expected = truth.cam_id == 0 ? 5'000'000 : 0;
    EXPECT_EQ(frames[i]->t_ns - truth.t_ns, expected) << "frame " << i;
    if (truth.cam_id == 0) ++offset_frames;
  }
  EXPECT_EQ(offset_frames, frames.size() / 3);
  // The clean sequence's truths are the same times: the truth keeps the exposure time.
  ASSERT_EQ(q.clean.camera_truth.size(), q.faulted.camera_truth.size());
  std::multiset<std::pair<int, int64_t>> a, b;
  for (const CameraTruth& t : q.clean.camera_truth) a.insert({t.cam_id, t.t_ns});
  for (const CameraTruth& t : q.faulted.camera_truth) b.insert({t.cam_id, t.t_ns});
  EXPECT_EQ(a, b);
}

TEST(FaultStream, NoScanInTheDropoutWindowAndTheOthersUnchanged) {
  const Sequences& q = cameraAndLidarFaults();
  const auto clean = ofKind<LidarScan>(q.clean.measurements);
  const auto faulted = ofKind<LidarScan>(q.faulted.measurements);
  const int64_t t0 = SequenceOptions{}.t0_ns;
  const int64_t period = 100'000'000;  // 10 Hz
  size_t j = 0, dropped = 0;
  for (const LidarScan* c : clean) {
    const double begin_s = (c->t_ns - t0) * 1e-9, end_s = begin_s + period * 1e-9;
    const bool overlaps = begin_s < 0.62 + 0.5 && end_s > 0.62;
    if (overlaps) {
      ++dropped;
      EXPECT_TRUE(j >= faulted.size() || faulted[j]->t_ns != c->t_ns) << begin_s;
      continue;
    }
    ASSERT_LT(j, faulted.size());
    EXPECT_EQ(faulted[j]->t_ns, c->t_ns);
    EXPECT_EQ(faulted[j]->points.size(), c->points.size());  // same noise: seeded per scan
    if (!c->points.empty()) {
      EXPECT_EQ(faulted[j]->points[0].p_l, c->points[0].p_l);
    }
    ++j;
  }
  EXPECT_EQ(j, faulted.size());
  EXPECT_EQ(dropped, 6u);  // scans starting at 0.6 .. 1.1 s
  EXPECT_EQ(q.faulted.fault_stats.scans_dropped, 6);
  for (const LidarScan* f : faulted) {
    for (const LidarPoint& p : f->points) {
      const double t_s = (f->t_ns + p.t_offset_ns - t0) * 1e-9;
      ASSERT_FALSE(t_s >= 0.62 && t_s < 1.12) << "point at " << t_s;
    }
  }
}

TEST(FaultStream, StreamStaysInStampOrderAndImuIsUntouched) {
  const Sequences& q = cameraAndLidarFaults();
  for (size_t i = 1; i < q.faulted.measurements.size(); ++i) {
    ASSERT_LE(stampOf(q.faulted.measurements[i - 1]), stampOf(q.faulted.measurements[i])) << i;
  }
  const auto a = ofKind<ImuSample>(q.clean.measurements);
  const auto b = ofKind<ImuSample>(q.faulted.measurements);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i]->t_ns, b[i]->t_ns);
    ASSERT_EQ(a[i]->gyro_b, b[i]->gyro_b);
  }
}

// IMU only (no renderer, no ray caster): fast.
SimulatedSequence imuOnly(const std::vector<ScenarioFault>& faults, uint64_t seed = 101) {
  Scenario s = loadTurning();
  s.faults = faults;
  s.seed = seed;
  Result<SimulatedSequence> seq = simulateSequence(s, small(5.0, false, false));
  EXPECT_TRUE(seq.ok()) << seq.error();
  return seq.ok() ? std::move(*seq) : SimulatedSequence{};
}

ScenarioFault drop(double fraction) {
  ScenarioFault f;
  f.type = FaultType::kImuDrop;
  f.fraction = fraction;
  return f;
}

ScenarioFault jitter(double std_ms) {
  ScenarioFault f;
  f.type = FaultType::kImuJitter;
  f.std_ms = std_ms;
  return f;
}

TEST(FaultStream, DroppedImuFractionIsWithinToleranceAndKeptSamplesAreExact) {
  const SimulatedSequence clean = imuOnly({});
  const SimulatedSequence faulted = imuOnly({drop(0.05)});
  const auto a = ofKind<ImuSample>(clean.measurements);
  const auto b = ofKind<ImuSample>(faulted.measurements);
  ASSERT_EQ(a.size(), 1001u);  // 5 s at 200 Hz
  const double fraction = 1.0 - static_cast<double>(b.size()) / a.size();
  // Binomial(1001, 0.05): sd 0.0069; 4 sd either way.
  EXPECT_NEAR(fraction, 0.05, 0.028);
  EXPECT_EQ(faulted.fault_stats.imu_dropped, static_cast<int64_t>(a.size() - b.size()));
  // Every kept sample is the clean one (values and stamp); the truth has the kept samples only.
  size_t i = 0;
  for (const ImuSample* s : b) {
    while (i < a.size() && a[i]->t_ns != s->t_ns) ++i;
    ASSERT_LT(i, a.size());
    EXPECT_EQ(a[i]->accel_b, s->accel_b);
    EXPECT_EQ(a[i]->gyro_b, s->gyro_b);
  }
  ASSERT_EQ(faulted.imu_truth.size(), b.size());
  for (size_t k = 0; k < b.size(); ++k) EXPECT_EQ(faulted.imu_truth[k].t_ns, b[k]->t_ns);
}

TEST(FaultStream, JitteredStampsAreBoundedOrderedAndValuesAreAtTheTrueTime) {
  const SimulatedSequence clean = imuOnly({});
  const SimulatedSequence faulted = imuOnly({jitter(1.0)});
  const auto a = ofKind<ImuSample>(clean.measurements);
  const auto b = ofKind<ImuSample>(faulted.measurements);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(faulted.imu_truth.size(), b.size());
  double sum_sq = 0.0;
  int64_t max_abs = 0, moved = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const int64_t e = b[i]->t_ns - a[i]->t_ns;
    max_abs = std::max<int64_t>(max_abs, std::abs(e));
    sum_sq += static_cast<double>(e) * e;
    moved += e != 0;
    EXPECT_EQ(b[i]->gyro_b, a[i]->gyro_b);  // measured at the true time
    EXPECT_EQ(b[i]->accel_b, a[i]->accel_b);
    EXPECT_EQ(faulted.imu_truth[i].t_ns, a[i]->t_ns);  // the truth keeps the true time
    if (i > 0) {
      ASSERT_LT(b[i - 1]->t_ns, b[i]->t_ns) << i;
    }
  }
  EXPECT_LE(max_abs, 2'250'000);  // min(3 sigma, 0.45 period)
  const double rms_ms = std::sqrt(sum_sq / a.size()) * 1e-6;
  EXPECT_GT(rms_ms, 0.8);  // a N(0, 1 ms) clamped at 2.25 sigma: rms ~0.94 ms
  EXPECT_LT(rms_ms, 1.05);
  EXPECT_EQ(moved, static_cast<int64_t>(a.size()));
}

TEST(FaultStream, SameSeedSameFaultsOtherSeedOthers) {
  const std::vector<ScenarioFault> faults{drop(0.1), jitter(0.5)};
  const SimulatedSequence x = imuOnly(faults), y = imuOnly(faults), z = imuOnly(faults, 7);
  const auto a = ofKind<ImuSample>(x.measurements);
  const auto b = ofKind<ImuSample>(y.measurements);
  const auto c = ofKind<ImuSample>(z.measurements);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i]->t_ns, b[i]->t_ns);
    ASSERT_EQ(a[i]->accel_b, b[i]->accel_b);
  }
  bool differs = a.size() != c.size();
  for (size_t i = 0; !differs && i < a.size(); ++i) differs = a[i]->t_ns != c[i]->t_ns;
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace omnilivo::fault_test
