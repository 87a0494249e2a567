#pragma once
// The LiDAR update of one frame (paper Alg. 1 line 2): every scan point is associated with the
// most likely plane of the voxel map at the current linearisation point and contributes the
// point-to-plane residual of Eq. (16) with its variance (Yuan et al. 2022, Eq. 12) to an iterated
// ESIKF over the rot and pos blocks of the state (esikf.h). A later iteration associates the
// whole scan again when the pose moved beyond LidarUpdateConfig::reassociate_* since the last
// time; otherwise it searches only the points whose match can change and re-linearises the
// others (refreshPointToPlaneTerms). Gated with the prior's pose covariance when the config
// asks for it.
// Correlated plane error: the plane's share of sigma_r^2 (J_nq Σ_nq J_nq^T) is the same error
// for every point matched to that plane, so each of a plane's k points is weighted with
// sigma_sensor^2 + k * sigma_plane^2 (the plane's information is counted once, not k times).
// Map error (VoxelMapConfig::model_map_error, lidar/update/map_error.h): the pose-equivalent map
// covariance Σ_m of the matches is held out of the prior during the update and added back to the
// posterior, so the pose covariance never drops below the error of the map it is registered to.
// Map lock-out: when the first association finds fewer than min_residuals planes, nothing is
// updated and too_few_residuals is set; the caller should still insert the scan at the prior
// (estimator.cpp), so that the map keeps growing into new surroundings.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/esikf.h"
#include "estimator/core/state.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/map_epochs.h"
#include "estimator/lidar/update/point_to_plane.h"

namespace omnilivo {

/// The LiDAR update (paper Alg. 1 line 2): point-to-plane residuals (Eq. 16) over the voxel map
/// in an iterated ESIKF over the rot and pos blocks.
struct LidarUpdateConfig {
  PointNoiseConfig noise;  // range / bearing noise of one return (Yuan et al. 2022)
  EsikfConfig esikf = defaultLidarEsikf();
  bool gate_with_pose_covariance = true;  // association uses point + pose covariance
  int min_residuals = 20;                 // fewer matched points: the update is skipped (counted)
  // Re-association in ESIKF iterations >= 2: the whole scan is searched again when the pose
  // moved by more than these since its last search; below them only the points whose match
  // can change are (refreshPointToPlaneTerms) and the others re-linearised. Both 0: the whole
  // scan at every iteration.
  double reassociate_rot_deg = 0.05;
  double reassociate_pos_m = 0.005;

  static EsikfConfig defaultLidarEsikf() {
    EsikfConfig c;
    c.max_iterations = 5;  // FAST-LIO uses 4 for LiDAR; paper Alg. 1 allows 10
    // Looser than Alg. 1's VIO stop (0.001 deg / 0.01 mm): with the map-error model the LiDAR
    // update needs more iterations to reach those, without changing the result (ATE, NEES).
    c.rot_threshold_deg = 0.01;
    c.pos_threshold_mm = 0.1;
    return c;
  }
};

struct LidarUpdateResult {
  EsikfReport esikf;
  int residuals = 0;     // matched points at the last linearisation (the first, when too few)
  int associations = 1;  // searches of the whole scan (1 + re-associations, config)
  double residual_mean_m = 0.0;      // mean |r| there
  double residual_mean_sigma = 0.0;  // mean |r| / sigma_r there
  bool too_few_residuals = false;    // map lock-out: < min_residuals matched, x and P untouched
  Eigen::Matrix<double, 6, 6> map_pose_covariance =
      Eigen::Matrix<double, 6, 6>::Zero();  // Σ_m held out ([dθ, dp]; 0 when not modelled)
  MapErrorModel map_error_model;  // with tracked epochs: m = Σ_e M_e a_e + f of the first matches
  bool map_epochs_used = false;   // the update ran on the epochs' map-relative prior
};

/// Updates (x, P) in place with the scan (points in L, undistorted to the state's time). With
/// map.config().map_error_epochs and `epochs` the map's error is the tracked one
/// (lidar/update/map_epochs.h; its Cov(δx, a) is updated too), else Σ_m of map_error.h.
LidarUpdateResult lidarUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                              const VoxelMap& map, const std::vector<ScanPoint>& scan,
                              const Eigen::Isometry3d& T_b_l, const LidarUpdateConfig& config,
                              MapEpochs* epochs = nullptr);

}  // namespace omnilivo
