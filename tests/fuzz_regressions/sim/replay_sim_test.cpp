// The simulator's fuzz targets (scenario YAML, MuJoCo scenes): seed corpora and fixed crash
// inputs replayed through fuzz/entries (see ../replay_test.cpp).

#include <gtest/gtest.h>

#include "fuzz/entries/mujoco_scene.h"
#include "fuzz/entries/scenario_yaml.h"
#include "tests/fuzz_regressions/replay_util.h"

namespace omnilivo {
namespace {

using fuzz_regressions::replay;

TEST(FuzzReplaySim, ScenarioYaml) {
  EXPECT_GT(replay("scenario_yaml", fuzz::fuzzScenarioYaml), 0u);
}
TEST(FuzzReplaySim, MujocoScene) { EXPECT_GT(replay("mujoco_scene", fuzz::fuzzMujocoScene), 0u); }

}  // namespace
}  // namespace omnilivo
