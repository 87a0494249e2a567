#include "tests/packets/packet_scenario.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <sstream>

#include <rapidcheck.h>

namespace omnilivo::test {

namespace {

constexpr int64_t kMs = 1'000'000;

class Rng {
 public:
  explicit Rng(uint64_t seed) : rng_(seed) {}
  int64_t uni(int64_t lo, int64_t hi) {  // inclusive
    return std::uniform_int_distribution<int64_t>(lo, hi)(rng_);
  }
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng_) < p; }
  float real(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng_); }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

cv::Mat tinyImage(int value) { return cv::Mat(1, 1, CV_8UC1, cv::Scalar(value % 256)); }

/// Random merge of per-stream lists that keeps each list's order.
template <typename T>
std::vector<T> interleave(std::vector<std::vector<T>> lists, Rng* rng) {
  std::vector<T> out;
  std::vector<size_t> next(lists.size(), 0);
  size_t remaining = 0;
  for (const auto& l : lists) remaining += l.size();
  while (remaining > 0) {
    int64_t pick = rng->uni(0, static_cast<int64_t>(remaining) - 1);
    for (size_t i = 0; i < lists.size(); ++i) {
      const int64_t left = static_cast<int64_t>(lists[i].size() - next[i]);
      if (pick < left) {
        out.push_back(lists[i][next[i]++]);
        break;
      }
      pick -= left;
    }
    --remaining;
  }
  return out;
}

void makeImages(const ScenarioShape& shape, const std::vector<int64_t>& t_trigger, Rng* rng,
                Scenario* sc) {
  const int n = shape.num_cameras;
  const int64_t tol = sc->config.sync_tolerance_ns;
  const int quorum = shape.quorum > 0 ? std::min(shape.quorum, n) : std::max(1, (n + 1) / 2);
  sc->images_backwards.assign(n, 0);
  std::vector<std::vector<CameraFrame>> per_cam(n + 1);  // last list: invalid camera ids
  // kept[k]: on-time images of trigger k (within +-0.45 tol of it). Delayed images (8 + 3c ms
  // after it) and at most one early extra image per trigger (6..10 ms before it, a camera firing
  // twice in quick succession) lie more than tol from every other image (tol <= 2 ms, triggers
  // >= 40 ms apart), so each forms a cluster of its own.
  std::vector<std::vector<std::pair<int64_t, int>>> kept(t_trigger.size());
  std::vector<std::pair<int64_t, int>> lone;
  std::vector<int> extra_cam(t_trigger.size(), -1);
  for (size_t k = 0; k < t_trigger.size() && n > 0; ++k) {
    if (rng->chance(0.15)) extra_cam[k] = static_cast<int>(rng->uni(0, n - 1));
  }
  int value = 0;
  for (int c = 0; c < n; ++c) {
    for (size_t k = 0; k < t_trigger.size(); ++k) {
      if (extra_cam[k] == c) {
        const int64_t t = t_trigger[k] - rng->uni(6 * kMs, 10 * kMs);
        per_cam[c].push_back(CameraFrame{c, t, tinyImage(++value), {}, std::nullopt});
        lone.push_back({t, c});
      }
      const double r = std::uniform_real_distribution<double>(0, 1)(rng->engine());
      int64_t t = 0;
      if (r < 0.12) continue;  // dropped
      if (r < 0.22) {
        t = t_trigger[k] + 8 * kMs + 3 * kMs * c;
        lone.push_back({t, c});
      } else {
        t = t_trigger[k] + rng->uni(-tol * 45 / 100, tol * 45 / 100);
        kept[k].push_back({t, c});
      }
      per_cam[c].push_back(CameraFrame{c, t, tinyImage(++value), {}, std::nullopt});
      if (rng->chance(0.05)) {  // a stamp going backwards: skipped and counted
        per_cam[c].push_back(
            CameraFrame{c, t - rng->uni(0, 30 * kMs), tinyImage(++value), {}, std::nullopt});
        ++sc->images_backwards[c];
      }
    }
  }
  for (int i = 0; i < 2 && n > 0; ++i) {
    if (!rng->chance(0.2)) continue;
    const int bad_id = rng->chance(0.5) ? n : -1;
    per_cam[n].push_back(
        CameraFrame{bad_id, rng->uni(0, 3'000 * kMs), tinyImage(++value), {}, std::nullopt});
    ++sc->images_invalid_camera;
  }
  sc->inputs.images = interleave(per_cam, rng);
  if (!sc->camera_mode) {
    sc->images_ignored = static_cast<int64_t>(sc->inputs.images.size());
    sc->images_invalid_camera = 0;
    sc->images_backwards.assign(n, 0);
    return;
  }
  for (auto& imgs : kept) {
    std::sort(imgs.begin(), imgs.end());
    if (static_cast<int>(imgs.size()) >= quorum) {
      ExpectedTrigger e;
      e.t_ns = imgs[(imgs.size() - 1) / 2].first;
      for (const auto& [t, c] : imgs) e.cams.push_back(c);
      std::sort(e.cams.begin(), e.cams.end());
      sc->triggers.push_back(e);
    } else {
      for (const auto& [t, c] : imgs) sc->unmatched.push_back({c, t});
    }
  }
  for (const auto& [t, c] : lone) {
    if (quorum == 1) {
      sc->triggers.push_back({t, {c}});
    } else {
      sc->unmatched.push_back({c, t});
    }
  }
  std::sort(sc->triggers.begin(), sc->triggers.end(),
            [](const ExpectedTrigger& a, const ExpectedTrigger& b) { return a.t_ns < b.t_ns; });
  std::sort(sc->unmatched.begin(), sc->unmatched.end(),
            [](const UnmatchedImage& a, const UnmatchedImage& b) {
              return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.cam_id < b.cam_id;
            });
}

void makeScans(const ScenarioShape& shape, int64_t t_begin, Rng* rng, Scenario* sc) {
  int64_t t_scan = t_begin - rng->uni(0, 400 * kMs);
  const int64_t period = rng->uni(60 * kMs, 120 * kMs);
  const bool irregular = rng->chance(0.3);  // random spacing, repeated stamps included
  std::optional<int64_t> last_accepted;
  float next_id = 0.f;  // intensity carries a unique id (exact below 2^24)
  for (int s = 0; s < shape.num_scans; ++s) {
    LidarScan scan;
    const bool backwards = last_accepted && rng->chance(0.08);
    if (backwards) {
      scan.t_ns = *last_accepted - rng->uni(1, 50 * kMs);
    } else {
      scan.t_ns = t_scan;
      last_accepted = t_scan;
      t_scan += irregular ? (rng->chance(0.2) ? 0 : rng->uni(0, period)) : period;
    }
    const int64_t duration = rng->uni(0, period * 3 / 2);
    const int n = static_cast<int>(rng->uni(0, shape.max_points_per_scan));
    for (int i = 0; i < n; ++i) {
      LidarPoint p;
      p.p_l = Eigen::Vector3f(rng->real(-20, 20), rng->real(-20, 20), rng->real(-3, 3));
      p.intensity = next_id;
      next_id += 1.f;
      p.ring = static_cast<uint8_t>(rng->uni(0, 63));
      p.t_offset_ns = rng->uni(0, duration);
      if (rng->chance(0.04)) p.p_l.y() = rng->chance(0.5) ? NAN : INFINITY;
      if (rng->chance(0.03)) p.t_offset_ns = -rng->uni(1, kMs);
      if (rng->chance(0.01)) p.t_offset_ns = std::numeric_limits<int64_t>::max() - rng->uni(0, kMs);
      scan.points.push_back(p);
    }
    sc->inputs.scans.push_back(std::move(scan));
    sc->scan_backwards.push_back(backwards);
  }
}

void makeImu(const ScenarioShape& shape, int64_t t_begin, Rng* rng, Scenario* sc) {
  if (!shape.with_imu) return;
  const int64_t period = rng->uni(1 * kMs, 20 * kMs);
  const int64_t start = t_begin - rng->uni(-100 * kMs, 300 * kMs);
  const int64_t stop = start + rng->uni(0, 3'000 * kMs);
  int64_t gap_begin = 0, gap_end = 0;
  if (rng->chance(0.3)) {
    gap_begin = rng->uni(start, stop);
    gap_end = gap_begin + rng->uni(30 * kMs, 250 * kMs);
  }
  for (int64_t i = 0;; ++i) {
    const int64_t t = start + i * period + rng->uni(-period / 5, period / 5);
    if (t > stop) break;
    if (t >= gap_begin && t < gap_end) continue;
    ImuSample s;
    s.t_ns = t;
    s.gyro_b = Eigen::Vector3d(rng->real(-1, 1), rng->real(-1, 1), rng->real(-1, 1));
    s.accel_b = Eigen::Vector3d(rng->real(-10, 10), rng->real(-10, 10), rng->real(-10, 10));
    if (rng->chance(0.01)) {
      s.accel_b.z() = NAN;
      ++sc->imu_non_finite;
    } else {
      sc->imu_accepted.push_back(s);
    }
    sc->inputs.imu.push_back(s);
    if (!sc->imu_accepted.empty() && rng->chance(0.02)) {
      ImuSample back = sc->imu_accepted.back();
      back.t_ns -= rng->uni(0, 3 * period);
      sc->inputs.imu.push_back(back);
      ++sc->imu_backwards;
    }
  }
}

/// Arrival = stamp (a scan: its last point) + a random per-stream latency (< 0.3 s, so under the
/// default 1 s lag no item arrives late); kept monotone per stream, then merged by arrival time.
void makeArrival(Rng* rng, Scenario* sc) {
  std::vector<Arrival> all;
  auto add_stream = [&](Arrival::Kind kind, const std::vector<std::pair<size_t, int64_t>>& items) {
    const int64_t base = rng->chance(0.5) ? rng->uni(0, 30 * kMs) : rng->uni(0, 250 * kMs);
    int64_t last = std::numeric_limits<int64_t>::min();
    for (const auto& [index, stamp] : items) {
      last = std::max(last, stamp + base + rng->uni(0, 20 * kMs));
      all.push_back({kind, index, last});
    }
  };
  std::vector<std::pair<size_t, int64_t>> imu, scans;
  for (size_t i = 0; i < sc->inputs.imu.size(); ++i) imu.push_back({i, sc->inputs.imu[i].t_ns});
  for (size_t i = 0; i < sc->inputs.scans.size(); ++i) {
    int64_t end = 0;
    for (const LidarPoint& p : sc->inputs.scans[i].points) {
      end = std::max(end, std::clamp<int64_t>(p.t_offset_ns, 0, 300 * kMs));
    }
    scans.push_back({i, sc->inputs.scans[i].t_ns + end});
  }
  add_stream(Arrival::kImu, imu);
  add_stream(Arrival::kScan, scans);
  // One stream per camera id (invalid ids form their own streams).
  std::vector<int> ids;
  for (const CameraFrame& f : sc->inputs.images) ids.push_back(f.cam_id);
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  for (int id : ids) {
    std::vector<std::pair<size_t, int64_t>> cam;
    for (size_t i = 0; i < sc->inputs.images.size(); ++i) {
      if (sc->inputs.images[i].cam_id == id) cam.push_back({i, sc->inputs.images[i].t_ns});
    }
    add_stream(Arrival::kImage, cam);
  }
  std::stable_sort(all.begin(), all.end(), [](const Arrival& a, const Arrival& b) {
    return a.t_arrival_ns < b.t_arrival_ns;
  });
  sc->arrival = std::move(all);
}

}  // namespace

ScenarioShape genScenarioShape() {
  ScenarioShape s;
  s.num_cameras = *rc::gen::resize(100, rc::gen::inRange(0, 5));  // uniform at every size
  s.lidar_triggers = s.num_cameras > 0 && *rc::gen::weightedElement<bool>({{1, true}, {6, false}});
  s.quorum = s.num_cameras > 0 ? *rc::gen::inRange(0, s.num_cameras + 1) : 0;
  s.num_triggers = *rc::gen::inRange(0, 16);
  s.num_scans = *rc::gen::inRange(0, 20);
  s.max_points_per_scan = *rc::gen::inRange(0, 60);
  s.window_ns = *rc::gen::weightedElement<int64_t>(
      {{2, kUnboundedNs}, {1, 15 * kMs}, {1, 40 * kMs}, {1, 80 * kMs}, {1, 200 * kMs}});
  s.reach_ns = *rc::gen::element<int64_t>(0, 3 * kMs, 25 * kMs, 100 * kMs, kUnboundedNs);
  s.with_imu = *rc::gen::weightedElement<bool>({{6, true}, {1, false}});
  s.seed = *rc::gen::arbitrary<uint64_t>();
  return s;
}

Scenario makeScenario(const ScenarioShape& shape) {
  Rng rng(shape.seed);
  Scenario sc;
  sc.config.num_cameras = shape.num_cameras;
  sc.config.trigger_source =
      shape.lidar_triggers ? TriggerSource::kLidarScanEnd : TriggerSource::kAuto;
  sc.config.min_images_per_trigger = shape.quorum;
  sc.config.max_point_to_trigger_ns = shape.window_ns;
  sc.config.imu_boundary_reach_ns = shape.reach_ns;
  sc.camera_mode = shape.num_cameras > 0 && !shape.lidar_triggers;

  const int64_t t0 = 1'000'000'000 + rng.uni(0, 100 * kMs);
  std::vector<int64_t> t_trigger;
  for (int k = 0; k < shape.num_triggers; ++k) {
    t_trigger.push_back(k == 0 ? t0 : t_trigger.back() + rng.uni(40 * kMs, 150 * kMs));
  }
  makeImages(shape, t_trigger, &rng, &sc);
  makeScans(shape, t0, &rng, &sc);
  makeImu(shape, t0, &rng, &sc);
  makeArrival(&rng, &sc);
  return sc;
}

std::string describe(const ScenarioShape& s) {
  std::ostringstream os;
  os << "cameras=" << s.num_cameras << " lidar_triggers=" << s.lidar_triggers
     << " quorum=" << s.quorum << " triggers=" << s.num_triggers << " scans=" << s.num_scans
     << " max_points=" << s.max_points_per_scan << " window_ns=" << s.window_ns
     << " reach_ns=" << s.reach_ns << " imu=" << s.with_imu << " seed=" << s.seed;
  return os.str();
}

namespace {

bool samePoint(const TimedPoint& a, const TimedPoint& b) {
  return a.t_ns == b.t_ns && a.point.t_offset_ns == b.point.t_offset_ns &&
         a.point.ring == b.point.ring && a.point.intensity == b.point.intensity &&
         a.point.p_l == b.point.p_l;
}

bool sameImu(const ImuSample& a, const ImuSample& b) {
  return a.t_ns == b.t_ns && a.gyro_b == b.gyro_b && a.accel_b == b.accel_b;
}

bool sameImage(const CameraFrame& a, const CameraFrame& b) {
  return a.cam_id == b.cam_id && a.t_ns == b.t_ns && a.gray.data == b.gray.data;
}

template <typename T, typename Eq>
bool sameList(const std::vector<T>& a, const std::vector<T>& b, Eq eq) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (!eq(a[i], b[i])) return false;
  }
  return true;
}

}  // namespace

bool samePackets(const std::vector<MeasurementPacket>& a, const std::vector<MeasurementPacket>& b,
                 std::string* why) {
  if (a.size() != b.size()) {
    *why = "packet count " + std::to_string(a.size()) + " vs " + std::to_string(b.size());
    return false;
  }
  for (size_t k = 0; k < a.size(); ++k) {
    const MeasurementPacket& p = a[k];
    const MeasurementPacket& q = b[k];
    const std::string at = " in packet " + std::to_string(k);
    if (p.t_sync_ns != q.t_sync_ns || p.t_prev_sync_ns != q.t_prev_sync_ns) {
      *why = "sync times" + at;
      return false;
    }
    if (!sameList(p.points, q.points, samePoint)) {
      *why = "points" + at;
      return false;
    }
    if (!sameList(p.imu, q.imu, sameImu)) {
      *why = "imu" + at;
      return false;
    }
    if (!sameList(p.images, q.images, sameImage)) {
      *why = "images" + at;
      return false;
    }
    if (p.missing_cameras != q.missing_cameras) {
      *why = "missing cameras" + at;
      return false;
    }
  }
  return true;
}

}  // namespace omnilivo::test
