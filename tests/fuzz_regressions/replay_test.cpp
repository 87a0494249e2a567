// The fuzz targets' seed corpora and fixed crash inputs, replayed through the same entry points
// (fuzz/entries/*.h) in an ordinary build, so a fixed crash stays fixed. The simulator's
// targets (scenario YAML, MuJoCo scenes) are replayed by tests/fuzz_regressions/sim.

#include <gtest/gtest.h>

#include "fuzz/entries/bag.h"
#include "fuzz/entries/calib_yaml.h"
#include "fuzz/entries/config_yaml.h"
#include "fuzz/entries/csv.h"
#include "fuzz/entries/decoders.h"
#include "fuzz/entries/estimator.h"
#include "fuzz/entries/tum.h"
#include "tests/fuzz_regressions/replay_util.h"

namespace omnilivo {
namespace {

using fuzz_regressions::Replay;

TEST(FuzzReplay, Bag) { EXPECT_GT(Replay("bag", fuzz::FuzzBag), 0u); }
TEST(FuzzReplay, Decoders) { EXPECT_GT(Replay("decoders", fuzz::FuzzDecoders), 0u); }
TEST(FuzzReplay, CalibYaml) { EXPECT_GT(Replay("calib_yaml", fuzz::FuzzCalibYaml), 0u); }
TEST(FuzzReplay, ConfigYaml) { EXPECT_GT(Replay("config_yaml", fuzz::FuzzConfigYaml), 0u); }
TEST(FuzzReplay, Tum) { EXPECT_GT(Replay("tum", fuzz::FuzzTum), 0u); }
TEST(FuzzReplay, Csv) { EXPECT_GT(Replay("csv", fuzz::FuzzCsv), 0u); }
TEST(FuzzReplay, Estimator) { EXPECT_GT(Replay("estimator", fuzz::FuzzEstimator), 0u); }

// The empty input and a few degenerate ones reach every entry point too.
TEST(FuzzReplay, DegenerateInputs) {
  const std::vector<std::vector<uint8_t>> inputs = {
      {}, {0}, {0xff}, std::vector<uint8_t>(64, 0), std::vector<uint8_t>(64, 0xff)};
  for (const auto& in : inputs) {
    fuzz::FuzzBag(in.data(), in.size());
    fuzz::FuzzDecoders(in.data(), in.size());
    fuzz::FuzzCalibYaml(in.data(), in.size());
    fuzz::FuzzConfigYaml(in.data(), in.size());
    fuzz::FuzzTum(in.data(), in.size());
    fuzz::FuzzCsv(in.data(), in.size());
    fuzz::FuzzEstimator(in.data(), in.size());
  }
}

}  // namespace
}  // namespace omnilivo
