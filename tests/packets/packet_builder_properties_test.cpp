// Property tests of the packet builder (paper Eq. 1-3) against the generator's ground truth and
// brute force: conservation of points, nearest-trigger assignment, IMU coverage, image
// bookkeeping, and streaming == batch for any arrival chunking.

#include <algorithm>
#include <limits>
#include <map>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/packets/packet_builder.h"
#include "tests/packets/packet_scenario.h"

namespace omnilivo {
namespace {

using test::Arrival;
using test::Scenario;
using test::ScenarioShape;

struct PointTruth {
  LidarPoint point;
  int64_t tau = 0;
  int packet = -1;  // expected packet index, or -1 when dropped
  PointDropReason reason = PointDropReason::kNonFinite;
};

bool validOffset(const LidarScan& scan, const LidarPoint& p) {
  int64_t tau = 0;
  return p.t_offset_ns >= 0 && !__builtin_add_overflow(scan.t_ns, p.t_offset_ns, &tau);
}

/// The triggers the builder must find: the generator's (cameras) or scan ends (LiDAR).
std::vector<int64_t> expectedTriggerTimes(const Scenario& sc, int64_t* non_monotonic) {
  std::vector<int64_t> t;
  *non_monotonic = 0;
  if (sc.camera_mode) {
    for (const auto& e : sc.triggers) t.push_back(e.t_ns);
    return t;
  }
  for (size_t s = 0; s < sc.inputs.scans.size(); ++s) {
    if (sc.scan_backwards[s]) continue;
    const LidarScan& scan = sc.inputs.scans[s];
    std::optional<int64_t> end;
    for (const LidarPoint& p : scan.points) {
      if (!p.p_l.allFinite() || !validOffset(scan, p)) continue;
      end = std::max(end.value_or(scan.t_ns + p.t_offset_ns), scan.t_ns + p.t_offset_ns);
    }
    if (!end) continue;
    if (!t.empty() && *end <= t.back()) {
      ++*non_monotonic;
      continue;
    }
    t.push_back(*end);
  }
  return t;
}

/// Eq. (2) by brute force: argmin_j |tau - t_j|, ties to the earlier trigger.
int nearestTrigger(const std::vector<int64_t>& t, int64_t tau) {
  int best = -1;
  __int128 best_d = 0;
  for (size_t j = 0; j < t.size(); ++j) {
    __int128 d = static_cast<__int128>(tau) - t[j];
    if (d < 0) d = -d;
    if (best < 0 || d < best_d) {
      best = static_cast<int>(j);
      best_d = d;
    }
  }
  return best;
}

std::map<float, PointTruth> pointTruth(const Scenario& sc, const std::vector<int64_t>& t) {
  const __int128 w = sc.config.max_point_to_trigger_ns == kUnboundedNs
                         ? (static_cast<__int128>(1) << 100)
                         : sc.config.max_point_to_trigger_ns;
  std::map<float, PointTruth> truth;
  for (size_t s = 0; s < sc.inputs.scans.size(); ++s) {
    const LidarScan& scan = sc.inputs.scans[s];
    for (const LidarPoint& p : scan.points) {
      PointTruth pt;
      pt.point = p;
      if (sc.scan_backwards[s]) {
        pt.reason = PointDropReason::kScanBackwards;
      } else if (!p.p_l.allFinite()) {
        pt.reason = PointDropReason::kNonFinite;
      } else if (!validOffset(scan, p)) {
        pt.reason = PointDropReason::kBadTimeOffset;
      } else {
        pt.tau = scan.t_ns + p.t_offset_ns;
        const int j = nearestTrigger(t, pt.tau);
        const __int128 d = static_cast<__int128>(pt.tau) - (j >= 0 ? t[j] : 0);
        if (j < 0 || static_cast<__int128>(pt.tau) < static_cast<__int128>(t[0]) - w) {
          pt.reason = PointDropReason::kBeforeFirstTrigger;
        } else if (d > w || d < -w) {
          pt.reason = PointDropReason::kOutsideTriggerWindow;
        } else {
          pt.packet = j;
        }
      }
      truth[p.intensity] = pt;
    }
  }
  return truth;
}

void checkPoints(const Scenario& sc, const std::vector<int64_t>& t,
                 const std::vector<MeasurementPacket>& packets, const PacketReport& report) {
  const std::map<float, PointTruth> truth = pointTruth(sc, t);
  std::array<int64_t, kNumPointDropReasons> dropped{};
  int64_t assigned = 0;
  for (const auto& [id, pt] : truth) {
    if (pt.packet >= 0) {
      ++assigned;
    } else {
      ++dropped[static_cast<int>(pt.reason)];
    }
  }
  std::set<float> seen;
  for (size_t j = 0; j < packets.size(); ++j) {
    const MeasurementPacket& pk = packets[j];
    for (size_t i = 0; i < pk.points.size(); ++i) {
      const TimedPoint& tp = pk.points[i];
      const float id = tp.point.intensity;
      RC_ASSERT(seen.insert(id).second);  // never duplicated
      const auto it = truth.find(id);
      RC_ASSERT(it != truth.end());
      const PointTruth& pt = it->second;
      RC_ASSERT(pt.packet == static_cast<int>(j));  // in the packet of its nearest trigger
      // The same argmin over the builder's own trigger times.
      std::vector<int64_t> t_packets;
      for (const auto& q : packets) t_packets.push_back(q.t_sync_ns);
      RC_ASSERT(nearestTrigger(t_packets, tp.t_ns) == static_cast<int>(j));
      RC_ASSERT(tp.t_ns == pt.tau);
      RC_ASSERT(tp.point.t_offset_ns == pt.tau - pk.t_sync_ns);
      RC_ASSERT(tp.point.p_l == pt.point.p_l);
      RC_ASSERT(tp.point.ring == pt.point.ring);
      if (i > 0) RC_ASSERT(pk.points[i - 1].t_ns <= tp.t_ns);
    }
  }
  RC_ASSERT(report.points_in == static_cast<int64_t>(truth.size()));
  RC_ASSERT(report.points_assigned == assigned);
  RC_ASSERT(static_cast<int64_t>(seen.size()) == assigned);
  RC_ASSERT(report.points_dropped == dropped);
  RC_ASSERT(report.points_assigned + report.pointsDroppedTotal() == report.points_in);
}

void checkImu(const Scenario& sc, const std::vector<MeasurementPacket>& packets,
              const PacketReport& report) {
  const std::vector<ImuSample>& a = sc.imu_accepted;
  const int64_t r_cfg = sc.config.imu_boundary_reach_ns;
  const __int128 r = r_cfg == kUnboundedNs ? (static_cast<__int128>(1) << 100) : r_cfg;
  int64_t incomplete = 0;
  for (size_t j = 0; j < packets.size(); ++j) {
    const MeasurementPacket& pk = packets[j];
    const int64_t t_prev = pk.t_prev_sync_ns;
    const int64_t t_sync = pk.t_sync_ns;
    // Expected: every sample in (t_prev, t_sync] plus the boundary samples within reach.
    std::vector<int64_t> expect;
    std::optional<int64_t> before, after;
    for (const ImuSample& s : a) {
      if (s.t_ns <= t_prev && s.t_ns >= static_cast<__int128>(t_prev) - r) before = s.t_ns;
      if (s.t_ns >= t_sync && s.t_ns <= static_cast<__int128>(t_sync) + r && !after) {
        after = s.t_ns;
      }
    }
    if (before) expect.push_back(*before);
    for (const ImuSample& s : a) {
      if (s.t_ns > t_prev && s.t_ns < t_sync) expect.push_back(s.t_ns);
    }
    if (after && (expect.empty() || expect.back() != *after)) expect.push_back(*after);
    std::vector<int64_t> got;
    for (const ImuSample& s : pk.imu) got.push_back(s.t_ns);
    RC_ASSERT(got == expect);
    RC_ASSERT(std::is_sorted(got.begin(), got.end()));
    RC_ASSERT(std::adjacent_find(got.begin(), got.end()) == got.end());
    // Coverage whenever the input has samples near both ends.
    if (before) RC_ASSERT(pk.imu.front().t_ns <= t_prev);
    if (after) RC_ASSERT(pk.imu.back().t_ns >= t_sync);
    if (pk.imu.empty() || pk.imu.front().t_ns > t_prev || pk.imu.back().t_ns < t_sync) {
      ++incomplete;
    }
    // Consecutive packets share the samples around their common trigger.
    if (j + 1 < packets.size() && !pk.imu.empty() && !packets[j + 1].imu.empty() &&
        pk.imu.back().t_ns >= t_sync && packets[j + 1].imu.front().t_ns <= t_sync) {
      const auto& next = packets[j + 1].imu;
      auto contains = [](const std::vector<ImuSample>& v, int64_t t) {
        return std::any_of(v.begin(), v.end(), [t](const ImuSample& s) { return s.t_ns == t; });
      };
      RC_ASSERT(contains(next, pk.imu.back().t_ns));
      RC_ASSERT(contains(pk.imu, next.front().t_ns));
    }
  }
  RC_ASSERT(report.packets_imu_incomplete == incomplete);
  std::vector<ImuGap> gaps;
  for (size_t i = 1; i < a.size(); ++i) {
    if (a[i].t_ns - a[i - 1].t_ns > sc.config.imu_gap_threshold_ns) {
      gaps.push_back({a[i - 1].t_ns, a[i].t_ns});
    }
  }
  RC_ASSERT(report.imu_gaps == gaps);
  RC_ASSERT(report.imu_backwards == sc.imu_backwards);
  RC_ASSERT(report.imu_non_finite == sc.imu_non_finite);
}

void checkImages(const Scenario& sc, const std::vector<MeasurementPacket>& packets,
                 const PacketReport& report) {
  const int n = sc.config.num_cameras;
  std::vector<int64_t> missing(n, 0);
  for (size_t j = 0; j < packets.size(); ++j) {
    const MeasurementPacket& pk = packets[j];
    std::vector<int> cams;
    for (const CameraFrame& f : pk.images) {
      cams.push_back(f.cam_id);
      RC_ASSERT(std::llabs(f.t_ns - pk.t_sync_ns) <= sc.config.sync_tolerance_ns);
    }
    if (!sc.camera_mode) {
      RC_ASSERT(cams.empty());
      RC_ASSERT(pk.missing_cameras.empty());
      continue;
    }
    RC_ASSERT(cams == sc.triggers[j].cams);
    std::vector<int> expect_missing;
    for (int c = 0; c < n; ++c) {
      if (!std::binary_search(cams.begin(), cams.end(), c)) {
        expect_missing.push_back(c);
        ++missing[c];
      }
    }
    RC_ASSERT(pk.missing_cameras == expect_missing);
  }
  RC_ASSERT(report.missing_images_per_camera == missing);
  std::vector<UnmatchedImage> unmatched = report.unmatched_images;
  std::sort(unmatched.begin(), unmatched.end(), [](const auto& a, const auto& b) {
    return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.cam_id < b.cam_id;
  });
  RC_ASSERT(unmatched == sc.unmatched);
  RC_ASSERT(report.images_backwards_per_camera == sc.images_backwards);
  RC_ASSERT(report.images_invalid_camera == sc.images_invalid_camera);
  RC_ASSERT(report.images_ignored == sc.images_ignored);
}

std::vector<MeasurementPacket> runStreaming(const Scenario& sc, const PacketBuilderConfig& cfg,
                                            uint64_t chunk_seed, PacketReport* report) {
  PacketAssembler assembler(cfg);
  std::mt19937_64 rng(chunk_seed);
  std::uniform_int_distribution<size_t> chunk(1, 40);
  std::vector<MeasurementPacket> out;
  size_t i = 0;
  while (i < sc.arrival.size()) {
    const size_t end = std::min(sc.arrival.size(), i + chunk(rng));
    for (; i < end; ++i) {
      const Arrival& a = sc.arrival[i];
      switch (a.kind) {
        case Arrival::kImu:
          assembler.pushImu(sc.inputs.imu[a.index]);
          break;
        case Arrival::kScan:
          assembler.pushScan(sc.inputs.scans[a.index]);
          break;
        case Arrival::kImage:
          assembler.pushImage(sc.inputs.images[a.index]);
          break;
      }
    }
    while (auto p = assembler.pop()) out.push_back(std::move(*p));
  }
  assembler.flush();
  for (auto& p : assembler.popAll()) out.push_back(std::move(p));
  *report = assembler.report();
  return out;
}

RC_GTEST_PROP(PacketBuilderProperty, BatchMatchesGroundTruth, ()) {
  const ScenarioShape shape = test::genScenarioShape();
  RC_LOG() << test::describe(shape) << "\n";
  const Scenario sc = test::makeScenario(shape);
  PacketReport report;
  const std::vector<MeasurementPacket> packets = buildPackets(sc.inputs, sc.config, &report);

  int64_t non_monotonic = 0;
  const std::vector<int64_t> t = expectedTriggerTimes(sc, &non_monotonic);
  RC_ASSERT(packets.size() == t.size());
  RC_ASSERT(report.packets == static_cast<int64_t>(t.size()));
  RC_ASSERT(report.triggers_non_monotonic == non_monotonic);
  for (size_t j = 0; j < t.size(); ++j) {
    RC_ASSERT(packets[j].t_sync_ns == t[j]);
    RC_ASSERT(packets[j].t_prev_sync_ns == (j == 0 ? t[0] : t[j - 1]));
  }
  int64_t scans_backwards = 0;
  for (bool b : sc.scan_backwards) scans_backwards += b ? 1 : 0;
  RC_ASSERT(report.scans_backwards == scans_backwards);

  checkPoints(sc, t, packets, report);
  checkImu(sc, packets, report);
  checkImages(sc, packets, report);
  RC_TAG(packets.empty() ? "no packets" : "packets");
  RC_TAG(report.points_assigned > 0 ? "points assigned" : "no points assigned");
  RC_TAG(sc.unmatched.empty() ? "no unmatched" : "unmatched images");
}

RC_GTEST_PROP(PacketBuilderProperty, StreamingEqualsBatchForAnyChunking, ()) {
  const ScenarioShape shape = test::genScenarioShape();
  RC_LOG() << test::describe(shape) << "\n";
  const Scenario sc = test::makeScenario(shape);
  PacketBuilderConfig cfg = sc.config;
  cfg.max_stream_lag_ns = *rc::gen::element<int64_t>(0, 1'000'000'000);
  const uint64_t chunk_seed = *rc::gen::arbitrary<uint64_t>();

  PacketReport batch_report, stream_report;
  const auto batch = buildPackets(sc.inputs, cfg, &batch_report);
  const auto streamed = runStreaming(sc, cfg, chunk_seed, &stream_report);
  std::string why;
  RC_ASSERT(test::samePackets(batch, streamed, &why));
  RC_ASSERT(stream_report.scans_late_arrival == 0);
  RC_ASSERT(stream_report.imu_late_arrival == 0);
  RC_ASSERT(stream_report.images_late_arrival == 0);
  RC_ASSERT(batch_report == stream_report);
  RC_TAG(batch.size() > 2 ? "several packets" : "few packets");
}

/// Stamps anywhere in int64 (extremes, random 64-bit, or a small range so that clusters and
/// ties occur), streams in random order: lots of backwards data, overflowing offsets.
int64_t garbageStamp(std::mt19937_64& rng) {
  constexpr int64_t kMax = std::numeric_limits<int64_t>::max();
  constexpr int64_t kMin = std::numeric_limits<int64_t>::min();
  switch (std::uniform_int_distribution<int>(0, 9)(rng)) {
    case 0:
      return std::uniform_int_distribution<int>(0, 1)(rng) ? kMax - (rng() % 3)
                                                           : kMin + (rng() % 3);
    case 1:
      return static_cast<int64_t>(rng());
    default:
      return std::uniform_int_distribution<int64_t>(-50'000'000, 50'000'000)(rng);
  }
}

PacketInputs garbageInputs(std::mt19937_64& rng, int num_cameras, size_t n_imu, size_t n_scans,
                           size_t n_images) {
  PacketInputs in;
  for (size_t i = 0; i < n_imu; ++i) {
    ImuSample s;
    s.t_ns = garbageStamp(rng);
    if (rng() % 10 == 0) s.gyro_b.x() = std::numeric_limits<double>::infinity();
    in.imu.push_back(s);
  }
  float id = 0;
  for (size_t i = 0; i < n_scans; ++i) {
    LidarScan scan;
    scan.t_ns = garbageStamp(rng);
    const size_t n = rng() % 8;
    for (size_t j = 0; j < n; ++j) {
      LidarPoint p;
      p.intensity = id++;
      p.t_offset_ns = rng() % 4 == 0 ? garbageStamp(rng) : static_cast<int64_t>(rng() % 30'000'000);
      if (rng() % 10 == 0) p.p_l.z() = std::numeric_limits<float>::quiet_NaN();
      scan.points.push_back(p);
    }
    in.scans.push_back(std::move(scan));
  }
  for (size_t i = 0; i < n_images; ++i) {
    CameraFrame f;
    f.cam_id = static_cast<int>(rng() % (num_cameras + 2)) - 1;
    f.t_ns = garbageStamp(rng);
    in.images.push_back(f);
  }
  return in;
}

// Any input at all: nothing crashes, points are conserved, and without the lag rule the
// streaming output equals the batch output for any interleaving of the streams.
RC_GTEST_PROP(PacketBuilderProperty, GarbageInputIsHandled, ()) {
  const int num_cameras = *rc::gen::inRange(0, 4);
  const uint64_t seed = *rc::gen::arbitrary<uint64_t>();
  const size_t n_imu = *rc::gen::inRange<size_t>(0, 40);
  const size_t n_scans = *rc::gen::inRange<size_t>(0, 12);
  const size_t n_images = *rc::gen::inRange<size_t>(0, 30);
  std::mt19937_64 rng(seed);
  PacketBuilderConfig cfg;
  cfg.num_cameras = num_cameras;
  cfg.trigger_source = static_cast<TriggerSource>(rng() % 3);
  cfg.min_images_per_trigger = static_cast<int>(rng() % 5) - 1;
  cfg.sync_tolerance_ns = std::uniform_int_distribution<int64_t>(-1, 5'000'000)(rng);
  const int64_t durations[] = {-7, 0, 1'000'000, 30'000'000, kUnboundedNs};
  cfg.max_point_to_trigger_ns = durations[rng() % 5];
  cfg.imu_boundary_reach_ns = durations[rng() % 5];
  cfg.imu_gap_threshold_ns = durations[rng() % 5];
  const PacketInputs in = garbageInputs(rng, num_cameras, n_imu, n_scans, n_images);

  PacketReport batch_report;
  const auto batch = buildPackets(in, cfg, &batch_report);
  RC_ASSERT(batch_report.points_assigned + batch_report.pointsDroppedTotal() ==
            batch_report.points_in);
  std::set<float> ids;
  for (const auto& p : batch) {
    for (const auto& tp : p.points) RC_ASSERT(ids.insert(tp.point.intensity).second);
  }
  RC_ASSERT(static_cast<int64_t>(ids.size()) == batch_report.points_assigned);

  // Random interleaving that keeps each stream's order (one stream per camera id).
  std::vector<Arrival> order;
  for (size_t i = 0; i < in.imu.size(); ++i) order.push_back({Arrival::kImu, i, 0});
  for (size_t i = 0; i < in.scans.size(); ++i) order.push_back({Arrival::kScan, i, 0});
  for (size_t i = 0; i < in.images.size(); ++i) order.push_back({Arrival::kImage, i, 0});
  std::shuffle(order.begin(), order.end(), rng);
  auto stream_of = [&](const Arrival& a) {
    return a.kind == Arrival::kImage ? 100 + in.images[a.index].cam_id : static_cast<int>(a.kind);
  };
  std::map<int, std::vector<size_t>> by_stream;  // stream -> its slots in `order`
  for (size_t i = 0; i < order.size(); ++i) by_stream[stream_of(order[i])].push_back(i);
  std::vector<Arrival> arranged(order.size());
  for (auto& [stream, slots] : by_stream) {
    std::vector<Arrival> items;
    for (size_t slot : slots) items.push_back(order[slot]);
    std::sort(items.begin(), items.end(),
              [](const Arrival& a, const Arrival& b) { return a.index < b.index; });
    for (size_t j = 0; j < slots.size(); ++j) arranged[slots[j]] = items[j];
  }
  Scenario sc;
  sc.inputs = in;
  sc.arrival = arranged;

  for (int64_t lag : {int64_t{0}, int64_t{20'000'000}}) {
    cfg.max_stream_lag_ns = lag;
    PacketReport stream_report;
    const auto streamed = runStreaming(sc, cfg, seed ^ 0x9e3779b97f4a7c15ull, &stream_report);
    RC_ASSERT(stream_report.points_assigned + stream_report.pointsDroppedTotal() ==
              stream_report.points_in);
    if (lag == 0) {
      std::string why;
      RC_ASSERT(test::samePackets(batch, streamed, &why));
      RC_ASSERT(batch_report == stream_report);
    }
  }
}

}  // namespace
}  // namespace omnilivo
