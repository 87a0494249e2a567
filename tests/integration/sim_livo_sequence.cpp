#include "tests/integration/sim_livo_sequence.h"

#include <chrono>
#include <optional>
#include <utility>

#include "sim/scenario/scenario_yaml.h"
#include "sim/sequence/sequence_simulator.h"

namespace omnilivo::integration {

struct SimLivoSequence::Impl {
  std::string name;
  RigCalib rig;
  std::optional<SplineTrajectory> trajectory;  // the simulator (renderer, scene) is freed
  int64_t t0_ns = 0;
  double duration_s = 0.0;
  std::vector<SensorMeasurement> measurements;
  std::vector<ExposureTruth> exposures;
  double seconds = 0.0;
};

SimLivoSequence::SimLivoSequence(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimLivoSequence::~SimLivoSequence() = default;

Result<std::unique_ptr<SimLivoSequence>> SimLivoSequence::create(const std::string& scenario_name,
                                                                 const SimLivoOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string path =
      std::string(OMNILIVO_SOURCE_DIR) + "/scenes/scenarios/" + scenario_name + ".yaml";
  Result<Scenario> scenario = loadScenarioYaml(path, ScenarioSize::kCi);
  if (!scenario.ok()) return Error{scenario.error()};
  SequenceOptions sequence;
  sequence.cameras = true;
  sequence.duration_s = options.duration_s;
  sequence.max_image_width = options.max_image_width;
  sequence.lidar_points_per_scan = options.points_per_scan;
  sequence.seed = options.seed;
  Result<std::unique_ptr<SequenceSimulator>> sim = SequenceSimulator::create(*scenario, sequence);
  if (!sim.ok()) return Error{scenario_name + ": " + sim.error()};
  auto impl = std::make_unique<Impl>();
  impl->name = scenario_name;
  SequenceSimulator& simulator = **sim;
  impl->rig = simulator.rig();
  impl->trajectory = simulator.trajectory();
  impl->t0_ns = simulator.t_begin_ns();
  impl->duration_s = simulator.duration_s();
  SimStep step;
  while (simulator.next(step)) {
    if (step.camera) {
      impl->exposures.push_back(
          ExposureTruth{step.camera->cam_id, step.camera->t_ns, step.camera->exposure_ratio});
    }
    impl->measurements.push_back(std::move(step.measurement));
    step.camera.reset();
    step.imu.reset();
  }
  if (!simulator.error().empty()) return Error{scenario_name + ": " + simulator.error()};
  impl->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return std::unique_ptr<SimLivoSequence>(new SimLivoSequence(std::move(impl)));
}

const std::string& SimLivoSequence::name() const { return impl_->name; }
const RigCalib& SimLivoSequence::rig() const { return impl_->rig; }
const std::vector<SensorMeasurement>& SimLivoSequence::measurements() const {
  return impl_->measurements;
}
const std::vector<ExposureTruth>& SimLivoSequence::exposures() const { return impl_->exposures; }
double SimLivoSequence::duration_s() const { return impl_->duration_s; }
double SimLivoSequence::simulation_seconds() const { return impl_->seconds; }

Eigen::Isometry3d SimLivoSequence::truthAt(int64_t t_ns) const {
  const double t_s = static_cast<double>(t_ns - impl_->t0_ns) * 1e-9;
  const PoseDerivatives s = impl_->trajectory->State(t_s);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R_w_b;
  T.translation() = s.p_w;
  return T;
}

}  // namespace omnilivo::integration
