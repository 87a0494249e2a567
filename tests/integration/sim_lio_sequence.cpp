#include "tests/integration/sim_lio_sequence.h"

#include <chrono>
#include <utility>

#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_simulator.h"

namespace omnilivo::integration {

struct SimLioSequence::Impl {
  std::string name;
  std::unique_ptr<SequenceSimulator> sim;
  std::vector<SensorMeasurement> measurements;
  size_t next = 0;
  bool streaming = false;
  double seconds = 0.0;
};

SimLioSequence::SimLioSequence(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimLioSequence::~SimLioSequence() = default;

Result<std::unique_ptr<SimLioSequence>> SimLioSequence::create(const std::string& scenario_name,
                                                               const SimLioOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path =
      std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios/" + scenario_name + ".yaml";
  Result<Scenario> scenario =
      loadScenarioYaml(path, options.full_size ? ScenarioSize::kFull : ScenarioSize::kCi);
  if (!scenario.ok()) return Error{scenario.error()};
  SequenceOptions sequence;
  sequence.cameras = false;
  sequence.duration_s = options.duration_s;
  sequence.lidar_points_per_scan = options.points_per_scan;
  sequence.seed = options.seed;
  Result<std::unique_ptr<SequenceSimulator>> sim = SequenceSimulator::create(*scenario, sequence);
  if (!sim.ok()) return Error{scenario_name + ": " + sim.error()};
  auto impl = std::make_unique<Impl>();
  impl->name = scenario_name;
  impl->sim = std::move(*sim);
  impl->streaming = !options.keep_measurements;
  if (!impl->streaming) {
    SensorMeasurement m;
    while (impl->sim->next(m)) impl->measurements.push_back(std::move(m));
    if (!impl->sim->error().empty()) return Error{scenario_name + ": " + impl->sim->error()};
  }
  impl->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::unique_ptr<SimLioSequence>(new SimLioSequence(std::move(impl)));
}

const std::string& SimLioSequence::name() const { return impl_->name; }
const RigCalib& SimLioSequence::rig() const { return impl_->sim->rig(); }
const std::vector<SensorMeasurement>& SimLioSequence::measurements() const {
  return impl_->measurements;
}
bool SimLioSequence::next(SensorMeasurement& m) {
  if (impl_->streaming) return impl_->sim->next(m);
  if (impl_->next >= impl_->measurements.size()) return false;
  m = impl_->measurements[impl_->next++];
  return true;
}
const std::string& SimLioSequence::error() const { return impl_->sim->error(); }
double SimLioSequence::duration_s() const { return impl_->sim->duration_s(); }
double SimLioSequence::simulation_seconds() const { return impl_->seconds; }

Eigen::Isometry3d SimLioSequence::truthAt(int64_t t_ns) const {
  const PoseDerivatives s = impl_->sim->trajectory().State(impl_->sim->toScenarioSeconds(t_ns));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R_w_b;
  T.translation() = s.p_w;
  return T;
}

}  // namespace omnilivo::integration
