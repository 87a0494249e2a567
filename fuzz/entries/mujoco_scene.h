#pragma once
// Fuzz entry: a MuJoCo XML scene (written to a temporary file) through MujocoWorld::load, then
// the calls the simulator makes on a loaded world (lights, headlight, mocap pose, forward).

#include <cstdint>
#include <string>

#include "fuzz/entries/fuzz_input.h"
#include "sim/world/mujoco_world.h"

namespace omnilivo::fuzz {

inline int fuzzMujocoScene(const uint8_t* data, size_t size) {
  TempFile file("scene", ".xml", data, size);
  auto world = MujocoWorld::load(file.path());
  if (!world.ok()) {
    if (world.error().empty()) contractViolation("scene error without a message");
    return 0;
  }
  MujocoWorld& w = **world;
  for (const std::string& light : w.lightNames()) {
    (void)w.scaleLight(light, 0.5);
    (void)w.setLightActive(light, true);
  }
  (void)w.scaleHeadlight(0.5);
  (void)w.setMocapPose("rig", Eigen::Isometry3d::Identity());
  w.forward();
  return 0;
}

}  // namespace omnilivo::fuzz
