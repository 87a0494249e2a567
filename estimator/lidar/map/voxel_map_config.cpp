#include "estimator/lidar/map/voxel_map_config.h"

#include <cmath>
#include <sstream>

namespace omnilivo {
namespace {

template <typename T>
std::string bad(const char* field, T value, const char* rule) {
  std::ostringstream os;
  os << "VoxelMapConfig." << field << " = " << value << ": " << rule;
  return os.str();
}

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

std::optional<std::string> validate(const VoxelMapConfig& c) {
  if (!positiveFinite(c.voxel_size_m)) return bad("voxel_size_m", c.voxel_size_m, "must be > 0");
  if (c.max_levels < 1 || c.max_levels > 8) {
    return bad("max_levels", c.max_levels, "must be in [1, 8]");
  }
  if (c.min_points_to_fit < 3) {
    return bad("min_points_to_fit", c.min_points_to_fit, "must be >= 3");
  }
  if (!positiveFinite(c.planarity_threshold)) {
    return bad("planarity_threshold", c.planarity_threshold, "must be > 0");
  }
  if (c.max_points_per_node < c.min_points_to_fit) {
    return bad("max_points_per_node", c.max_points_per_node, "must be >= min_points_to_fit");
  }
  if (c.refit_every < 1) return bad("refit_every", c.refit_every, "must be >= 1");
  if (!positiveFinite(c.prune_radius_m)) {
    return bad("prune_radius_m", c.prune_radius_m, "must be > 0");
  }
  if (!positiveFinite(c.sigma_gate)) return bad("sigma_gate", c.sigma_gate, "must be > 0");
  if (!positiveFinite(c.plane_radius_factor)) {
    return bad("plane_radius_factor", c.plane_radius_factor, "must be > 0");
  }
  if (!(c.map_error_max_fraction >= 0.0 && c.map_error_max_fraction < 1.0)) {
    return bad("map_error_max_fraction", c.map_error_max_fraction, "must be in [0, 1)");
  }
  if (!(c.map_error_correlation >= 0.0 && c.map_error_correlation <= 1.0)) {
    return bad("map_error_correlation", c.map_error_correlation, "must be in [0, 1]");
  }
  if (!positiveFinite(c.map_error_epoch_s)) {
    return bad("map_error_epoch_s", c.map_error_epoch_s, "must be > 0");
  }
  if (c.map_error_max_epochs < 1 || c.map_error_max_epochs > 1000) {
    return bad("map_error_max_epochs", c.map_error_max_epochs, "must be in [1, 1000]");
  }
  if (c.map_error_epochs && c.map_error_whole_state) {
    return bad("map_error_epochs", 1, "excludes map_error_whole_state (both are set)");
  }
  return std::nullopt;
}

}  // namespace omnilivo
