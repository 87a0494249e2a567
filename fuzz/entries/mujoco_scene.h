#pragma once
// Fuzz entry: a MuJoCo XML scene (written to a temporary file) through MujocoWorld::Load, then
// the calls the simulator makes on a loaded world (lights, headlight, mocap pose, forward).

#include <cstdint>
#include <string>

#include "fuzz/entries/fuzz_input.h"
#include "sim/world/mujoco_world.h"

namespace omnilivo::fuzz {

inline int FuzzMujocoScene(const uint8_t* data, size_t size) {
  TempFile file("scene", ".xml", data, size);
  auto world = MujocoWorld::Load(file.path());
  if (!world.ok()) {
    if (world.error().empty()) ContractViolation("scene error without a message");
    return 0;
  }
  MujocoWorld& w = **world;
  for (const std::string& light : w.LightNames()) {
    (void)w.ScaleLight(light, 0.5);
    (void)w.SetLightActive(light, true);
  }
  (void)w.ScaleHeadlight(0.5);
  (void)w.SetMocapPose("rig", Eigen::Isometry3d::Identity());
  w.Forward();
  return 0;
}

}  // namespace omnilivo::fuzz
