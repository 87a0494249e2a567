#pragma once
// Measurement packet builder, paper Eq. (1)-(3): one MeasurementPacket per sync trigger with the
// LiDAR points nearest to it, the IMU samples spanning [t_prev_sync, t_sync] and one image per
// camera. `buildPackets` (batch) and `PacketAssembler` (streaming) return identical packets.
//
// Rules (all decisions depend on stamps and on each stream's own order only):
//  * Acceptance, per stream in push order: an IMU sample with t <= the previous accepted one, a
//    scan with t_ns < the previous accepted one, an image with t <= the previous accepted image
//    of the same camera is skipped and counted ("backwards"); NaN/inf IMU samples are skipped.
//  * Triggers (Eq. 3): from camera images, clustered as in camera_trigger_clusterer.h (window =
//    sync_tolerance_ns, trigger time = lower median of the cluster's stamps, clusters smaller
//    than the quorum are "unmatched"); with no cameras (or TriggerSource::kLidarScanEnd) from
//    LiDAR scan end times, t_ns + max valid point offset (scans without valid points give none).
//    A trigger not later than the previous one is dropped (its images are unmatched).
//  * Points (Eq. 2): absolute time tau = scan.t_ns + t_offset_ns; NaN/inf coordinates and
//    negative or overflowing offsets are dropped. tau goes to argmin_j |tau - t_sync^(j)|, ties
//    to the earlier trigger; if that distance exceeds max_point_to_trigger_ns the point is
//    dropped (kBeforeFirstTrigger when tau is before the first trigger's window or there is no
//    trigger, else kOutsideTriggerWindow). Packet points are sorted by t_ns (ties keep input
//    order); TimedPoint::t_ns is tau, point.t_offset_ns = tau - t_sync_ns.
//  * IMU: with r = imu_boundary_reach_ns, a packet holds every accepted sample in
//    (t_prev_sync, t_sync], plus the last sample in [t_prev_sync - r, t_prev_sync] and the first
//    in [t_sync, t_sync + r] when they exist, so consecutive packets share the samples around
//    their common trigger. The first packet has t_prev_sync_ns = t_sync_ns.
//  * Every trigger gives a packet, even without points or IMU.

#include <array>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <vector>

#include "estimator/packets/camera_trigger_clusterer.h"
#include "estimator/types/measurement.h"

namespace omnilivo {

/// A duration meaning "no bound".
inline constexpr int64_t kUnboundedNs = std::numeric_limits<int64_t>::max();

enum class TriggerSource {
  kAuto,         // cameras when num_cameras > 0, else LiDAR scan ends
  kCameras,      // Eq. (3) camera triggers
  kLidarScanEnd  // LIO only: scan end times; images are ignored (counted)
};

struct PacketBuilderConfig {
  int num_cameras = 0;  // camera ids are 0..num_cameras-1; other ids are rejected (counted)
  TriggerSource trigger_source = TriggerSource::kAuto;
  int64_t sync_tolerance_ns = 2'000'000;  // images within this of a cluster's first are one trigger
  int min_images_per_trigger = 0;         // quorum; 0 = max(1, ceil(num_cameras / 2))
  int64_t max_point_to_trigger_ns = 200'000'000;  // Eq. (2) window; kUnboundedNs = paper's argmin
  int64_t imu_boundary_reach_ns = 100'000'000;    // how far a boundary IMU sample may lie
  int64_t imu_gap_threshold_ns = 20'000'000;      // report consecutive IMU samples farther apart
  // Streaming only: a stream whose newest stamp lags the newest stamp of any stream by more than
  // this is presumed to have nothing older left to send, so a dead sensor does not stall the
  // output; data that then arrives older than (newest stamp - lag) is dropped as a late arrival.
  // <= 0 disables it (a silent stream then holds packets back until flush()). The streaming
  // output equals buildPackets() whenever no data arrives later than that.
  int64_t max_stream_lag_ns = 1'000'000'000;
};

enum class PointDropReason : int {
  kNonFinite = 0,         // NaN/inf coordinates
  kBadTimeOffset,         // t_offset_ns < 0, or scan.t_ns + t_offset_ns overflows
  kScanBackwards,         // the whole scan was skipped: t_ns before the previous scan's
  kLateArrival,           // streaming: the scan arrived after its time was closed
  kBeforeFirstTrigger,    // earlier than the first trigger's window, or no trigger at all
  kOutsideTriggerWindow,  // farther than max_point_to_trigger_ns from every trigger
};
inline constexpr int kNumPointDropReasons = 6;
const char* toString(PointDropReason reason);

struct ImuGap {
  int64_t t_begin_ns = 0;  // consecutive accepted samples farther apart than the threshold
  int64_t t_end_ns = 0;
  bool operator==(const ImuGap& o) const {
    return t_begin_ns == o.t_begin_ns && t_end_ns == o.t_end_ns;
  }
};

struct UnmatchedImage {
  int cam_id = 0;
  int64_t t_ns = 0;
  bool operator==(const UnmatchedImage& o) const { return cam_id == o.cam_id && t_ns == o.t_ns; }
};

/// What the builder did with its input; all counters are cumulative.
struct PacketReport {
  int64_t packets = 0;
  int64_t points_in = 0;  // points of every pushed scan
  int64_t points_assigned = 0;
  std::array<int64_t, kNumPointDropReasons> points_dropped{};  // indexed by PointDropReason
  std::vector<int64_t> missing_images_per_camera;  // packets lacking that camera's image
  std::vector<UnmatchedImage> unmatched_images;    // late/lone images, in closing order
  std::vector<int64_t> images_backwards_per_camera;
  int64_t images_invalid_camera = 0;  // cam_id outside [0, num_cameras)
  int64_t images_ignored = 0;         // LiDAR-triggered mode
  int64_t images_late_arrival = 0;
  int64_t imu_backwards = 0;
  int64_t imu_non_finite = 0;
  int64_t imu_late_arrival = 0;
  std::vector<ImuGap> imu_gaps;
  int64_t packets_imu_incomplete = 0;  // IMU does not reach back to t_prev_sync or up to t_sync
  int64_t scans_backwards = 0;
  int64_t scans_late_arrival = 0;
  int64_t triggers_non_monotonic = 0;  // triggers dropped for not being later than the previous
  int64_t pushes_after_flush = 0;      // ignored

  int64_t dropped(PointDropReason r) const { return points_dropped[static_cast<int>(r)]; }
  int64_t pointsDroppedTotal() const;
  bool operator==(const PacketReport& o) const;
};

/// Batch input: each vector in its stream's order; images of different cameras in any order.
struct PacketInputs {
  std::vector<ImuSample> imu;
  std::vector<LidarScan> scans;
  std::vector<CameraFrame> images;
};

/// Streaming packet builder. Push data in arrival order (each stream in its own order, streams
/// interleaved arbitrarily); a packet becomes ready once every stream has moved past what could
/// still change it (for points: past the midpoint to the next trigger). flush() ends the stream
/// and releases everything; later pushes are ignored and counted.
class PacketAssembler {
 public:
  explicit PacketAssembler(const PacketBuilderConfig& config);

  void pushImu(const ImuSample& sample);
  void pushScan(const LidarScan& scan);
  void pushImage(const CameraFrame& frame);
  void flush();

  bool hasReady() const { return !ready_.empty(); }
  std::optional<MeasurementPacket> pop();
  std::vector<MeasurementPacket> popAll();

  const PacketReport& report() const { return report_; }
  bool usesCameraTriggers() const { return camera_triggers_; }

 private:
  friend std::vector<MeasurementPacket> buildPackets(const PacketInputs&,
                                                     const PacketBuilderConfig&, PacketReport*);
  PacketAssembler(const PacketBuilderConfig& config, bool eager);

  bool isLateArrival(int64_t t_ns) const;
  void noteStamp(int64_t t_ns);
  void acceptTrigger(SyncTrigger trigger);
  void advance();
  bool tryEmitFront();
  void emitFront(__int128 claim_upper);
  void pruneWithoutTriggers();
  void sortPoints();
  void dropPoint(PointDropReason reason) { ++report_.points_dropped[static_cast<int>(reason)]; }
  __int128 futureTriggerLowerBound() const;
  __int128 cameraHorizon() const;

  PacketBuilderConfig config_;
  bool camera_triggers_ = false;
  bool eager_ = true;  // false: work only at flush() (the batch reference)
  bool flushed_ = false;
  PacketReport report_;

  // Newest accepted stamp per stream and over all streams.
  std::optional<int64_t> newest_stamp_;
  std::optional<int64_t> last_imu_ns_;
  std::optional<int64_t> last_scan_ns_;
  std::vector<std::optional<int64_t>> last_image_ns_;

  std::deque<ImuSample> imu_;      // strictly increasing t_ns
  std::deque<TimedPoint> points_;  // unassigned; [0, sorted_points_) sorted by t_ns
  size_t sorted_points_ = 0;
  CameraTriggerClusterer clusterer_;
  std::deque<SyncTrigger> triggers_;  // closed, not yet emitted, increasing
  std::optional<int64_t> last_trigger_ns_;
  std::optional<int64_t> last_emitted_ns_;
  std::deque<MeasurementPacket> ready_;
};

/// Paper Eq. (1)-(3) over whole streams; `report` (optional) receives the counters.
std::vector<MeasurementPacket> buildPackets(const PacketInputs& inputs,
                                            const PacketBuilderConfig& config,
                                            PacketReport* report = nullptr);

}  // namespace omnilivo
