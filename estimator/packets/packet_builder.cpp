#include "estimator/packets/packet_builder.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace omnilivo {

namespace {

// Time bounds are computed in 128 bits so that stamps anywhere in int64 never overflow and
// "no bound" is a real infinity.
using Wide = __int128;
constexpr Wide kInf = Wide(1) << 100;

Wide bound(int64_t duration_ns) {
  return duration_ns == kUnboundedNs ? kInf : Wide(std::max<int64_t>(0, duration_ns));
}

Wide floorHalf(Wide s) { return s >= 0 ? s / 2 : -((-s + 1) / 2); }

int64_t clampToInt64(Wide v) {
  if (v > Wide(std::numeric_limits<int64_t>::max())) return std::numeric_limits<int64_t>::max();
  if (v < Wide(std::numeric_limits<int64_t>::min())) return std::numeric_limits<int64_t>::min();
  return static_cast<int64_t>(v);
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

int autoQuorum(const PacketBuilderConfig& c) {
  if (c.min_images_per_trigger > 0) return c.min_images_per_trigger;
  return std::max(1, (c.num_cameras + 1) / 2);
}

bool cameraTriggered(const PacketBuilderConfig& c) {
  switch (c.trigger_source) {
    case TriggerSource::kCameras:
      return true;
    case TriggerSource::kLidarScanEnd:
      return false;
    case TriggerSource::kAuto:
    default:
      return c.num_cameras > 0;
  }
}

bool earlierPoint(const TimedPoint& a, const TimedPoint& b) { return a.t_ns < b.t_ns; }

}  // namespace

const char* toString(PointDropReason reason) {
  switch (reason) {
    case PointDropReason::kNonFinite:
      return "non_finite";
    case PointDropReason::kBadTimeOffset:
      return "bad_time_offset";
    case PointDropReason::kScanBackwards:
      return "scan_backwards";
    case PointDropReason::kLateArrival:
      return "late_arrival";
    case PointDropReason::kBeforeFirstTrigger:
      return "before_first_trigger";
    case PointDropReason::kOutsideTriggerWindow:
      return "outside_trigger_window";
  }
  return "unknown";
}

int64_t PacketReport::pointsDroppedTotal() const {
  int64_t n = 0;
  for (int64_t d : points_dropped) n += d;
  return n;
}

bool PacketReport::operator==(const PacketReport& o) const {
  return packets == o.packets && points_in == o.points_in && points_assigned == o.points_assigned &&
         points_dropped == o.points_dropped &&
         missing_images_per_camera == o.missing_images_per_camera &&
         unmatched_images == o.unmatched_images &&
         images_backwards_per_camera == o.images_backwards_per_camera &&
         images_invalid_camera == o.images_invalid_camera && images_ignored == o.images_ignored &&
         images_late_arrival == o.images_late_arrival && imu_backwards == o.imu_backwards &&
         imu_non_finite == o.imu_non_finite && imu_late_arrival == o.imu_late_arrival &&
         imu_gaps == o.imu_gaps && packets_imu_incomplete == o.packets_imu_incomplete &&
         scans_backwards == o.scans_backwards && scans_late_arrival == o.scans_late_arrival &&
         triggers_non_monotonic == o.triggers_non_monotonic &&
         pushes_after_flush == o.pushes_after_flush;
}

PacketAssembler::PacketAssembler(const PacketBuilderConfig& config)
    : PacketAssembler(config, /*eager=*/true) {}

PacketAssembler::PacketAssembler(const PacketBuilderConfig& config, bool eager)
    : config_(config),
      camera_triggers_(cameraTriggered(config)),
      eager_(eager),
      clusterer_(config.num_cameras, config.sync_tolerance_ns, autoQuorum(config)) {
  config_.num_cameras = std::max(0, config_.num_cameras);
  last_image_ns_.resize(config_.num_cameras);
  report_.missing_images_per_camera.assign(config_.num_cameras, 0);
  report_.images_backwards_per_camera.assign(config_.num_cameras, 0);
}

// --- Watermarks: lower bounds on the stamps every stream can still deliver ------------------

bool PacketAssembler::isLateArrival(int64_t t_ns) const {
  if (!eager_ || config_.max_stream_lag_ns <= 0 || !newest_stamp_) return false;
  return Wide(t_ns) < Wide(*newest_stamp_) - config_.max_stream_lag_ns;
}

void PacketAssembler::noteStamp(int64_t t_ns) {
  newest_stamp_ = newest_stamp_ ? std::max(*newest_stamp_, t_ns) : t_ns;
}

namespace {

/// Every stamp the stream accepts from now on is >= this (strict streams: > last).
Wide nextStampLowerBound(const std::optional<int64_t>& last, bool strictly_increasing,
                         const std::optional<int64_t>& newest, int64_t lag_ns, bool eager) {
  Wide lb = last ? Wide(*last) + (strictly_increasing ? 1 : 0) : -kInf;
  if (eager && lag_ns > 0 && newest) lb = std::max(lb, Wide(*newest) - lag_ns);
  return lb;
}

}  // namespace

Wide PacketAssembler::cameraHorizon() const {
  if (flushed_) return kInf;
  Wide horizon = kInf;
  for (const auto& last : last_image_ns_) {
    horizon = std::min(
        horizon, nextStampLowerBound(last, true, newest_stamp_, config_.max_stream_lag_ns, eager_));
  }
  return horizon;
}

Wide PacketAssembler::futureTriggerLowerBound() const {
  if (flushed_) return kInf;
  if (!camera_triggers_) {
    // A scan's end is not before its t_ns.
    return nextStampLowerBound(last_scan_ns_, false, newest_stamp_, config_.max_stream_lag_ns,
                               eager_);
  }
  Wide lb = cameraHorizon();
  if (auto open = clusterer_.earliestOpenNs()) lb = std::min(lb, Wide(*open));
  return lb;
}

// --- Pushes -----------------------------------------------------------------------------------

void PacketAssembler::pushImu(const ImuSample& sample) {
  if (flushed_) {
    ++report_.pushes_after_flush;
    return;
  }
  if (!finite(sample.gyro_b) || !finite(sample.accel_b)) {
    ++report_.imu_non_finite;
    return;
  }
  if (last_imu_ns_ && sample.t_ns <= *last_imu_ns_) {
    ++report_.imu_backwards;
    return;
  }
  if (isLateArrival(sample.t_ns)) {
    ++report_.imu_late_arrival;
    return;
  }
  if (last_imu_ns_ && Wide(sample.t_ns) - *last_imu_ns_ > Wide(config_.imu_gap_threshold_ns)) {
    report_.imu_gaps.push_back({*last_imu_ns_, sample.t_ns});
  }
  last_imu_ns_ = sample.t_ns;
  noteStamp(sample.t_ns);
  imu_.push_back(sample);
  if (eager_) advance();
}

void PacketAssembler::pushScan(const LidarScan& scan) {
  if (flushed_) {
    ++report_.pushes_after_flush;
    return;
  }
  const int64_t n = static_cast<int64_t>(scan.points.size());
  report_.points_in += n;
  if (last_scan_ns_ && scan.t_ns < *last_scan_ns_) {
    ++report_.scans_backwards;
    report_.points_dropped[static_cast<int>(PointDropReason::kScanBackwards)] += n;
    return;
  }
  if (isLateArrival(scan.t_ns)) {
    ++report_.scans_late_arrival;
    report_.points_dropped[static_cast<int>(PointDropReason::kLateArrival)] += n;
    return;
  }
  last_scan_ns_ = scan.t_ns;
  noteStamp(scan.t_ns);

  std::optional<int64_t> scan_end_ns;
  for (const LidarPoint& p : scan.points) {
    if (!p.p_l.allFinite()) {
      dropPoint(PointDropReason::kNonFinite);
      continue;
    }
    int64_t tau = 0;
    if (p.t_offset_ns < 0 || __builtin_add_overflow(scan.t_ns, p.t_offset_ns, &tau)) {
      dropPoint(PointDropReason::kBadTimeOffset);
      continue;
    }
    points_.push_back(TimedPoint{p, tau});
    scan_end_ns = scan_end_ns ? std::max(*scan_end_ns, tau) : tau;
  }
  if (!camera_triggers_ && scan_end_ns) acceptTrigger(SyncTrigger{*scan_end_ns, {}, {}});
  if (eager_) advance();
}

void PacketAssembler::pushImage(const CameraFrame& frame) {
  if (flushed_) {
    ++report_.pushes_after_flush;
    return;
  }
  if (!camera_triggers_) {
    ++report_.images_ignored;
    return;
  }
  if (frame.cam_id < 0 || frame.cam_id >= config_.num_cameras) {
    ++report_.images_invalid_camera;
    return;
  }
  std::optional<int64_t>& last = last_image_ns_[frame.cam_id];
  if (last && frame.t_ns <= *last) {
    ++report_.images_backwards_per_camera[frame.cam_id];
    return;
  }
  if (isLateArrival(frame.t_ns)) {
    ++report_.images_late_arrival;
    return;
  }
  last = frame.t_ns;
  noteStamp(frame.t_ns);
  clusterer_.add(frame);
  if (eager_) advance();
}

void PacketAssembler::flush() {
  if (flushed_) return;
  flushed_ = true;
  advance();
}

std::optional<MeasurementPacket> PacketAssembler::pop() {
  if (ready_.empty()) return std::nullopt;
  MeasurementPacket p = std::move(ready_.front());
  ready_.pop_front();
  return p;
}

std::vector<MeasurementPacket> PacketAssembler::popAll() {
  std::vector<MeasurementPacket> out(std::make_move_iterator(ready_.begin()),
                                     std::make_move_iterator(ready_.end()));
  ready_.clear();
  return out;
}

// --- Triggers and packets ---------------------------------------------------------------------

void PacketAssembler::acceptTrigger(SyncTrigger trigger) {
  if (last_trigger_ns_ && trigger.t_sync_ns <= *last_trigger_ns_) {
    ++report_.triggers_non_monotonic;
    for (const CameraFrame& f : trigger.images)
      report_.unmatched_images.push_back({f.cam_id, f.t_ns});
    return;
  }
  last_trigger_ns_ = trigger.t_sync_ns;
  triggers_.push_back(std::move(trigger));
}

void PacketAssembler::advance() {
  if (camera_triggers_) {
    std::vector<SyncTrigger> closed;
    std::vector<CameraFrame> unmatched;
    clusterer_.close(clampToInt64(cameraHorizon()), flushed_, &closed, &unmatched);
    for (const CameraFrame& f : unmatched) report_.unmatched_images.push_back({f.cam_id, f.t_ns});
    for (SyncTrigger& t : closed) acceptTrigger(std::move(t));
  }
  while (!triggers_.empty() && tryEmitFront()) {
  }
  if (triggers_.empty()) pruneWithoutTriggers();
}

bool PacketAssembler::tryEmitFront() {
  const Wide t_sync = triggers_.front().t_sync_ns;
  const Wide w = bound(config_.max_point_to_trigger_ns);
  const Wide reach = bound(config_.imu_boundary_reach_ns);

  // Points this packet claims: tau <= claim_upper (Eq. 2, ties to the earlier trigger).
  Wide claim_upper = t_sync + w;
  if (triggers_.size() > 1) {
    claim_upper = std::min(claim_upper, floorHalf(t_sync + triggers_[1].t_sync_ns));
  } else if (!flushed_) {
    // No next trigger yet: only safe when no future trigger can be nearer to a point within w.
    if (!(w < kInf && futureTriggerLowerBound() >= t_sync + 2 * w)) return false;
  }
  if (!flushed_) {
    const Wide next_point =
        nextStampLowerBound(last_scan_ns_, false, newest_stamp_, config_.max_stream_lag_ns, eager_);
    if (!(next_point > claim_upper)) return false;
    const Wide next_imu =
        nextStampLowerBound(last_imu_ns_, true, newest_stamp_, config_.max_stream_lag_ns, eager_);
    const bool imu_final = (last_imu_ns_ && Wide(*last_imu_ns_) >= t_sync) ||
                           (reach < kInf && next_imu > t_sync + reach);
    if (!imu_final) return false;
  }
  emitFront(claim_upper);
  return true;
}

void PacketAssembler::emitFront(Wide claim_upper) {
  SyncTrigger trigger = std::move(triggers_.front());
  triggers_.pop_front();
  const int64_t t_sync = trigger.t_sync_ns;
  const int64_t t_prev = last_emitted_ns_ ? *last_emitted_ns_ : t_sync;
  const Wide w = bound(config_.max_point_to_trigger_ns);
  const Wide reach = bound(config_.imu_boundary_reach_ns);

  MeasurementPacket packet;
  packet.t_sync_ns = t_sync;
  packet.t_prev_sync_ns = t_prev;

  // Eq. (2): points nearest to this trigger, re-timed to it.
  sortPoints();
  while (!points_.empty() && Wide(points_.front().t_ns) <= claim_upper) {
    TimedPoint p = std::move(points_.front());
    points_.pop_front();
    --sorted_points_;
    const Wide dt = Wide(p.t_ns) - t_sync;
    if (dt < -w || dt > w) {
      dropPoint(dt < -w && !last_emitted_ns_ ? PointDropReason::kBeforeFirstTrigger
                                             : PointDropReason::kOutsideTriggerWindow);
      continue;
    }
    p.point.t_offset_ns = clampToInt64(dt);
    packet.points.push_back(std::move(p));
  }

  // IMU over [t_prev, t_sync] with the boundary samples on both sides (shared with neighbours).
  auto by_time = [](const ImuSample& s, int64_t t) { return s.t_ns < t; };
  auto after_time = [](int64_t t, const ImuSample& s) { return t < s.t_ns; };
  auto first_after_prev = std::upper_bound(imu_.begin(), imu_.end(), t_prev, after_time);
  auto begin = first_after_prev;
  if (begin != imu_.begin() && Wide(std::prev(begin)->t_ns) >= Wide(t_prev) - reach) --begin;
  auto end = std::lower_bound(imu_.begin(), imu_.end(), t_sync, by_time);
  if (end != imu_.end() && Wide(end->t_ns) <= Wide(t_sync) + reach) ++end;
  if (begin < end) packet.imu.assign(begin, end);
  if (packet.imu.empty() || packet.imu.front().t_ns > t_prev || packet.imu.back().t_ns < t_sync) {
    ++report_.packets_imu_incomplete;
  }
  // Keep what the next packet starts from: the last sample in [t_sync - reach, t_sync] onwards.
  auto keep = std::upper_bound(imu_.begin(), imu_.end(), t_sync, after_time);
  if (keep != imu_.begin() && Wide(std::prev(keep)->t_ns) >= Wide(t_sync) - reach) --keep;
  imu_.erase(imu_.begin(), keep);

  for (int c : trigger.missing_cameras) ++report_.missing_images_per_camera[c];
  packet.images = std::move(trigger.images);
  packet.missing_cameras = std::move(trigger.missing_cameras);

  ++report_.packets;
  report_.points_assigned += static_cast<int64_t>(packet.points.size());
  last_emitted_ns_ = t_sync;
  ready_.push_back(std::move(packet));
}

void PacketAssembler::pruneWithoutTriggers() {
  // No trigger is pending and every future one is >= F: a point before F - w can never be
  // within w of a trigger, and (before the first packet) no IMU sample before F - reach is used.
  const Wide f = futureTriggerLowerBound();
  const Wide w = bound(config_.max_point_to_trigger_ns);
  const Wide point_limit = f >= kInf ? kInf : f - w;
  sortPoints();
  const PointDropReason reason = last_emitted_ns_ ? PointDropReason::kOutsideTriggerWindow
                                                  : PointDropReason::kBeforeFirstTrigger;
  while (!points_.empty() && Wide(points_.front().t_ns) < point_limit) {
    points_.pop_front();
    --sorted_points_;
    dropPoint(reason);
  }
  if (!last_emitted_ns_) {
    const Wide reach = bound(config_.imu_boundary_reach_ns);
    const Wide imu_limit = f >= kInf ? kInf : f - reach;
    while (!imu_.empty() && Wide(imu_.front().t_ns) < imu_limit) imu_.pop_front();
  }
}

void PacketAssembler::sortPoints() {
  if (sorted_points_ == points_.size()) return;
  auto mid = points_.begin() + static_cast<std::ptrdiff_t>(sorted_points_);
  std::stable_sort(mid, points_.end(), earlierPoint);
  std::inplace_merge(points_.begin(), mid, points_.end(), earlierPoint);
  sorted_points_ = points_.size();
}

std::vector<MeasurementPacket> buildPackets(const PacketInputs& inputs,
                                            const PacketBuilderConfig& config,
                                            PacketReport* report) {
  // The reference: no lag rule and no work until every sample is in, so only stamps and each
  // stream's order decide.
  PacketAssembler assembler(config, /*eager=*/false);
  for (const ImuSample& s : inputs.imu) assembler.pushImu(s);
  for (const LidarScan& s : inputs.scans) assembler.pushScan(s);
  for (const CameraFrame& f : inputs.images) assembler.pushImage(f);
  assembler.flush();
  if (report) *report = assembler.report();
  return assembler.popAll();
}

}  // namespace omnilivo
