#pragma once
// The vision step's per-frame working data (vio_module.h) and those of its stages that read no
// VioModule state: the frame's cameras by slot and by rig index, the scan in W with its depth and
// point grids, the visual points of the voxels the scan hits (Eq. 17) or, without a scan, those in
// view, the nearest visible, unoccluded point per grid cell and camera, Eq. (4)'s tracking
// history, and the scan at the posterior as new-point candidates.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/lidar/map/voxel_map.h"
#include "estimator/lidar/update/point_to_plane.h"
#include "estimator/pipeline/estimator_stats.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/new_point_selection.h"
#include "estimator/vision/map/visual_map.h"
#include "estimator/vision/update/track_selection.h"
#include "estimator/vision/update/vio_update.h"

namespace omnilivo {

/// One usable camera image of the current frame.
struct FrameCamera {
  int cam_id = 0;
  const CameraFrame* frame = nullptr;
  std::shared_ptr<const ImagePyramid> pyramid;              // normalised (Eq. 5-6)
  Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();  // at the prior, then the posterior
};

/// The frame's cameras by slot (packet order) and, for the rig-indexed calls of migration.h, by
/// rig index.
struct FrameCameras {
  std::vector<FrameCamera> cams;               // by slot
  std::vector<const CameraModel*> models;      // by rig index (null: no image this frame)
  std::vector<Eigen::Isometry3d> T_c_w_prior;  // by rig index (identity: no image)
  std::vector<int> slot_of;                    // by rig index (-1: no image)
};

/// Per slot: the scan's depth grid (occlusion test) and the grid of one point per cell.
struct FrameGrids {
  std::vector<DepthGrid> depth;
  std::vector<ImageGrid> cells;
};

/// The nearest visible, unoccluded visual point of every grid cell of every camera.
struct CellPicks {
  struct Pick {
    int id = -1;
    double depth = 0.0;
  };
  std::vector<std::vector<Pick>> pick;      // by slot and cell (id -1: none)
  std::vector<std::vector<char>> occupied;  // by slot and cell: a visible point projects there
  std::vector<std::pair<int, int>> seen;    // (id, cam_cur) of every visible, unoccluded point
  int occluded = 0;                         // visible points behind a scan return
};

/// The points given to the update and their visual map ids (parallel vectors).
struct FrameTracks {
  std::vector<VioTrack> tracks;
  std::vector<int> ids;
};

/// The frame's scan at the posterior, as new-point candidates.
struct PosteriorScan {
  const std::vector<ScanPoint>* scan = nullptr;  // in L, for the covariances
  std::vector<Eigen::Vector3d> p_w;
  std::vector<PlanePointCandidate> scoring;  // p_w with a placeholder normal: scoring needs none
  Eigen::Matrix3d R_w_l = Eigen::Matrix3d::Identity();

  /// Scan point i's covariance in W.
  Eigen::Matrix3d covW(size_t i) const { return R_w_l * (*scan)[i].cov_l * R_w_l.transpose(); }
};

/// Camera pose (world -> camera) for body pose T_w_b: (T_w_b T_b_c)^-1.
Eigen::Isometry3d cameraFromWorld(const Eigen::Isometry3d& T_w_b, const Eigen::Isometry3d& T_b_c);

/// Indexes cams by rig index; models_by_cam holds all n_cams rig cameras' models.
FrameCameras indexCameras(std::vector<FrameCamera> cams,
                          const std::vector<const CameraModel*>& models_by_cam, int n_cams);

/// The scan's points in W: T_w_l p_l, in scan order.
std::vector<Eigen::Vector3d> scanInWorld(const std::vector<ScanPoint>& scan,
                                         const Eigen::Isometry3d& T_w_l);

/// Every camera's depth grid of scan_w (cells of depth_cell_px) and its point grid (grid_cell_px).
FrameGrids scanGrids(const FrameCameras& frame, const std::vector<Eigen::Vector3d>& scan_w,
                     int depth_cell_px, int grid_cell_px);

/// Eq. (17): the visual points of the root voxels scan_w hits and of their 26 neighbours, each
/// once, in scan order of the voxels.
std::vector<int> scanVoxelPoints(const std::vector<Eigen::Vector3d>& scan_w, const VoxelMap& map,
                                 const VisualMap& points);

/// Without a scan: the visual points some camera of the frame sees within `border` px at its
/// prior pose, by increasing id.
std::vector<int> pointsInView(const FrameCameras& frame, const VisualMap& points, double border);

/// The positions of the points `ids`, in order (the depth source of scanGrids without a scan:
/// the visual points occlude each other).
std::vector<Eigen::Vector3d> pointPositions(const std::vector<int>& ids, const VisualMap& points);

/// Per candidate: the cameras that see it within `border` px (Omega_c), its current camera
/// (migration.h) and, unless the scan's depth grid occludes it there, its grid cell; each cell
/// keeps the nearest point.
CellPicks pickPointPerCell(const std::vector<int>& candidates, const VisualMap& points,
                           const FrameCameras& frame, const FrameGrids& grids, double border,
                           double occlusion_tol_abs_m, double occlusion_tol_rel);

/// Marks in `occupied` (by slot and cell) the cell of every visual point of the map each camera
/// sees unoccluded at its current pose: new points go only where no point is (the candidates of
/// the scan's voxels miss the points of voxels this scan did not come near).
void markPointsInView(const VisualMap& points, const FrameCameras& frame, const FrameGrids& grids,
                      double tol_abs, double tol_rel, std::vector<std::vector<char>>* occupied);

/// Whether a point of `ids` (a voxel's visual points) projects into grid cell `cell` of the camera
/// (model, T_c_w) within the occlusion tolerance of depth z: that cell already has a point on this
/// surface, though the scan's voxels did not bring it as a candidate or it was not picked.
bool cellHasPoint(const std::vector<int>& ids, const VisualMap& points, const CameraModel& model,
                  const Eigen::Isometry3d& T_c_w, const ImageGrid& grid, int cell, double z,
                  double tol_abs, double tol_rel);

/// Eq. (4)'s temporal_migrated looks at the last frame a point was seen by its reference camera
/// i: a point that is now only in j and was in i at most migration.max_frame_gap frames ago
/// migrated i -> j. So only the points seen by their reference camera are marked. (Marking every
/// camera would make the frames a point spends in j as a Cross-View track without a j
/// observation, or the frames it needs to cross the band between two abutting FoVs where no patch
/// fits, hide that it came from i.)
void markSeenByReference(const std::vector<std::pair<int, int>>& seen, int64_t frame_index,
                         VisualMap& points);

/// Moves every camera's T_c_w to body pose T_w_b.
void moveCameras(const Eigen::Isometry3d& T_w_b, const RigCalib& rig,
                 std::vector<FrameCamera>& cams);

/// The scan in W at body pose T_w_b (W <- L is T_w_b T_b_l); keeps a pointer to scan.
PosteriorScan posteriorScan(const std::vector<ScanPoint>& scan, const Eigen::Isometry3d& T_w_b,
                            const Eigen::Isometry3d& T_b_l);

/// The observer's record of one reference choice (VisionConfig::record_tracks): point id, its
/// reference index before the choice, the cameras that saw it (Omega_c), the current camera's
/// centre and the choice made; the observations' level-0 patches only when M = 1.
TrackRecord trackRecord(const VisualPoint& point, int id, int cam_cur, int ref_before,
                        const std::vector<bool>& visible, const Eigen::Vector3d& centre_w,
                        const TrackChoice& choice);

}  // namespace omnilivo
