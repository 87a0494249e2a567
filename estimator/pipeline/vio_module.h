#pragma once
// The vision step of one frame (paper Alg. 1 lines 3-16), wired over the LiDAR voxel map that
// stores the visual points (Eq. 17: RootVoxel::visual_point_ids):
//   normalised pyramids (Eq. 5-6) -> visual points of the voxels the scan hits -> per camera:
//   visible, not occluded (scan depth grid), one per grid cell -> current camera and reference
//   (intra-camera, or Eq. 4 migration with Eq. 4b re-selection, or a Cross-View reference) ->
//   sigma~ per camera (Eq. 19-20 from the previous frame's error) -> iterated VIO update
//   (vio_update.h) -> new observations (Eq. 18 rules) -> new points (grid + Shi-Tomasi on scan
//   points lying on map planes) -> colored map.
// Gauge (VioUpdateConfig::Gauge): kFixedCamera, the first camera in use has tau fixed at 1 (not
// estimated); kFirstFrame, every tau is estimated and the first frame's stored references
// (tau = 1) fix the scale. Every tau starts at 1. With Eq. (9)'s stored tau_ref, observations
// store tau_c / m_c and residuals use m_c tau_stored, m_c the camera's map scale
// (exposure_scale.h), corrected after each update from the Cross-View gains at the posterior;
// the first camera in use has m = 1.
// processFrame wires these stages (private members here, the state-free ones in vio_frame.h with
// the per-frame working data); vio_module_setup.cpp holds the construction.

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/state.h"
#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "estimator/pipeline/estimator_config.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/photometric.h"
#include "estimator/vision/map/colored_map.h"
#include "estimator/vision/map/visual_map.h"
#include "estimator/vision/update/adaptive_covariance.h"
#include "estimator/vision/update/exposure_scale.h"
#include "estimator/vision/update/vio_update.h"

namespace omnilivo {

// The per-frame working data of processFrame (vio_frame.h).
struct FrameCamera;
struct FrameCameras;
struct FrameGrids;
struct CellPicks;
struct FrameTracks;
struct PosteriorScan;
class ImageGrid;

class VioModule {
 public:
  VioModule(const VisionConfig& config, const RigCalib& rig);

  /// Problems found at construction (unknown camera names, unusable calibrations, bad
  /// settings replaced by defaults); empty when none.
  const std::string& configWarning() const { return warning_; }
  /// Cameras in use (rig indices, increasing).
  const std::vector<int>& cameras() const { return used_; }
  int gaugeCamera() const { return gauge_; }

  /// Called once with (x, P) after the filter update and before the frame's new observations
  /// and points are made. There the estimator turns an update on the map-relative prior into
  /// the state's (x̂ ⊞ A Δy, estimator.cpp), so that Eq. (18)'s T^(k) of the new reference
  /// patches is the pose the frame ends with, the one its scan extends the LiDAR map at.
  using PosteriorStep = std::function<void(NavState&, Eigen::MatrixXd&)>;

  /// The vision step after the LiDAR update. scan: the frame's points in L at the state time;
  /// update = false (the frame that builds the map) skips the filter update but still creates
  /// points and colors. An empty scan (no LiDAR update this frame): the candidates are the visual
  /// points in view, and no point or color is added. Never throws.
  void processFrame(const MeasurementPacket& packet, const std::vector<ScanPoint>& scan,
                    const Eigen::Isometry3d& T_b_l, int64_t frame_index, bool update, NavState& x,
                    Eigen::MatrixXd& P, const StateLayout& layout, VoxelMap& map, FrameStats& stats,
                    const PosteriorStep& posterior = {});

  /// Frees the visual points of pruned voxels.
  void dropPoints(const std::vector<int>& ids);

  const VisualMap& visualMap() const { return points_; }
  std::shared_ptr<const ColoredMap> coloredMap() const { return colored_; }
  const AdaptiveCovariance& covariance() const { return covariance_; }
  const ExposureScale& exposureScale() const { return scale_; }
  /// Bytes of the normalised pyramids kept between frames (pyramid_pool_).
  size_t imagePoolBytes() const;

 private:
  // Construction.
  void warn(const std::string& warning);
  void validateConfig(int n_cams);
  void chooseCameras(const RigCalib& rig);
  void loadCameraModels(const RigCalib& rig);
  void setGauge(int n_cams);

  // The stages of processFrame, in its order.
  std::vector<FrameCamera> prepareCameras(const MeasurementPacket& packet, const NavState& x,
                                          VisionFrameStats& vs);
  std::shared_ptr<const ImagePyramid> normalisedPyramid(int c, const cv::Mat& gray, int levels);
  double trackBorder() const;
  FrameTracks selectTracks(const FrameCameras& frame, const CellPicks& picks, int64_t frame_index,
                           VisionFrameStats& vs);
  std::vector<VioCamera> camerasWithAdaptiveNoise(const std::vector<FrameCamera>& cams,
                                                  VisionFrameStats& vs);
  void propagateMapScales(int64_t t_ns);
  void recordPosteriorError(const VioUpdateResult& r, int n_cams, VisionFrameStats& vs);
  void correctMapScales(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                        const std::vector<VioCamera>& vio_cams,
                        const std::vector<VioTrack>& tracks);
  void addObservations(const FrameCameras& frame, const FrameTracks& tracks, bool update,
                       int64_t t_ns, const NavState& x, VisionFrameStats& vs);
  void addNewPoints(const FrameCameras& frame, const FrameGrids& grids, const CellPicks& picks,
                    const PosteriorScan& scan, int64_t t_ns, int64_t frame_index, const NavState& x,
                    VoxelMap& map, VisionFrameStats& vs);
  int addNewPointsInCamera(const FrameCamera& fc, const ImageGrid& grid, std::vector<char> occupied,
                           const PosteriorScan& scan, int64_t t_ns, int64_t frame_index,
                           const NavState& x, VoxelMap& map, std::vector<char>& taken,
                           int& duplicates);
  int retireRejectedPoints(const FrameTracks& tracks, VoxelMap& map);
  void removePoint(int id, VoxelMap& map);
  int evictStalePoints(VoxelMap& map, int64_t frame_index);
  std::optional<VisualPoint> pointOnPlane(const PosteriorScan& scan, size_t i,
                                          const FrameCamera& fc, int64_t t_ns, int64_t frame_index,
                                          const NavState& x, const VoxelMap& map) const;
  void colorScan(const std::vector<FrameCamera>& cams, const std::vector<Eigen::Vector3d>& scan_w,
                 VisionFrameStats& vs);
  void recordMapAndTau(const NavState& x, const Eigen::MatrixXd& P, const StateLayout& layout,
                       VisionFrameStats& vs) const;
  /// Eq. (18)'s tau^(k) of a new observation of camera cam: tau_c / m_c (exposure_scale.h).
  double storedTau(const NavState& x, int cam) const;

  VisionConfig config_;
  RigCalib rig_;
  std::string warning_;
  std::vector<std::unique_ptr<CameraModel>> models_;  // by rig index (null: unusable)
  std::vector<const CameraModel*> model_ptrs_;
  std::vector<std::optional<VignettingModel>> vignetting_;
  std::vector<cv::Mat> vignetting_maps_;
  // By rig index: the last frame's normalised pyramid, whose buffers the next frame reuses when
  // nothing else holds it (observations keep cropped copies, visual_point.h).
  std::vector<std::shared_ptr<ImagePyramid>> pyramid_pool_;
  std::vector<int> used_;
  std::vector<char> in_use_;  // by rig index
  int gauge_ = 0;
  AdaptiveCovariance covariance_;
  ExposureScale scale_;  // m_c per camera (all 1 unless intra rows use the stored tau_ref)
  bool use_scale_ = false;
  int64_t scale_t_ns_ = -1;  // time the map scales were last propagated to (-1: never)
  std::vector<std::optional<double>> previous_error_;  // Eq. (19)'s e(t-1) per camera
  VisualMap points_;
  std::shared_ptr<ColoredMap> colored_;
};

}  // namespace omnilivo
