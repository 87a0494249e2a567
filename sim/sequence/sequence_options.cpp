#include "sim/sequence/sequence_options.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

namespace omnilivo {

ScenarioCamera scaleCamera(const ScenarioCamera& camera, double s) {
  ScenarioCamera c = camera;
  c.width = std::max(1, static_cast<int>(std::lround(camera.width * s)));
  c.height = std::max(1, static_cast<int>(std::lround(camera.height * s)));
  c.fx = camera.fx * s;
  c.fy = camera.fy * s;
  c.cx = (camera.cx + 0.5) * s - 0.5;
  c.cy = (camera.cy + 0.5) * s - 0.5;
  return c;
}

Result<Scenario> resolveScenario(const Scenario& scenario, const SequenceOptions& o) {
  Scenario s = scenario;
  if (o.size) s.size = *o.size;
  if (o.seed) s.seed = *o.seed;
  if (o.duration_s) {
    if (!std::isfinite(*o.duration_s) || *o.duration_s <= 0.0) {
      return Error{"sequence options: duration_s must be > 0, got " +
                   std::to_string(*o.duration_s)};
    }
    (s.size == ScenarioSize::kCi ? s.duration_ci_s : s.duration_full_s) = *o.duration_s;
  }
  if (!(o.image_scale > 0.0 && o.image_scale <= 1.0)) {
    return Error{"sequence options: image_scale must be in (0, 1], got " +
                 std::to_string(o.image_scale)};
  }
  if (o.max_image_width < 0 || o.lidar_points_per_scan < 0) {
    return Error{"sequence options: max_image_width and lidar_points_per_scan must be >= 0"};
  }
  for (ScenarioCamera& c : s.rig.cameras) {
    double scale = o.image_scale;
    if (o.max_image_width > 0 && c.width * scale > o.max_image_width) {
      scale = static_cast<double>(o.max_image_width) / c.width;
    }
    if (scale != 1.0) c = scaleCamera(c, scale);
  }
  if (o.lidar_points_per_scan > 0) s.lidar.points_per_scan = o.lidar_points_per_scan;
  if (!s.scene.empty()) {
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(s.scene, ec);
    if (!ec) s.scene = abs.lexically_normal().string();
  }
  return s;
}

RigCalib sequenceRig(const Scenario& resolved, const SequenceOptions& options) {
  RigCalib rig = makeRigCalib(resolved);
  if (!options.cameras) rig.cameras.clear();
  return rig;
}

}  // namespace omnilivo
