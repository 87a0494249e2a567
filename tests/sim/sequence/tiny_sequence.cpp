#include "tests/sim/sequence/tiny_sequence.h"

#include "sim/sequence/sequence_writer.h"
#include "tests/sim/sequence/sequence_test_support.h"

namespace omnilivo::sequence_test {

TinySequenceInfo writeTinySequence(const std::string& name, double duration_s,
                                   const std::string& dir) {
  TinySequenceInfo info;
  const Scenario scenario = loadScenario(name);
  const SequenceOptions options = tinyOptions(duration_s, /*cameras=*/false);
  auto summary = writeSequence(scenario, options, SequenceWriterOptions{}, dir);
  if (!summary.ok()) {
    info.error = summary.error();
    return info;
  }
  info.imu_samples = summary->imu_samples;
  info.t0_ns = options.t0_ns;
  info.imu_rate_hz = scenario.imu.rate_hz;
  return info;
}

std::shared_ptr<TinySource> makeTinySource(const std::string& name, double duration_s) {
  auto out = std::make_shared<TinySource>();
  auto sim = SequenceSimulator::create(loadScenario(name), tinyOptions(duration_s, false));
  if (!sim.ok()) {
    out->error = sim.error();
    return out;
  }
  std::shared_ptr<SequenceSimulator> shared = std::move(sim).value();
  out->rig = shared->rig();
  out->p_w_begin = shared->trajectory().State(0.0).p_w;
  out->p_w_end = shared->trajectory().State(duration_s).p_w;
  out->simulator = shared;
  TinySource* self = out.get();
  SequenceSimulator* stream = shared.get();
  out->source = [self, stream](SensorMeasurement& m) {
    if (!stream->next(m)) return false;
    if (const auto* scan = std::get_if<LidarScan>(&m)) {
      self->points += static_cast<int64_t>(scan->points.size());
    }
    return true;
  };
  return out;
}

}  // namespace omnilivo::sequence_test
