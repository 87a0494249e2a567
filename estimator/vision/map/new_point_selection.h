#pragma once
// New visual points (paper Sec. "Unified Voxel Mapping"): the image of each camera is divided into
// a grid of cells; in every cell where no tracked visual point projects, the projected LiDAR
// point of the current scan that lies on a fitted plane and has the highest Shi-Tomasi response
// (minimum eigenvalue of the gradient structure tensor around the pixel) becomes a visual point,
// its normal being the plane's. Also the per-camera depth grid of the scan used to reject
// occluded visual points and depth discontinuities.

#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/reference_patch.h"

namespace omnilivo {

/// A regular grid of cell_px square cells over a width x height image.
class ImageGrid {
 public:
  ImageGrid(int width, int height, int cell_px);
  int numCells() const { return cols_ * rows_; }
  /// Cell of level-0 pixel uv, -1 outside the image.
  int cellOf(const Eigen::Vector2d& uv) const;

 private:
  int width_, height_, cell_, cols_, rows_;
};

/// Shi-Tomasi score at uv of a single-channel CV_32FC1 image: the smaller eigenvalue of
/// (1/n) sum g g^T over the (2 half + 1)^2 window (central differences). 0 when the window does
/// not fit.
double shiTomasiScore(const cv::Mat& image, const Eigen::Vector2d& uv, int half = 3);

/// A LiDAR point of the current scan on a fitted plane (world frame).
struct PlanePointCandidate {
  Eigen::Vector3d p_w;
  Eigen::Vector3d n_w;
};

struct NewPointPick {
  int candidate = -1;  // index into the candidates
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  double score = 0.0;
};

/// Per free cell (occupied[cell] == 0) of camera `camera` at pose T_c_w, the candidate whose
/// patch pyramid fits (patch_size, levels, border) with the highest score >= min_score.
/// Deterministic: ties keep the lower candidate index. Picks are in cell order.
std::vector<NewPointPick> selectNewPoints(const std::vector<PlanePointCandidate>& candidates,
                                          const CameraModel& camera, const Eigen::Isometry3d& T_c_w,
                                          const ImagePyramid& pyramid, const ImageGrid& grid,
                                          const std::vector<char>& occupied, int patch_size,
                                          int levels, double min_score, double border = 1.0);

/// The two halves of selectNewPoints, for a caller that picks in rounds (VioModule tries the
/// best few of each cell for a plane): scoring projects and scores every candidate once (those in
/// a free cell whose patch fits and whose score >= min_score, in candidate order); picking takes
/// the best per cell among the scored ones whose cell is still free and that are not tried
/// (tried[candidate] != 0; empty: none), as selectNewPoints would on the untried candidates.
struct ScoredCandidate {
  int candidate = -1;
  int cell = -1;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  double score = 0.0;
};
std::vector<ScoredCandidate> scoreNewPointCandidates(
    const std::vector<PlanePointCandidate>& candidates, const CameraModel& camera,
    const Eigen::Isometry3d& T_c_w, const ImagePyramid& pyramid, const ImageGrid& grid,
    const std::vector<char>& occupied, int patch_size, int levels, double min_score,
    double border = 1.0);
std::vector<NewPointPick> pickNewPoints(const std::vector<ScoredCandidate>& scored,
                                        const ImageGrid& grid, const std::vector<char>& occupied,
                                        const std::vector<char>& tried);

/// The nearest scan depth per cell of a camera: occluded() says whether a point at depth z
/// behind uv has a scan return clearly in front of it in the surrounding cells (occlusion or a
/// depth discontinuity across the patch).
class DepthGrid {
 public:
  DepthGrid(int width, int height, int cell_px);
  void add(const Eigen::Vector2d& uv, double depth);
  /// True when a cell within `radius` cells of uv holds a depth below z - (abs + rel z).
  bool occluded(const Eigen::Vector2d& uv, double z, double tol_abs, double tol_rel,
                int radius = 1) const;
  int filledCells() const;

 private:
  ImageGrid grid_;
  int cell_, cols_, rows_;
  std::vector<float> depth_;  // +inf: empty
};

}  // namespace omnilivo
