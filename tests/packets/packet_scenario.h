#pragma once
// Random packet-builder scenarios (triggers with jitter, dropped and delayed images, scans with
// random per-point offsets and bad points, IMU at random rates with gaps and backwards samples)
// together with what the generator knows the builder must find. Used by the property tests.

#include <cstdint>
#include <string>
#include <vector>

#include "estimator/packets/packet_builder.h"

namespace omnilivo::test {

/// The few numbers that shape a scenario (drawn by RapidCheck, so they shrink); the bulk
/// randomness comes from a std::mt19937_64 seeded with `seed`.
struct ScenarioShape {
  int num_cameras = 0;
  bool lidar_triggers = false;  // force TriggerSource::kLidarScanEnd
  int quorum = 0;               // PacketBuilderConfig::min_images_per_trigger
  int num_triggers = 0;
  int num_scans = 0;
  int max_points_per_scan = 0;
  int64_t window_ns = kUnboundedNs;  // max_point_to_trigger_ns
  int64_t reach_ns = 100'000'000;    // imu_boundary_reach_ns
  bool with_imu = true;
  uint64_t seed = 0;
};

struct ExpectedTrigger {
  int64_t t_ns = 0;
  std::vector<int> cams;  // cameras with an image, sorted
};

/// One pushed item in arrival order: which stream and the index into PacketInputs' vector.
struct Arrival {
  enum Kind { kImu, kScan, kImage } kind = kImu;
  size_t index = 0;
  int64_t t_arrival_ns = 0;
};

struct Scenario {
  PacketBuilderConfig config;
  PacketInputs inputs;
  bool camera_mode = false;
  // Ground truth.
  std::vector<ExpectedTrigger> triggers;  // camera mode (LiDAR mode: computed by the test)
  std::vector<UnmatchedImage> unmatched;  // sorted by (t_ns, cam_id)
  std::vector<int64_t> images_backwards;  // per camera
  int64_t images_invalid_camera = 0;
  int64_t images_ignored = 0;
  std::vector<ImuSample> imu_accepted;
  int64_t imu_backwards = 0;
  int64_t imu_non_finite = 0;
  std::vector<bool> scan_backwards;  // per input scan
  std::vector<Arrival> arrival;      // every input item once, streams in their order
};

ScenarioShape genScenarioShape();  // call inside a RapidCheck property
Scenario makeScenario(const ScenarioShape& shape);
std::string describe(const ScenarioShape& shape);

/// Field-by-field equality of packet lists; `why` says where they differ.
bool samePackets(const std::vector<MeasurementPacket>& a, const std::vector<MeasurementPacket>& b,
                 std::string* why);

}  // namespace omnilivo::test
