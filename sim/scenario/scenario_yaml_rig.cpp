// Scenario YAML: the camera rig (layout presets, defaults, per-camera overrides) and the LiDAR.
#include <array>
#include <cmath>
#include <optional>

#include "sim/scenario/scenario_yaml_reader.h"

namespace omnilivo::scenario_yaml {
namespace {

/// Per-camera settings as written (defaults block or one override), merged before use.
struct CameraSpec {
  std::optional<std::string> name;
  std::optional<int> width, height;
  std::optional<double> fov_deg, fx, fy, cx, cy;
  std::optional<double> exposure_us, ae_target, yaw_deg, pitch_deg;
  std::optional<Schedule> exposure_schedule;
  std::optional<std::array<double, 3>> vignetting_beta;
  std::optional<bool> auto_exposure;
  std::optional<Eigen::Isometry3d> T_b_c;
};

CameraSpec readCameraSpec(const Reader& r, const YAML::Node& n, const std::string& path) {
  if (n.IsNull()) return {};
  r.checkKeys(n, path,
              {"name", "width", "height", "fov_deg", "fx", "fy", "cx", "cy", "exposure_us",
               "exposure_us_schedule", "vignetting_beta", "auto_exposure", "auto_exposure_target",
               "yaw_deg", "pitch_deg", "T_b_c"});
  CameraSpec c;
  auto opt = [&](const char* key, double lo, double hi) -> std::optional<double> {
    if (!n[key]) return std::nullopt;
    return r.number(n[key], join(path, key), lo, hi);
  };
  if (n["name"]) c.name = r.readString(n, path, "name");
  if (n["width"]) c.width = r.readInt(n, path, "width", 0, 8, 8192);
  if (n["height"]) c.height = r.readInt(n, path, "height", 0, 8, 8192);
  c.fov_deg = opt("fov_deg", 1.0, 179.0);
  c.fx = opt("fx", 1e-3, 1e6);
  c.fy = opt("fy", 1e-3, 1e6);
  c.cx = opt("cx", -1e5, 1e5);
  c.cy = opt("cy", -1e5, 1e5);
  if (c.fov_deg && c.fx) r.fail(join(path, "fx"), "give fov_deg or fx, not both", n["fx"]);
  c.exposure_us = opt("exposure_us", 1.0, 1e7);
  c.ae_target = opt("auto_exposure_target", 0.01, 0.99);
  c.yaw_deg = opt("yaw_deg", -360.0, 360.0);
  c.pitch_deg = opt("pitch_deg", -89.0, 89.0);
  if (n["exposure_us_schedule"]) {
    c.exposure_schedule =
        readSchedule(r, n["exposure_us_schedule"], join(path, "exposure_us_schedule"), true, 1.0,
                     {"keys", "period_s", "step"});
  }
  if (n["vignetting_beta"]) {
    const std::vector<double> b =
        r.numbers(n["vignetting_beta"], join(path, "vignetting_beta"), 3, -10.0, 10.0);
    c.vignetting_beta = std::array<double, 3>{b[0], b[1], b[2]};
  }
  if (n["auto_exposure"]) c.auto_exposure = r.readBool(n, path, "auto_exposure", false);
  if (n["T_b_c"]) c.T_b_c = readPose(r, n["T_b_c"], join(path, "T_b_c"));
  if (c.T_b_c && (c.yaw_deg || c.pitch_deg)) {
    r.fail(join(path, "T_b_c"), "give T_b_c or yaw_deg/pitch_deg, not both", n["T_b_c"]);
  }
  return c;
}

/// Override o on top of defaults d. An explicit fov/fx in o replaces both of d's.
CameraSpec merge(const CameraSpec& d, const CameraSpec& o) {
  CameraSpec m = d;
  auto take = [](auto& dst, const auto& src) {
    if (src) dst = src;
  };
  take(m.name, o.name);
  take(m.width, o.width);
  take(m.height, o.height);
  if (o.fov_deg || o.fx) {
    m.fov_deg = o.fov_deg;
    m.fx = o.fx;
  }
  take(m.fy, o.fy);
  take(m.cx, o.cx);
  take(m.cy, o.cy);
  take(m.exposure_us, o.exposure_us);
  take(m.ae_target, o.ae_target);
  take(m.exposure_schedule, o.exposure_schedule);
  take(m.vignetting_beta, o.vignetting_beta);
  take(m.auto_exposure, o.auto_exposure);
  if (o.T_b_c || o.yaw_deg || o.pitch_deg) {
    m.T_b_c = o.T_b_c;
    m.yaw_deg = o.yaw_deg;
    m.pitch_deg = o.pitch_deg;
  }
  return m;
}

/// Applies a merged spec to a preset camera (name and mount may already be set).
void applySpec(const CameraSpec& s, double radius_m, double height_m, ScenarioCamera* c) {
  if (s.name) c->name = *s.name;
  c->width = s.width.value_or(640);
  c->height = s.height.value_or(480);
  const double fx =
      s.fx ? *s.fx : (0.5 * c->width) / std::tan(0.5 * s.fov_deg.value_or(90.0) * kPi / 180.0);
  c->fx = fx;
  c->fy = s.fy.value_or(fx);
  c->cx = s.cx.value_or(0.5 * c->width);
  c->cy = s.cy.value_or(0.5 * c->height);
  if (s.exposure_us) c->exposure_us = *s.exposure_us;
  if (s.ae_target) c->auto_exposure_target = *s.ae_target;
  if (s.exposure_schedule) c->exposure_us_schedule = *s.exposure_schedule;
  if (s.vignetting_beta) c->vignetting_beta = *s.vignetting_beta;
  if (s.auto_exposure) c->auto_exposure = *s.auto_exposure;
  if (s.T_b_c) {
    c->T_b_c = *s.T_b_c;
  } else if (s.yaw_deg || s.pitch_deg) {
    c->T_b_c = cameraMount(s.yaw_deg.value_or(0.0), s.pitch_deg.value_or(0.0), radius_m, height_m);
  }
}

}  // namespace

ScenarioRig readRig(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(
      n, path,
      {"layout", "count", "rate_hz", "mount_radius_m", "mount_height_m", "camera", "cameras"});
  ScenarioRig rig;
  rig.layout = r.readString(n, path, "layout", std::string("three_lrf"));
  rig.camera_rate_hz = r.readDouble(n, path, "rate_hz", rig.camera_rate_hz, 0.1, 1000.0);
  const double radius = r.readDouble(n, path, "mount_radius_m", 0.06, 0.0, 2.0);
  const double height = r.readDouble(n, path, "mount_height_m", 0.05, -2.0, 2.0);
  const CameraSpec defaults =
      n["camera"] ? readCameraSpec(r, n["camera"], join(path, "camera")) : CameraSpec{};
  if (defaults.name) r.fail(join(path, "camera.name"), "names belong to rig.cameras entries");
  std::vector<CameraSpec> overrides;
  const YAML::Node list = n["cameras"];
  const std::string lpath = join(path, "cameras");
  if (list.IsDefined()) {
    if (!list.IsSequence()) r.fail(lpath, "expected a list of camera entries", list);
    for (size_t i = 0; i < list.size(); ++i) {
      overrides.push_back(readCameraSpec(r, list[i], index(lpath, i)));
    }
  }
  if (rig.layout == "custom") {
    if (overrides.empty() || overrides.size() > 6) {
      r.fail(lpath, "layout 'custom' needs 1..6 camera entries", list);
    }
    for (size_t i = 0; i < overrides.size(); ++i) {
      if (!overrides[i].T_b_c && !overrides[i].yaw_deg) {
        r.fail(index(lpath, i), "layout 'custom' needs yaw_deg or T_b_c for every camera", list[i]);
      }
      ScenarioCamera c;
      c.name = "cam_" + std::to_string(i);
      applySpec(merge(defaults, overrides[i]), radius, height, &c);
      rig.cameras.push_back(c);
    }
  } else {
    const int count = r.readInt(n, path, "count", 0, 1, 6);
    if (n["count"] && rig.layout != "ring") {
      r.fail(join(path, "count"), "only layout 'ring' takes a count", n["count"]);
    }
    Result<std::vector<ScenarioCamera>> preset =
        makeCameraLayout(rig.layout, count, ScenarioCamera{}, radius, height);
    if (!preset.ok()) r.fail(join(path, "layout"), preset.error(), n["layout"]);
    rig.cameras = std::move(preset).value();
    if (overrides.size() > rig.cameras.size()) {
      r.fail(lpath,
             "layout '" + rig.layout + "' has " + std::to_string(rig.cameras.size()) +
                 " cameras but " + std::to_string(overrides.size()) + " entries are given",
             list);
    }
    for (size_t i = 0; i < rig.cameras.size(); ++i) {
      applySpec(merge(defaults, i < overrides.size() ? overrides[i] : CameraSpec{}), radius, height,
                &rig.cameras[i]);
    }
  }
  return rig;
}

ScenarioLidar readLidar(const Reader& r, const YAML::Node& n, const std::string& path) {
  r.checkKeys(n, path,
              {"pattern", "rings", "rate_hz", "points_per_scan", "min_range_m", "max_range_m",
               "elevation_deg", "range_noise_m", "T_b_l"});
  ScenarioLidar l;
  const std::string pattern = r.readString(n, path, "pattern", std::string("mid360"));
  if (pattern == "mid360") {
    l.pattern = LidarPattern::kMid360;
  } else if (pattern == "spinning") {
    l.pattern = LidarPattern::kSpinning;
    l.min_elevation_deg = -15.0;
    l.max_elevation_deg = 15.0;
    l.rings = 16;
  } else {
    r.fail(join(path, "pattern"), "expected mid360 or spinning", n["pattern"]);
  }
  l.rings = r.readInt(n, path, "rings", l.rings, 1, 256);
  l.rate_hz = r.readDouble(n, path, "rate_hz", l.rate_hz, 0.1, 100.0);
  l.points_per_scan = r.readInt(n, path, "points_per_scan", l.points_per_scan, 1, 10000000);
  l.min_range_m = r.readDouble(n, path, "min_range_m", l.min_range_m, 0.0, 1000.0);
  l.max_range_m = r.readDouble(n, path, "max_range_m", l.max_range_m, 0.0, 1000.0);
  if (l.max_range_m <= l.min_range_m) {
    r.fail(join(path, "max_range_m"), "must exceed min_range_m", n["max_range_m"]);
  }
  if (n["elevation_deg"]) {
    const std::vector<double> e =
        r.numbers(n["elevation_deg"], join(path, "elevation_deg"), 2, -90.0, 90.0);
    if (e[1] <= e[0]) {
      r.fail(join(path, "elevation_deg"), "needs [min, max] with min < max", n["elevation_deg"]);
    }
    l.min_elevation_deg = e[0];
    l.max_elevation_deg = e[1];
  }
  l.range_noise_m = r.readDouble(n, path, "range_noise_m", l.range_noise_m, 0.0, 1.0);
  if (n["T_b_l"]) l.T_b_l = readPose(r, n["T_b_l"], join(path, "T_b_l"));
  return l;
}

}  // namespace omnilivo::scenario_yaml
