#include "tests/drawn/drawn_spec.h"

namespace omnilivo::drawn {

const std::vector<std::string> kBaseScenarios = {
    "turning",      "turning_corridor",    "turning_construction",
    "corridor",     "corridor_cupola",     "corridor_construction",
    "illumination", "illumination_cupola", "illumination_corridor",
    "handheld",     "handheld_cupola",     "handheld_construction"};
const std::vector<std::string> kTrackingBases = {"turning",
                                                 "turning_corridor",
                                                 "corridor",
                                                 "corridor_cupola",
                                                 "handheld",
                                                 "handheld_cupola",
                                                 "illumination_cupola",
                                                 "illumination_corridor"};
const std::vector<double> kExposureFactors = {2.0, 0.5, 1.5, 0.7};
const std::vector<double> kImuNoiseScales = {1.0, 0.5, 2.0, 4.0};
const std::vector<double> kLidarRangeNoiseM = {0.01, 0.005, 0.02, 0.03};
const std::vector<double> kImageNoiseDn = {1.0, 0.5, 2.0, 4.0};
const std::vector<int> kLidarPoints = {5000, 2000, 10000, 20000};
const std::vector<double> kDegradationSigmaDn = {12.0, 16.0};

const char* toString(Spacing spacing) {
  switch (spacing) {
    case Spacing::kRing:
      return "ring";
    case Spacing::kLeftFrontRight:
      return "left/front/right";
    case Spacing::kRandomYaws:
      return "random yaws";
  }
  return "?";
}

const char* toString(ExposureKind kind) {
  switch (kind) {
    case ExposureKind::kConstant:
      return "constant";
    case ExposureKind::kSteps:
      return "steps";
    case ExposureKind::kRamp:
      return "ramp";
    case ExposureKind::kAuto:
      return "auto";
  }
  return "?";
}

const char* toString(ImageSize size) { return size == ImageSize::k160x120 ? "160x120" : "320x240"; }

}  // namespace omnilivo::drawn
