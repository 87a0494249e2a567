#pragma once
// The Omni-LIVO estimator, LiDAR-inertial part (paper Alg. 1 lines 1-2 and the map update). It
// only wires the modules, one packet (Eq. 1) at a time:
//   IMU init (first static window) -> propagate to t_sync (x̂^-, P^-) -> undistort every point by
//   its own time into B at t_sync (T_b_l applied) -> range gate + voxel downsampling -> iterated
//   LiDAR update, point-to-plane Eq. (16) over the voxel map (ESIKF on rot + pos) -> insert the
//   scan into the map (Eq. 14-15) -> prune the map -> NavState + covariance.
// The first frame after initialisation builds the map (no update). Bad input never throws: a
// packet that cannot be used is skipped with a counted outcome and a warning text (FrameResult).
// With vision.enabled (and cameras in the rig) the vision step of vio_module.h runs after the
// LiDAR update and before the map update (paper Alg. 1 lines 3-16); on the map-building frame it
// only creates visual points and colors. It also runs when the LiDAR step gives no update (a
// packet without points, too few residuals, a rejected update): then the cameras alone correct
// the propagated prior (outcome kVisionOnly) against the visual points already in the map.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/imu_init.h"
#include "estimator/core/imu_trajectory.h"
#include "estimator/core/state.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/map_epochs.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/pipeline/vio_module.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "estimator/vision/map/colored_map.h"

namespace omnilivo {

/// The estimator's answer for one packet.
struct FrameResult {
  FrameStats stats;
  std::string warning;  // why the packet was skipped (empty for kUpdated / kMapInitialized)
  /// Valid when hasPose(stats.outcome): the posterior state at t_sync and its covariance.
  NavState state;
  Eigen::MatrixXd covariance;
  /// The downsampled scan as registered into the world (for the exported map), with intensity.
  std::vector<Eigen::Vector3f> scan_w;
  std::vector<float> scan_intensity;
  /// The estimator's colored map (vision on; null otherwise), updated in place by later frames.
  std::shared_ptr<const ColoredMap> colored_map;

  bool hasPose() const { return omnilivo::hasPose(stats.outcome); }
};

class Estimator {
 public:
  /// `rig` gives T_b_l, the LiDAR range and the IMU noise densities (Kalibr names); the number
  /// of cameras sizes the exposure blocks of the state.
  Estimator(const EstimatorConfig& config, const RigCalib& rig);

  /// One step of the pipeline; never throws.
  FrameResult processPacket(const MeasurementPacket& packet);

  bool initialized() const { return initialized_; }
  const NavState& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return P_; }
  const StateLayout& layout() const { return layout_; }
  const VoxelMap& map() const { return map_; }
  const EstimatorReport& report() const { return report_; }
  const EstimatorConfig& config() const { return config_; }
  /// Problems with the configuration found at construction (e.g. an invalid map config that
  /// was replaced by the defaults); empty when none.
  const std::string& configWarning() const { return config_warning_; }
  /// The vision step (null with vision off or a rig without cameras).
  const VioModule* vision() const { return vio_.get(); }
  /// The map structures' sizes now (MemoryStats without the process and runner fields); walks
  /// the voxel map and the visual points.
  MemoryStats memoryBreakdown() const;

 private:
  void runPipeline(const MeasurementPacket& packet, const std::vector<ImuSample>& imu,
                   FrameResult& frame);
  // Each returns false (and sets the frame's outcome and warning) when the packet is skipped.
  bool initializeImu(const std::vector<ImuSample>& imu, FrameResult& frame);
  bool propagate(const std::vector<ImuSample>& imu, int64_t t_sync_ns, FrameResult& frame,
                 ImuTrajectory* trajectory);
  bool prepareScan(const MeasurementPacket& packet, const ImuTrajectory& trajectory,
                   FrameResult& frame, std::vector<ScanPoint>* scan, std::vector<float>* intensity);
  bool updateWithScan(const std::vector<ScanPoint>& scan, FrameResult& frame);
  void insertScan(const std::vector<ScanPoint>& scan, const std::vector<float>& intensity,
                  FrameResult& frame);
  void runVision(const MeasurementPacket& packet, const std::vector<ScanPoint>& scan, bool update,
                 FrameResult& frame);
  // After a LiDAR step without update: the vision step on the propagated prior, without the
  // scan; outcome kVisionOnly when it updated the state.
  void runVisionOnly(const MeasurementPacket& packet, FrameResult& frame);
  void skip(FrameResult& frame, FrameOutcome outcome, std::string warning);
  bool mapEpochsOn() const { return config_.map.model_map_error && config_.map.map_error_epochs; }
  // The voxels this scan creates join the open epoch, or a new one (lidar/update/map_epochs.h).
  int anchorEpochForInsert();
  void boundMapEpochs();

  EstimatorConfig config_;
  RigCalib rig_;
  StateLayout layout_;
  Eigen::Isometry3d T_b_l_;
  double min_range_m_ = 0.0, max_range_m_ = 0.0;
  std::string config_warning_;

  ImuInitializer imu_init_;
  bool initialized_ = false;  // the state exists (IMU initialised)
  bool map_started_ = false;  // the first frame has built the map
  NavState x_;
  Eigen::MatrixXd P_;
  VoxelMap map_;
  EstimatorReport report_;
  // The last applied LiDAR update's Σ_m (lidar/update/map_error.h), held out of the VIO update as
  // well.
  Eigen::Matrix<double, 6, 6> map_pose_covariance_ = Eigen::Matrix<double, 6, 6>::Zero();
  // The tracked map error (map.map_error_epochs) and the last applied LiDAR mixing for the VIO.
  MapEpochs map_epochs_;
  MapErrorModel map_error_model_;
  int64_t next_frame_ = 0;
  std::unique_ptr<VioModule> vio_;
};

}  // namespace omnilivo
