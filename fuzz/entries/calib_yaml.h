#pragma once
// Fuzz entry: rig calibration YAML text through ParseRigCalib. A rig it accepts must pass
// ValidateRigCalib, and writing it (RigCalibToYaml) must read back to the same text (the
// header's write-then-read promise).

#include <cstdint>
#include <string>

#include "estimator/io/calibration_yaml.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int FuzzCalibYaml(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto rig = ParseRigCalib(text, "fuzz_calib.yaml");
  if (!rig.ok()) {
    if (rig.error().empty()) ContractViolation("calibration error without a message");
    return 0;
  }
  if (!ValidateRigCalib(*rig).ok()) ContractViolation("accepted rig fails ValidateRigCalib");
  const std::string written = RigCalibToYaml(*rig);
  auto again = ParseRigCalib(written, "fuzz_calib_written.yaml");
  if (!again.ok()) ContractViolation("written rig does not read back");
  if (RigCalibToYaml(*again) != written) ContractViolation("rig changed in write-then-read");
  return 0;
}

}  // namespace omnilivo::fuzz
