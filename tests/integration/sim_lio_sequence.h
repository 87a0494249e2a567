#pragma once
// A simulated scenario (scenes/scenarios/<name>.yaml) in memory for the integration tests, LIO
// only (no camera is rendered, the rig has no cameras), with its exact ground truth T_w_b(t)
// from the scenario's trajectory. Kept apart from the estimator side because
// sim/motion/trajectory.h's class Trajectory clashes with estimator/types/trajectory.h's alias in
// one translation unit.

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

struct SimLioOptions {
  std::optional<double> duration_s;  // default: the scenario's CI duration
  int points_per_scan = 0;           // > 0 overrides the scenario's LiDAR density
  std::optional<uint64_t> seed;      // overrides the scenario's seed
  bool full_size = false;            // the scenario's full duration instead of its CI one
  // false: nothing is simulated up front; next() pulls measurements from the simulator one by
  // one (memory stays that of the simulator, not of the whole sequence).
  bool keep_measurements = true;
};

class SimLioSequence {
 public:
  /// Simulates the whole sequence (errors: unknown scenario, broken scene, simulator failure).
  static Result<std::unique_ptr<SimLioSequence>> create(const std::string& scenario_name,
                                                        const SimLioOptions& options = {});
  ~SimLioSequence();

  const std::string& name() const;
  const RigCalib& rig() const;
  /// Every measurement in stream order (empty unless keep_measurements).
  const std::vector<SensorMeasurement>& measurements() const;
  /// The next measurement: from the kept ones, or pulled from the simulator; false at the end
  /// (error() says whether the simulator failed).
  bool next(SensorMeasurement& m);
  const std::string& error() const;
  double duration_s() const;
  /// The true body pose at a stamp, in the simulator's world (clamped to the trajectory).
  Eigen::Isometry3d truthAt(int64_t t_ns) const;
  /// Wall seconds the up-front simulation took (0 when streaming).
  double simulation_seconds() const;

 private:
  struct Impl;
  explicit SimLioSequence(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace omnilivo::integration
