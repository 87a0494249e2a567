#pragma once
// Fuzz entry: rig calibration YAML text through parseRigCalib. A rig it accepts must pass
// validateRigCalib, and writing it (rigCalibToYaml) must read back to the same text (the
// header's write-then-read promise).

#include <cstdint>
#include <string>

#include "estimator/io/calibration_yaml.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline int fuzzCalibYaml(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto rig = parseRigCalib(text, "fuzz_calib.yaml");
  if (!rig.ok()) {
    if (rig.error().empty()) contractViolation("calibration error without a message");
    return 0;
  }
  if (!validateRigCalib(*rig).ok()) contractViolation("accepted rig fails ValidateRigCalib");
  const std::string written = rigCalibToYaml(*rig);
  auto again = parseRigCalib(written, "fuzz_calib_written.yaml");
  if (!again.ok()) contractViolation("written rig does not read back");
  if (rigCalibToYaml(*again) != written) contractViolation("rig changed in write-then-read");
  return 0;
}

}  // namespace omnilivo::fuzz
