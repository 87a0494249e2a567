#include "estimator/io/estimator_config_yaml.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/io/yaml_helpers.h"
#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {
namespace {

using yaml_io::YamlErrors;
using yaml_io::YamlMap;

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Allowed values of a number: [lo, hi] with either end open.
struct Range {
  double lo = -kInf, hi = kInf;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string text() const {
    auto num = [](double v) {
      return std::isinf(v) ? (v > 0 ? "inf" : "-inf") : yaml_io::formatDouble(v);
    };
    return std::string(lo_open ? "(" : "[") + num(lo) + ", " + num(hi) + (hi_open ? ")" : "]");
  }
};
const Range kPositive{0.0, kInf, true, false};
const Range kNonNegative{0.0, kInf, false, false};
const Range kAny{};

/// One optional mapping of the preset; every read keeps the default when the key is absent.
class Section {
 public:
  Section(YamlMap* parent, const std::string& key, YamlErrors* errors)
      : map_(nodeOrEmpty(parent, key), parent->path(key), errors, parent->mark(key)),
        errors_(errors) {}
  /// A nested section.
  Section(Section* parent, const std::string& key, YamlErrors* errors)
      : Section(&parent->map_, key, errors) {}

  /// A section left out, or given with no value ("lidar:"), is an empty mapping.
  static YAML::Node nodeOrEmpty(YamlMap* parent, const std::string& key) {
    const YAML::Node n = parent->child(key);
    if (!n.IsDefined() || n.IsNull()) return YAML::Node(YAML::NodeType::Map);
    return n;
  }

  // Every key of the section has been read once the reader goes out of scope.
  ~Section() { map_.rejectUnknownKeys(); }

  void readDouble(const std::string& key, double* v, const Range& range) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const double d = map_.readDouble(key);
    if (errors_->failed()) return;
    if (!range.contains(d)) return map_.fail(key, "must be in " + range.text());
    *v = d;
  }
  void readInt(const std::string& key, int* v, const Range& range) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const int i = map_.readInt(key);
    if (errors_->failed()) return;
    if (!range.contains(i)) return map_.fail(key, "must be an integer in " + range.text());
    *v = i;
  }
  /// A duration given in milliseconds (or seconds with scale 1e9), stored in nanoseconds.
  void durationNs(const std::string& key, int64_t* v, const Range& range, double ns_per_unit) {
    double d = static_cast<double>(*v) / ns_per_unit;
    const bool has = map_.has(key);
    readDouble(key, &d, range);
    if (!has || errors_->failed()) return;
    if (std::abs(d * ns_per_unit) > 9e18) return map_.fail(key, "is too large");
    *v = static_cast<int64_t>(std::llround(d * ns_per_unit));
  }
  void readBool(const std::string& key, bool* v) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const YAML::Node n = map_.child(key);
    const std::string text = n.IsScalar() ? n.Scalar() : "";
    if (text == "true" || text == "True" || text == "TRUE") {
      *v = true;
    } else if (text == "false" || text == "False" || text == "FALSE") {
      *v = false;
    } else {
      map_.fail(key, "expected true or false");
    }
  }
  /// One of `names` (matched to `values` by position).
  template <typename E>
  void readEnum(const std::string& key, E* v, const std::vector<std::pair<const char*, E>>& names) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const std::string s = map_.readString(key);
    if (errors_->failed()) return;
    std::string allowed;
    for (const auto& [name, value] : names) {
      if (s == name) {
        *v = value;
        return;
      }
      allowed += (allowed.empty() ? "" : " | ") + std::string(name);
    }
    map_.fail(key, "expected one of " + allowed);
  }
  /// A list of camera indices (integers) and/or names (strings), e.g. [0, 2] or [cam_front].
  void cameraList(const std::string& key, std::vector<int>* ids, std::vector<std::string>* names) {
    if (!map_.has(key)) {
      map_.child(key);
      return;
    }
    const YAML::Node n = map_.child(key);
    if (!n.IsSequence()) return map_.fail(key, "expected a list of camera indices or names");
    std::vector<int> out_ids;
    std::vector<std::string> out_names;
    for (const YAML::Node& item : n) {
      const std::string text = item.IsScalar() ? item.Scalar() : "";
      if (text.empty()) return map_.fail(key, "expected camera indices or names");
      char* end = nullptr;
      const long v = std::strtol(text.c_str(), &end, 10);
      if (end != nullptr && *end == '\0') {
        if (v < 0 || v > 64) return map_.fail(key, "camera index out of range", text);
        out_ids.push_back(static_cast<int>(v));
      } else {
        out_names.push_back(text);
      }
    }
    if (out_ids.empty() && out_names.empty()) {
      return map_.fail(key, "must name at least one camera");
    }
    *ids = out_ids;
    *names = out_names;
  }
  /// Reports a cross-field problem at `key`.
  void fail(const std::string& key, const std::string& problem) { map_.fail(key, problem); }
  bool has(const std::string& key) const { return map_.has(key); }

 private:
  YamlMap map_;
  YamlErrors* errors_;
};

constexpr double kMs = 1e6;  // ns per millisecond
constexpr double kS = 1e9;   // ns per second

void readPackets(YamlMap* top, YamlErrors* errors, PacketBuilderConfig* c) {
  Section s(top, "packets", errors);
  s.readEnum<TriggerSource>("trigger_source", &c->trigger_source,
                            {{"auto", TriggerSource::kAuto},
                             {"cameras", TriggerSource::kCameras},
                             {"lidar_scan_end", TriggerSource::kLidarScanEnd}});
  s.durationNs("sync_tolerance_ms", &c->sync_tolerance_ns, kNonNegative, kMs);
  s.readInt("min_images_per_trigger", &c->min_images_per_trigger, kNonNegative);
  s.durationNs("max_point_to_trigger_ms", &c->max_point_to_trigger_ns, kPositive, kMs);
  s.durationNs("imu_boundary_reach_ms", &c->imu_boundary_reach_ns, kNonNegative, kMs);
  s.durationNs("imu_gap_threshold_ms", &c->imu_gap_threshold_ns, kPositive, kMs);
  s.durationNs("max_stream_lag_ms", &c->max_stream_lag_ns, kAny, kMs);
}

void readImuInit(YamlMap* top, YamlErrors* errors, ImuInitConfig* c) {
  Section s(top, "imu_init", errors);
  s.readDouble("window_s", &c->window_s, kPositive);
  s.readInt("min_samples", &c->min_samples, Range{2, kInf});
  s.readDouble("max_accel_norm_std", &c->max_accel_norm_std, kPositive);
  s.readDouble("max_gyro_norm_std", &c->max_gyro_norm_std, kPositive);
  s.readDouble("max_gyro_mean", &c->max_gyro_mean, kPositive);
  s.readDouble("nominal_gravity", &c->nominal_gravity, Range{1.0, 20.0});
  s.readDouble("max_gravity_deviation", &c->max_gravity_deviation, kPositive);
  s.readEnum<ImuInitFallback>("fallback", &c->fallback,
                              {{"fail", ImuInitFallback::kFail},
                               {"assume_level", ImuInitFallback::kAssumeLevel},
                               {"wait_for_static", ImuInitFallback::kWaitForStatic}});
  s.readDouble("wait_timeout_s", &c->wait_timeout_s, kPositive);
  s.readBool("assume_level_after_timeout", &c->assume_level_after_timeout);
  Section p(&s, "prior", errors);
  ImuInitPrior& q = c->prior;
  p.readEnum<TiltGauge>(
      "tilt_gauge", &q.tilt_gauge,
      {{"initial_frame", TiltGauge::kInitialFrame}, {"gravity", TiltGauge::kGravity}});
  p.readDouble("roll_pitch_std_rad", &q.roll_pitch_std_rad, kPositive);
  p.readDouble("yaw_std_rad", &q.yaw_std_rad, kPositive);
  p.readDouble("pos_std_m", &q.pos_std_m, kPositive);
  p.readDouble("vel_std_m_s", &q.vel_std_m_s, kPositive);
  p.readDouble("gyro_bias_std", &q.gyro_bias_std, kPositive);
  p.readDouble("accel_bias_std", &q.accel_bias_std, kPositive);
  p.readDouble("gravity_std", &q.gravity_std, kPositive);
  p.readDouble("tau_std", &q.tau_std, kPositive);
  p.readDouble("fallback_roll_pitch_std_rad", &q.fallback_roll_pitch_std_rad, kPositive);
}

void readPropagation(YamlMap* top, YamlErrors* errors, PropagationConfig* c) {
  Section s(top, "propagation", errors);
  s.durationNs("max_step_ms", &c->max_step_ns, kPositive, kMs);
  s.durationNs("gap_threshold_ms", &c->gap_threshold_ns, kPositive, kMs);
  s.readDouble("tau_random_walk", &c->noise.tau_random_walk, kNonNegative);
  s.readBool("tau_random_walk_relative", &c->noise.tau_random_walk_relative);
}

void readUndistort(YamlMap* top, YamlErrors* errors, UndistortConfig* c) {
  Section s(top, "undistort", errors);
  s.durationNs("max_extrapolation_ms", &c->max_extrapolation_ns, kNonNegative, kMs);
}

void readPreprocess(YamlMap* top, YamlErrors* errors, ScanPreprocessConfig* c) {
  Section s(top, "preprocess", errors);
  s.readDouble("downsample_voxel_m", &c->downsample_voxel_m, Range{0.0, 100.0});
  s.readInt("max_points", &c->max_points, kNonNegative);
  s.readInt("point_stride", &c->point_stride, Range{1, 1000});
  s.readDouble("min_range_m", &c->min_range_m, kNonNegative);
  s.readDouble("max_range_m", &c->max_range_m, kPositive);
  if (!errors->failed() && !(c->min_range_m < c->max_range_m)) {
    s.fail(s.has("max_range_m") ? "max_range_m" : "min_range_m",
           "min_range_m must be below max_range_m");
  }
}

void readLidar(YamlMap* top, YamlErrors* errors, LidarUpdateConfig* c) {
  Section s(top, "lidar", errors);
  s.readDouble("sigma_range_m", &c->noise.sigma_range_m, kPositive);
  double bearing_deg = c->noise.sigma_bearing_rad / kDegToRad;
  const bool has_bearing = s.has("sigma_bearing_deg");
  s.readDouble("sigma_bearing_deg", &bearing_deg, Range{0.0, 90.0, true, false});
  if (has_bearing) c->noise.sigma_bearing_rad = bearing_deg * kDegToRad;
  s.readInt("max_iterations", &c->esikf.max_iterations, Range{1, 100});
  s.readDouble("rot_threshold_deg", &c->esikf.rot_threshold_deg, kPositive);
  s.readDouble("pos_threshold_mm", &c->esikf.pos_threshold_mm, kPositive);
  s.readBool("gate_with_pose_covariance", &c->gate_with_pose_covariance);
  s.readInt("min_residuals", &c->min_residuals, Range{1, kInf});
  s.readDouble("reassociate_rot_deg", &c->reassociate_rot_deg, Range{0.0, 180.0});
  s.readDouble("reassociate_pos_m", &c->reassociate_pos_m, Range{0.0, kInf});
}

void readMap(YamlMap* top, YamlErrors* errors, VoxelMapConfig* c) {
  Section s(top, "map", errors);
  s.readDouble("voxel_size_m", &c->voxel_size_m, kPositive);
  s.readInt("max_levels", &c->max_levels, Range{1, 8});
  s.readInt("min_points_to_fit", &c->min_points_to_fit, Range{3, kInf});
  s.readDouble("planarity_threshold", &c->planarity_threshold, kPositive);
  s.readInt("max_points_per_node", &c->max_points_per_node, Range{3, kInf});
  s.readInt("refit_every", &c->refit_every, Range{1, kInf});
  s.readDouble("prune_radius_m", &c->prune_radius_m, kPositive);
  s.readDouble("sigma_gate", &c->sigma_gate, kPositive);
  s.readDouble("plane_radius_factor", &c->plane_radius_factor, kPositive);
  s.readBool("model_map_error", &c->model_map_error);
  s.readBool("map_error_plane_fit", &c->map_error_plane_fit);
  s.readDouble("map_error_max_fraction", &c->map_error_max_fraction, Range{0.0, 1.0, false, true});
  s.readDouble("map_error_correlation", &c->map_error_correlation, Range{0.0, 1.0});
  s.readBool("map_error_whole_state", &c->map_error_whole_state);
  s.readBool("map_error_epochs", &c->map_error_epochs);
  s.readDouble("map_error_epoch_s", &c->map_error_epoch_s, kPositive);
  s.readInt("map_error_max_epochs", &c->map_error_max_epochs, Range{1, 1000});
  if (!errors->failed() && c->map_error_epochs && c->map_error_whole_state) {
    s.fail("map_error_epochs", "map_error_epochs and map_error_whole_state exclude each other");
  }
  if (!errors->failed() && c->max_points_per_node < c->min_points_to_fit) {
    s.fail(s.has("max_points_per_node") ? "max_points_per_node" : "min_points_to_fit",
           "max_points_per_node must be >= min_points_to_fit (" +
               std::to_string(c->min_points_to_fit) + ")");
  }
}

void readMapCloud(YamlMap* top, YamlErrors* errors, MapCloudConfig* c) {
  Section s(top, "map_cloud", errors);
  s.readBool("enabled", &c->enabled);
  s.readDouble("voxel_m", &c->voxel_m, kNonNegative);
  s.readInt("max_points", &c->max_points, kNonNegative);
}

void readRobustness(YamlMap* top, YamlErrors* errors, RobustnessConfig* c) {
  Section s(top, "robustness", errors);
  s.durationNs("max_imu_gap_ms", &c->max_imu_gap_ns, kPositive, kMs);
  s.readDouble("gap_velocity_std_m_s", &c->gap_velocity_std_m_s, kNonNegative);
}

void readVision(YamlMap* top, YamlErrors* errors, VisionConfig* c) {
  Section s(top, "vision", errors);
  s.readBool("enabled", &c->enabled);
  s.cameraList("cameras", &c->cameras, &c->camera_names);
  s.readInt("patch_size", &c->point.patch_size, Range{2, 32});
  s.readInt("pyramid_levels", &c->point.pyramid_levels, Range{1, 6});
  c->update.patch_size = c->point.patch_size;
  c->update.levels = c->point.pyramid_levels;
  s.readInt("max_observations", &c->point.max_observations, Range{2, 1000});
  s.readDouble("min_observation_translation_m", &c->point.min_translation_m, kNonNegative);
  s.readDouble("min_observation_rotation_deg", &c->point.min_rotation_deg, kNonNegative);
  s.readDouble("min_observation_view_angle_deg", &c->point.min_view_angle_deg, kNonNegative);
  s.readInt("grid_cell_px", &c->grid_cell_px, Range{4, 1000});
  s.readDouble("min_shi_tomasi", &c->min_shi_tomasi, kNonNegative);
  s.readInt("max_visual_points", &c->max_visual_points, Range{1, kInf});
  s.readInt("max_iterations", &c->update.esikf.max_iterations, Range{1, 100});
  s.readDouble("rot_threshold_deg", &c->update.esikf.rot_threshold_deg, kPositive);
  s.readDouble("pos_threshold_mm", &c->update.esikf.pos_threshold_mm, kPositive);
  s.readDouble("outlier_mean_sq", &c->update.outlier_mean_sq, kPositive);
  s.readDouble("patch_shift_sigma_px", &c->update.patch_shift_sigma_px, kNonNegative);
  s.readDouble("patch_gain_sigma", &c->update.patch_gain_sigma, kNonNegative);
  s.readDouble("max_warp_scale", &c->update.max_warp_scale, kNonNegative);
  s.readBool("estimate_exposure", &c->update.estimate_tau);
  s.readEnum<VioUpdateConfig::IntraReferenceTau>(
      "intra_reference_tau", &c->update.intra_reference_tau,
      {{"stored", VioUpdateConfig::IntraReferenceTau::kStored},
       {"state", VioUpdateConfig::IntraReferenceTau::kState}});
  s.readEnum<VioUpdateConfig::CrossReferenceTau>(
      "cross_reference_tau", &c->update.cross_reference_tau,
      {{"stored", VioUpdateConfig::CrossReferenceTau::kStored},
       {"state", VioUpdateConfig::CrossReferenceTau::kState}});
  s.readEnum<VioUpdateConfig::Gauge>("exposure_gauge", &c->update.gauge,
                                     {{"fixed_camera", VioUpdateConfig::Gauge::kFixedCamera},
                                      {"first_frame", VioUpdateConfig::Gauge::kFirstFrame}});
  s.readDouble("max_patch_intensity", &c->update.max_intensity, kPositive);
  s.readBool("exposure_scale", &c->update.exposure_scale.enabled);
  s.readDouble("exposure_scale_prior_log_std", &c->update.exposure_scale.prior_log_std, kPositive);
  s.readDouble("exposure_scale_gain_log_std", &c->update.exposure_scale.gain_log_std, kPositive);
  s.readDouble("exposure_scale_random_walk", &c->update.exposure_scale.random_walk, kNonNegative);
  s.readBool("adaptive_covariance", &c->covariance.enabled);
  s.readDouble("fixed_sigma", &c->covariance.fixed_sigma, kPositive);
  s.readDouble("sigma_min", &c->covariance.sigma_min, kPositive);
  s.readDouble("sigma_max", &c->covariance.sigma_max, kPositive);
  s.readDouble("e_max", &c->covariance.e_max, Range{1.0, kInf, true, false});
  s.readDouble("lambda", &c->covariance.lambda, Range{0.0, 1.0, true, false});
  s.readBool("cross_view", &c->migration.enabled);
  s.readInt("migration_max_frame_gap", &c->migration.max_frame_gap, Range{1, 1000});
  s.readDouble("cross_view_max_angle_deg", &c->migration.max_view_angle_deg, Range{0.0, 180.0});
  s.readInt("depth_cell_px", &c->depth_cell_px, Range{1, 1000});
  s.readDouble("occlusion_tol_abs_m", &c->occlusion_tol_abs_m, kNonNegative);
  s.readDouble("occlusion_tol_rel", &c->occlusion_tol_rel, kNonNegative);
  s.readBool("model_map_error", &c->model_map_error);
  if (!errors->failed() && !validMaxWarpScale(c->update.max_warp_scale)) {
    s.fail("max_warp_scale",
           "must be 0 (off) or > 1, is " + std::to_string(c->update.max_warp_scale));
  }
  if (!errors->failed() && c->covariance.sigma_max < c->covariance.sigma_min) {
    s.fail(s.has("sigma_max") ? "sigma_max" : "sigma_min", "sigma_max must be >= sigma_min");
  }
  Section m(&s, "colored_map", errors);
  m.readBool("enabled", &c->colored_map.enabled);
  m.readDouble("voxel_m", &c->colored_map.voxel_m, kPositive);
  m.readInt("max_points", &c->colored_map.max_points, kNonNegative);
}

}  // namespace

Result<EstimatorConfig> parseEstimatorConfig(const std::string& yaml_text,
                                             const std::string& source_name,
                                             const EstimatorConfig& base) {
  try {
    YAML::Node root;
    try {
      root = YAML::Load(yaml_text);
    } catch (const YAML::ParserException& e) {
      std::string where = source_name;
      if (!e.mark.is_null()) {
        where += ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1);
      }
      return Error{where + ": YAML syntax error: " + e.msg};
    }
    if (root.IsNull()) return base;  // empty file (or only comments): the defaults
    YamlErrors errors(source_name);
    EstimatorConfig c = base;
    {
      YamlMap top(root, "", &errors);
      readPackets(&top, &errors, &c.packets);
      readImuInit(&top, &errors, &c.imu_init);
      readPropagation(&top, &errors, &c.propagation);
      readUndistort(&top, &errors, &c.undistort);
      readPreprocess(&top, &errors, &c.preprocess);
      readLidar(&top, &errors, &c.lidar);
      readMap(&top, &errors, &c.map);
      readMapCloud(&top, &errors, &c.map_cloud);
      readRobustness(&top, &errors, &c.robustness);
      readVision(&top, &errors, &c.vision);
      top.rejectUnknownKeys();
    }
    if (errors.failed()) return Error{errors.message()};
    return c;
  } catch (const std::exception& e) {  // yaml-cpp misuse or allocation failure: still no throw
    return Error{source_name + ": cannot read the estimator config: " + e.what()};
  }
}

Result<EstimatorConfig> loadEstimatorConfig(const std::string& path, const EstimatorConfig& base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open the estimator config file"};
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return Error{path + ": read error"};
  return parseEstimatorConfig(text.str(), path, base);
}

}  // namespace omnilivo
