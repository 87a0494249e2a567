#pragma once
// The map's error tracked by epoch, for a consistent covariance: a Schmidt (consider) augmentation
// of the filter by the anchors of the map. An epoch e starts at a scan that creates voxels; every
// voxel created until the epoch closes (VoxelMapConfig::map_error_epoch_s) is displaced by that
// scan's pose error, the world twist a_e = J_ins E^T δx at creation (point_covariance.h). The
// anchors are constant; they are never corrected (the map is not moved), but their covariances
// with the state are kept exactly:
//   creation:     Cov(δx, a_e) = P E J_ins^T,  Cov(a_e) = J_ins P_pp J_ins^T,
//                 Cov(a_e, a_f) = J_ins E^T Cov(δx, a_f)
//   propagation:  Cov(δx, a) <- F Cov(δx, a)     (imu_propagation.h's `cross`)
//   update:       a scan's matches see m = Σ_e M_e a_e + f (map_error.h mapErrorModel), so
//                 C = Cov(δx, m) = Σ_e Cov(δx, a_e) M_e^T,
//                 Σ_m = Σ_{e,f} M_e Cov(a_e, a_f) M_f^T + Σ_fit,
//                 Cov(y, a) = Cov(δx, a) - E Σ_e M_e Cov(a_e, a)
//                 (the plane-fit part f is not tracked: it enters each scan as independent
//                 noise; held out like the hold-out instead, Cov(δx, f) = E Σ_fit, it makes
//                 the long corridor run and the box room worse),
//                 and the update on y = δx - E m runs as in map_error_update.h, after which
//                 Cov(δx, a) <- Cov(δx, a) - A K_y H Cov(y, a) (applyMapErrorCorrelation).
// The result is the x-marginal of the joint Kalman update of [δx; a] with a not corrected (the
// properties in tests/lidar/update/map_epochs_test.cpp check it against that joint filter).
// Bounded: epochs whose voxels are all pruned are dropped; above the cap the two neighbours in time
// whose anchors differ least (trace Cov(a_e - a_f)) are merged (the later's voxels take the
// earlier's anchor: a principal submatrix, so the joint covariance stays positive semidefinite).

#include <cstdint>
#include <map>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/state.h"
#include "estimator/lidar/update/map_error.h"
#include "estimator/lidar/update/map_error_update.h"

namespace omnilivo {

/// The prior kept while an update runs on the map-relative prior of tracked epochs.
struct EpochRelativeUpdate {
  bool active = false;         // false: no tracked epoch seen (the update ran on P itself)
  MapRelativeUpdate relative;  // relative.P_prior always (inactive: for Cov(δx, a)'s update)
  Eigen::MatrixXd cov_y_a;     // Cov(y, a), n x 6K
};

class MapEpochs {
 public:
  int numEpochs() const { return static_cast<int>(ids_.size()); }
  const std::vector<int>& ids() const { return ids_; }
  /// The id of the epoch voxels created now belong to (-1 when there is none).
  int currentEpoch() const { return slotOf(current_) < 0 ? -1 : current_; }
  int64_t currentEpochStartNs() const { return current_start_ns_; }
  /// Cov(δx, a) (n x 6K, epochs in creation order) for imu_propagation.h's `cross`.
  Eigen::MatrixXd* mutableCrossCovariance() { return &C_; }
  const Eigen::MatrixXd& crossCovariance() const { return C_; }
  /// Cov(a) (6K x 6K).
  const Eigen::MatrixXd& anchorCovariance() const { return S_; }
  /// The column block of epoch `id` (-1 when untracked).
  int slotOf(int id) const;

  /// Opens an epoch anchored at the pose of (x, P) at time t_ns; returns its id.
  int addEpoch(const NavState& x, const Eigen::MatrixXd& P, const StateLayout& layout,
               int64_t t_ns);
  /// Keeps the epochs with voxels (VoxelMap::anchorEpochVoxels); the others are dropped.
  void retain(const std::map<int, int>& voxels_per_epoch);
  /// The merge the cap asks for: {from, into} (from's voxels take into's anchor), or {-1, -1}
  /// when numEpochs() <= max_epochs.
  std::pair<int, int> mergeCandidate(int max_epochs) const;
  /// Drops epoch `from` (its voxels now belong to `into`, see VoxelMap::relabelAnchorEpoch).
  void merge(int from, int into);
  void clear();

  /// Saves (x, P) and sets *P = Cov(y) for the model (epochs it names that are not tracked
  /// count as exact). Inactive (P untouched: the update runs without map error) when no tracked
  /// epoch is named or Cov(y) is not positive definite.
  EpochRelativeUpdate enter(const MapErrorModel& model, const StateLayout& layout,
                            const NavState& x, Eigen::MatrixXd* P) const;
  /// The state's update and Cov(δx, a)'s after the update on Cov(y) (see above); inactive:
  /// x, P stay, Cov(δx, a) <- Cov(δx, a) - (P^- - P) P^-^-1 Cov(δx, a) (K H = (P^- - P) P^-^-1).
  void leave(const EpochRelativeUpdate& u, const StateLayout& layout, NavState* x,
             Eigen::MatrixXd* P);

 private:
  void keepSlots(const std::vector<int>& slots);

  std::vector<int> ids_;  // creation order
  int next_id_ = 0;
  int current_ = -1;
  int64_t current_start_ns_ = 0;
  Eigen::MatrixXd C_;  // Cov(δx, a)
  Eigen::MatrixXd S_;  // Cov(a)
};

}  // namespace omnilivo
