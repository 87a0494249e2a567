#pragma once
// What a drawn scenario is made of, as small integers and enums (what RapidCheck draws and
// shrinks), and the restrictions a property may put on the draw. drawn_case.h turns a spec into a
// Scenario over one of the bundled scenario files; drawn_gen.h draws specs.
//
// Every field's first value (0, false, the first enumerator) is the simple choice the shrinking
// moves towards: one camera, ring spacing, 160x120, constant exposure, no lighting change, the
// default noise, slow, no turns, no shake, the shortest duration.

#include <cstdint>
#include <string>
#include <vector>

namespace omnilivo::drawn {

/// How the cameras' optical axes are spread in yaw.
enum class Spacing {
  kRing,            // yaw 360 i / n
  kLeftFrontRight,  // the paper's rig: +90, 0, -90 (three cameras; a ring otherwise)
  kRandomYaws,      // each camera its own drawn yaw
};

/// A camera's exposure time over the run (after the standing start).
enum class ExposureKind {
  kConstant,
  kSteps,  // a step to factor x the base exposure at change_at, and back 1.5 s later
  kRamp,   // linear from the base to factor x it between change_at and change_at + 1.5 s
  kAuto,   // the renderer's auto-exposure
};

enum class ImageSize { k160x120, k320x240 };

/// One camera's draw (a spec always holds six; the first `cameras` are used).
struct CameraDraw {
  ExposureKind exposure = ExposureKind::kConstant;
  int change_at_ds = 0;  // tenths of a second after the standing start
  int factor_index = 0;  // exposure factor: kExposureFactors[factor_index]
  int yaw_deg = 0;       // kRandomYaws only, [-180, 180)
  int pitch_deg = 0;     // with DrawnSpec::pitch, [0, 20] up or down by pitch_up
  bool pitch_up = false;
};

/// One camera degraded in a window by extra image noise (a camera_noise fault).
struct DegradationDraw {
  bool enabled = false;
  int camera = 0;    // taken modulo the number of cameras
  int start_ds = 0;  // tenths of a second after kDegradationEarliestS
  int sigma_index = 0;
};

struct DrawnSpec {
  int base = 0;  // kBaseScenarios[base]: a base DrawnParams::bases allows
  int cameras = 1;
  Spacing spacing = Spacing::kRing;
  int fov_deg = 60;  // horizontal field of view, 60..120
  ImageSize image = ImageSize::k160x120;
  bool pitch = false;
  std::vector<CameraDraw> camera;  // six entries
  int speed_cmps = 1;              // walking speed, cm/s (the walk generator needs > 0)
  int turn_rate_dps = 0;           // peak yaw rate of the look-around turns, 0: none
  int turn_duration_ds = 5;        // tenths of a second per turn
  int shake_level = 0;             // 0 none, 1 light, 2 hand-held, 3 strong
  bool dim_lights = false;
  int dim_pct = 30;      // the lights dim to this percentage
  int dim_at_ds = 0;     // tenths of a second after the standing start
  int imu_noise = 0;     // index into kImuNoiseScales (0: the scenario's densities)
  int lidar_noise = 0;   // index into kLidarRangeNoiseM
  int image_noise = 0;   // index into kImageNoiseDn
  int lidar_points = 0;  // index into kLidarPoints
  int duration_ds = 20;  // after the standing start, tenths of a second (2-5 s)
  uint64_t seed = 1;
  DegradationDraw degradation;
};

/// Restrictions a property puts on the draw (the defaults allow everything the harness offers).
struct DrawnParams {
  std::vector<std::string> bases;  // names from kBaseScenarios; empty: all of them
  int min_cameras = 1, max_cameras = 6;
  std::vector<Spacing> spacings = {Spacing::kRing, Spacing::kLeftFrontRight, Spacing::kRandomYaws};
  int min_fov_deg = 60;  // the horizontal field of view is drawn in [min_fov_deg, 120]
  std::vector<ImageSize> images = {ImageSize::k160x120, ImageSize::k320x240};
  std::vector<ExposureKind> exposures = {ExposureKind::kConstant, ExposureKind::kSteps,
                                         ExposureKind::kRamp, ExposureKind::kAuto};
  bool lighting = true;  // may dim the scene's lights
  int min_speed_cmps = 1, max_speed_cmps = 200;
  int min_turn_rate_dps = 0, max_turn_rate_dps = 180;
  int min_duration_ds = 20, max_duration_ds = 50;
  int max_shake_level = 3;
  bool noise = true;         // may draw noise levels other than the defaults
  int min_lidar_points = 0;  // draw only kLidarPoints entries of at least this many
  bool degrade_one_camera = false;
  // The estimator preset, relative to the source tree, and whether vision is on.
  std::string preset = "estimator/config/livo_sim.yaml";
  bool vision = true;
};

/// Bundled scenario files the draw starts from (scenes/scenarios/<name>.yaml), simplest first.
extern const std::vector<std::string> kBaseScenarios;
/// The bases where a 320x240 camera tracks tens of points per frame (the construction site's open
/// yard gives 2-8, too few for a photometric error every frame).
extern const std::vector<std::string> kTrackingBases;
extern const std::vector<double> kExposureFactors;     // of the base exposure time
extern const std::vector<double> kImuNoiseScales;      // of the scenario's noise densities
extern const std::vector<double> kLidarRangeNoiseM;    // 1-sigma range noise
extern const std::vector<double> kImageNoiseDn;        // 1-sigma read noise, 8-bit numbers
extern const std::vector<int> kLidarPoints;            // points per scan
extern const std::vector<double> kDegradationSigmaDn;  // read noise in the window, 8-bit numbers
constexpr double kDegradationEarliestS = 1.0;          // after the standing start
constexpr double kDegradationDurationS = 1.5;

const char* toString(Spacing spacing);
const char* toString(ExposureKind kind);
const char* toString(ImageSize size);

}  // namespace omnilivo::drawn
