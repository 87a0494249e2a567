// libFuzzer target mujoco_scene_fuzzer: the entry point and its contract are in
// fuzz/entries/mujoco_scene.h.
#include <cstddef>
#include <cstdint>

#include "fuzz/entries/mujoco_scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return omnilivo::fuzz::fuzzMujocoScene(data, size);
}
