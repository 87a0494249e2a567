#pragma once
// Settings of the adaptive voxel map (paper Sec. "Unified Voxel Mapping"; Yuan et al. 2022) and of
// point-to-plane association (Eq. 16). One plain struct with defaults, passed to VoxelMap.

#include <optional>
#include <string>

namespace omnilivo {

struct VoxelMapConfig {
  double voxel_size_m = 0.5;            // edge of a root (hashed) voxel
  int max_levels = 3;                   // octree levels including the root: 0.5, 0.25, 0.125 m
  int min_points_to_fit = 5;            // a node tries a plane (Eq. 14-15) from this many points
  double planarity_threshold = 0.0025;  // ε_plane of Eq. (15): bound on λ_min of C [m^2]
  int max_points_per_node = 50;         // at this many a node is frozen: final fit, points freed
  int refit_every = 5;                  // a growing node is refit once it has this many new points
  double prune_radius_m = 100.0;        // prune(): root voxels farther than this are dropped
  double sigma_gate = 3.0;              // association accepts |r| < sigma_gate * sigma_r
  double plane_radius_factor = 3.0;     // ... and an in-plane offset < factor * plane radius
  bool always_search_neighbours = false;  // also try neighbour voxels when the own one matches
  // The map's own error in the LiDAR update (lidar_update.h): the registered pose cannot be known
  // better than the map it is registered to. On: the pose-equivalent map covariance Σ_m (voxel
  // anchors + plane-fit noise, lio_map_error.h) is held out of the ESIKF update and added back
  // to the posterior. Off: the map is exact (the pose covariance shrinks with every scan).
  bool model_map_error = true;
  bool map_error_plane_fit = true;      // Σ_m includes the plane-fit noise (Eq. 15-16 Σ_nq)
  double map_error_max_fraction = 0.9;  // Σ_m is clamped to <= this * the prior's pose part
  // How the prior's error shares the map's error m (lidar/update/map_error_update.h, Schmidt
  // update): Cov(δx, m) = ρ E Σ_m (pose rows only) or, with map_error_whole_state, ρ P E P_pp^-1
  // Σ_m (the velocity, biases, ... through their correlation with the pose). ρ = 1, pose rows: the
  // hold-out P = (P^- - E Σ_m E^T)^+ + E Σ_m E^T; ρ = 0: the map's error is independent noise.
  double map_error_correlation = 1.0;
  bool map_error_whole_state = false;
  // Tracked map error (lidar/update/map_epochs.h): the voxels created within map_error_epoch_s of
  // an epoch's first scan share that scan's pose error as their anchor a_e; Cov(δx, a_e) is
  // propagated with the state and updated by the Schmidt rule, Cov(a_e, a_f) kept from creation,
  // so m = Σ_e M_e a_e has its exact correlation with every state (ρ and the two modes above
  // are not used). At most map_error_max_epochs are tracked (the closest pair in time is merged).
  // Exclusive with map_error_whole_state. Needs the estimator (lidarUpdate's MapEpochs).
  bool map_error_epochs = false;
  double map_error_epoch_s = 1.0;
  int map_error_max_epochs = 32;
};

/// An error naming the offending field and its value, or nothing when the config is usable.
std::optional<std::string> validate(const VoxelMapConfig& config);

}  // namespace omnilivo
