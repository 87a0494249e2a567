#pragma once
// A simulated scenario (scenes/scenarios/<name>.yaml) in memory WITH its cameras, for the LIVO
// integration tests: every measurement in stream order, the exposure truth of every camera frame
// and the exact body pose T_w_b(t). Simulated once, replayed by every variant. Only estimator plain
// structs in this header; the simulator stays in the .cpp.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo::integration {

// The same alias as estimator/pipeline/estimator_runner.h and sim/sequence/sequence_simulator.h.
using SensorMeasurement = std::variant<ImuSample, LidarScan, CameraFrame>;

struct SimLivoOptions {
  double duration_s = 8.0;       // scenario seconds (the scenarios start with ~1 s standing still)
  int max_image_width = 320;     // images scaled down to at most this width (intrinsics alike)
  int points_per_scan = 0;       // > 0 overrides the scenario's LiDAR density
  std::optional<uint64_t> seed;  // overrides the scenario's seed
};

/// What a camera frame was taken with (the simulator's CameraTruth, reduced).
struct ExposureTruth {
  int cam_id = 0;
  int64_t t_ns = 0;
  double exposure_ratio = 1.0;  // t_c of Eq. (5) relative to the rig's nominal exposure
};

class SimLivoSequence {
 public:
  /// Simulates the whole sequence (errors: unknown scenario, broken scene, simulator failure).
  static Result<std::unique_ptr<SimLivoSequence>> create(const std::string& scenario_name,
                                                         const SimLivoOptions& options = {});
  ~SimLivoSequence();

  const std::string& name() const;
  const RigCalib& rig() const;
  /// Every measurement in stream order.
  const std::vector<SensorMeasurement>& measurements() const;
  /// One entry per camera frame, in stream order.
  const std::vector<ExposureTruth>& exposures() const;
  double duration_s() const;
  /// The true body pose at a stamp, in the simulator's world (clamped to the trajectory).
  Eigen::Isometry3d truthAt(int64_t t_ns) const;
  /// Wall seconds the simulation took.
  double simulation_seconds() const;

 private:
  struct Impl;
  explicit SimLivoSequence(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnilivo::integration
