#include "tests/drawn/drawn_gen.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace omnilivo::drawn {
namespace {

constexpr int kFullSize = 100;  // rc::gen::inRange draws its whole range at size >= 100

template <typename T>
rc::Gen<T> either(bool allowed, rc::Gen<T> gen, T fixed) {
  return allowed ? gen : rc::gen::just(fixed);
}

/// One of the options, shrinking towards the first (rc::gen::element / elementOf do not shrink).
template <typename T>
rc::Gen<T> oneOf(std::vector<T> options) {
  if (options.empty()) throw std::invalid_argument("drawn generator: no option to draw from");
  const int n = static_cast<int>(options.size());
  return rc::gen::map(rc::gen::inRange(0, n), [options = std::move(options)](int i) {
    return options[static_cast<size_t>(i)];
  });
}

rc::Gen<bool> maybe(bool allowed = true) {
  return either(allowed, oneOf<bool>({false, true}), false);
}

rc::Gen<int> indexInto(size_t n, bool allowed = true) {
  return either(allowed, rc::gen::inRange(0, static_cast<int>(n)), 0);
}

/// Indices of kBaseScenarios the params allow, in kBaseScenarios' order.
rc::Gen<int> baseIndex(const std::vector<std::string>& bases) {
  std::vector<int> allowed;
  for (size_t i = 0; i < kBaseScenarios.size(); ++i) {
    if (bases.empty() || std::find(bases.begin(), bases.end(), kBaseScenarios[i]) != bases.end()) {
      allowed.push_back(static_cast<int>(i));
    }
  }
  if (allowed.empty()) throw std::invalid_argument("DrawnParams::bases names no bundled scenario");
  return oneOf(allowed);
}

/// Indices of kLidarPoints with at least min_points (the simple one first, as listed).
rc::Gen<int> lidarPointsIndex(int min_points) {
  std::vector<int> allowed;
  for (size_t i = 0; i < kLidarPoints.size(); ++i) {
    if (kLidarPoints[i] >= min_points) allowed.push_back(static_cast<int>(i));
  }
  return oneOf(allowed);
}

rc::Gen<CameraDraw> genCameraDraw(const DrawnParams& p) {
  return rc::gen::build<CameraDraw>(
      rc::gen::set(&CameraDraw::exposure, oneOf(p.exposures)),
      rc::gen::set(&CameraDraw::change_at_ds, rc::gen::inRange(0, 11)),
      rc::gen::set(&CameraDraw::factor_index, indexInto(kExposureFactors.size())),
      rc::gen::set(&CameraDraw::yaw_deg, rc::gen::inRange(0, 360)),
      rc::gen::set(&CameraDraw::pitch_deg, rc::gen::inRange(0, 21)),
      rc::gen::set(&CameraDraw::pitch_up, maybe()));
}

rc::Gen<DegradationDraw> genDegradation(const DrawnParams& p) {
  if (!p.degrade_one_camera) return rc::gen::just(DegradationDraw{});
  return rc::gen::build<DegradationDraw>(
      rc::gen::set(&DegradationDraw::enabled, rc::gen::just(true)),
      rc::gen::set(&DegradationDraw::camera, rc::gen::inRange(0, 6)),
      rc::gen::set(&DegradationDraw::start_ds, rc::gen::inRange(0, 6)),
      rc::gen::set(&DegradationDraw::sigma_index, indexInto(kDegradationSigmaDn.size())));
}

}  // namespace

rc::Gen<DrawnSpec> genDrawnSpec(const DrawnParams& p) {
  // A degraded camera needs the window (kDegradationEarliestS + up to 0.5 s, then
  // kDegradationDurationS) and as long again after it to recover.
  const int min_duration_ds =
      p.degrade_one_camera ? std::max(p.min_duration_ds, 45) : p.min_duration_ds;
  const int max_duration_ds = std::max(p.max_duration_ds, min_duration_ds);
  rc::Gen<DrawnSpec> gen = rc::gen::build<DrawnSpec>(
      // Shrinking tries the members in this order: what costs and complicates a run most first.
      rc::gen::set(&DrawnSpec::cameras, rc::gen::inRange(p.min_cameras, p.max_cameras + 1)),
      rc::gen::set(&DrawnSpec::duration_ds, rc::gen::inRange(min_duration_ds, max_duration_ds + 1)),
      rc::gen::set(&DrawnSpec::camera,
                   rc::gen::container<std::vector<CameraDraw>>(6, genCameraDraw(p))),
      rc::gen::set(&DrawnSpec::dim_lights, maybe(p.lighting)),
      rc::gen::set(&DrawnSpec::speed_cmps,
                   rc::gen::inRange(p.min_speed_cmps, p.max_speed_cmps + 1)),
      rc::gen::set(&DrawnSpec::turn_rate_dps,
                   rc::gen::inRange(p.min_turn_rate_dps, p.max_turn_rate_dps + 1)),
      rc::gen::set(&DrawnSpec::shake_level, rc::gen::inRange(0, p.max_shake_level + 1)),
      rc::gen::set(&DrawnSpec::imu_noise, indexInto(kImuNoiseScales.size(), p.noise)),
      rc::gen::set(&DrawnSpec::lidar_noise, indexInto(kLidarRangeNoiseM.size(), p.noise)),
      rc::gen::set(&DrawnSpec::image_noise, indexInto(kImageNoiseDn.size(), p.noise)),
      rc::gen::set(&DrawnSpec::image, oneOf(p.images)),
      rc::gen::set(&DrawnSpec::lidar_points, lidarPointsIndex(p.min_lidar_points)),
      rc::gen::set(&DrawnSpec::spacing, oneOf(p.spacings)),
      rc::gen::set(&DrawnSpec::pitch, maybe()),
      rc::gen::set(&DrawnSpec::fov_deg, rc::gen::inRange(std::clamp(p.min_fov_deg, 60, 120), 121)),
      rc::gen::set(&DrawnSpec::base, baseIndex(p.bases)),
      rc::gen::set(&DrawnSpec::turn_duration_ds, rc::gen::inRange(5, 16)),
      rc::gen::set(&DrawnSpec::dim_pct, rc::gen::inRange(25, 81)),
      rc::gen::set(&DrawnSpec::dim_at_ds, rc::gen::inRange(0, 11)),
      rc::gen::set(&DrawnSpec::seed, rc::gen::inRange<uint64_t>(1, 1000000)),
      rc::gen::set(&DrawnSpec::degradation, genDegradation(p)));
  return rc::gen::resize(kFullSize, gen);
}

rc::Gen<DrawnCase> genDrawnCase(const DrawnParams& params) {
  return rc::gen::map(genDrawnSpec(params),
                      [params](const DrawnSpec& spec) { return makeDrawnCase(spec, params); });
}

}  // namespace omnilivo::drawn
