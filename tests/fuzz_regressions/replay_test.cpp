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

using fuzz_regressions::replay;

TEST(FuzzReplay, Bag) { EXPECT_GT(replay("bag", fuzz::fuzzBag), 0u); }
TEST(FuzzReplay, Decoders) { EXPECT_GT(replay("decoders", fuzz::fuzzDecoders), 0u); }
TEST(FuzzReplay, CalibYaml) { EXPECT_GT(replay("calib_yaml", fuzz::fuzzCalibYaml), 0u); }
TEST(FuzzReplay, ConfigYaml) { EXPECT_GT(replay("config_yaml", fuzz::fuzzConfigYaml), 0u); }
TEST(FuzzReplay, Tum) { EXPECT_GT(replay("tum", fuzz::fuzzTum), 0u); }
TEST(FuzzReplay, Csv) { EXPECT_GT(replay("csv", fuzz::fuzzCsv), 0u); }
TEST(FuzzReplay, Estimator) { EXPECT_GT(replay("estimator", fuzz::fuzzEstimator), 0u); }

// The empty input and a few degenerate ones reach every entry point too.
TEST(FuzzReplay, DegenerateInputs) {
  const std::vector<std::vector<uint8_t>> inputs = {
      {}, {0}, {0xff}, std::vector<uint8_t>(64, 0), std::vector<uint8_t>(64, 0xff)};
  for (const auto& in : inputs) {
    fuzz::fuzzBag(in.data(), in.size());
    fuzz::fuzzDecoders(in.data(), in.size());
    fuzz::fuzzCalibYaml(in.data(), in.size());
    fuzz::fuzzConfigYaml(in.data(), in.size());
    fuzz::fuzzTum(in.data(), in.size());
    fuzz::fuzzCsv(in.data(), in.size());
    fuzz::fuzzEstimator(in.data(), in.size());
  }
}

}  // namespace
}  // namespace omnilivo
