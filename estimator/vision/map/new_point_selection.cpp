#include "estimator/vision/map/new_point_selection.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace omnilivo {

ImageGrid::ImageGrid(int width, int height, int cell_px)
    : width_(std::max(1, width)), height_(std::max(1, height)), cell_(std::max(1, cell_px)) {
  cols_ = (width_ + cell_ - 1) / cell_;
  rows_ = (height_ + cell_ - 1) / cell_;
}

int ImageGrid::cellOf(const Eigen::Vector2d& uv) const {
  if (!uv.allFinite()) return -1;
  const double u = std::floor(uv.x() + 0.5), v = std::floor(uv.y() + 0.5);
  if (u < 0 || v < 0 || u >= width_ || v >= height_) return -1;
  return static_cast<int>(v) / cell_ * cols_ + static_cast<int>(u) / cell_;
}

double shiTomasiScore(const cv::Mat& image, const Eigen::Vector2d& uv, int half) {
  if (image.type() != CV_32FC1 || !uv.allFinite()) return 0.0;
  const int u0 = static_cast<int>(std::lround(uv.x())), v0 = static_cast<int>(std::lround(uv.y()));
  if (u0 - half - 1 < 0 || v0 - half - 1 < 0 || u0 + half + 1 >= image.cols ||
      v0 + half + 1 >= image.rows) {
    return 0.0;
  }
  double xx = 0, xy = 0, yy = 0;
  for (int v = v0 - half; v <= v0 + half; ++v) {
    const float* row = image.ptr<float>(v);
    const float* up = image.ptr<float>(v - 1);
    const float* down = image.ptr<float>(v + 1);
    for (int u = u0 - half; u <= u0 + half; ++u) {
      const double gx = 0.5 * (row[u + 1] - row[u - 1]);
      const double gy = 0.5 * (down[u] - up[u]);
      xx += gx * gx;
      xy += gx * gy;
      yy += gy * gy;
    }
  }
  const double n = (2.0 * half + 1.0) * (2.0 * half + 1.0);
  xx /= n, xy /= n, yy /= n;
  return 0.5 * (xx + yy - std::sqrt((xx - yy) * (xx - yy) + 4.0 * xy * xy));
}

std::vector<ScoredCandidate> scoreNewPointCandidates(
    const std::vector<PlanePointCandidate>& candidates, const CameraModel& camera,
    const Eigen::Isometry3d& T_c_w, const ImagePyramid& pyramid, const ImageGrid& grid,
    const std::vector<char>& occupied, int patch_size, int levels, double min_score,
    double border) {
  std::vector<ScoredCandidate> scored;
  if (pyramid.numLevels() < 1) return scored;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const PlanePointCandidate& c = candidates[i];
    if (!c.p_w.allFinite() || !(c.n_w.norm() > 0.5)) continue;
    Eigen::Vector2d uv;
    if (camera.project(T_c_w * c.p_w, &uv) != ProjectionStatus::kOk) continue;
    const int cell = grid.cellOf(uv);
    if (cell < 0 || (cell < static_cast<int>(occupied.size()) && occupied[cell])) continue;
    if (!patchFits(pyramid, uv, patch_size, levels, border)) continue;
    const double score = shiTomasiScore(pyramid.levels[0], uv);
    if (score < min_score) continue;
    scored.push_back(ScoredCandidate{static_cast<int>(i), cell, uv, score});
  }
  return scored;
}

std::vector<NewPointPick> pickNewPoints(const std::vector<ScoredCandidate>& scored,
                                        const ImageGrid& grid, const std::vector<char>& occupied,
                                        const std::vector<char>& tried) {
  std::vector<NewPointPick> best(static_cast<size_t>(grid.numCells()));
  for (const ScoredCandidate& s : scored) {
    if (s.cell < 0 || s.cell >= grid.numCells()) continue;
    if (s.cell < static_cast<int>(occupied.size()) && occupied[static_cast<size_t>(s.cell)]) {
      continue;
    }
    if (s.candidate < static_cast<int>(tried.size()) && tried[static_cast<size_t>(s.candidate)]) {
      continue;
    }
    NewPointPick& b = best[static_cast<size_t>(s.cell)];
    if (b.candidate < 0 || s.score > b.score) b = NewPointPick{s.candidate, s.uv, s.score};
  }
  std::vector<NewPointPick> picks;
  for (const NewPointPick& b : best) {
    if (b.candidate >= 0) picks.push_back(b);
  }
  return picks;
}

std::vector<NewPointPick> selectNewPoints(const std::vector<PlanePointCandidate>& candidates,
                                          const CameraModel& camera, const Eigen::Isometry3d& T_c_w,
                                          const ImagePyramid& pyramid, const ImageGrid& grid,
                                          const std::vector<char>& occupied, int patch_size,
                                          int levels, double min_score, double border) {
  return pickNewPoints(scoreNewPointCandidates(candidates, camera, T_c_w, pyramid, grid, occupied,
                                               patch_size, levels, min_score, border),
                       grid, occupied, {});
}

DepthGrid::DepthGrid(int width, int height, int cell_px)
    : grid_(width, height, cell_px), cell_(std::max(1, cell_px)) {
  cols_ = (std::max(1, width) + cell_ - 1) / cell_;
  rows_ = (std::max(1, height) + cell_ - 1) / cell_;
  depth_.assign(static_cast<size_t>(cols_ * rows_), std::numeric_limits<float>::infinity());
}

void DepthGrid::add(const Eigen::Vector2d& uv, double depth) {
  const int cell = grid_.cellOf(uv);
  if (cell < 0 || !(depth > 0.0)) return;
  float& d = depth_[static_cast<size_t>(cell)];
  d = std::min(d, static_cast<float>(depth));
}

bool DepthGrid::occluded(const Eigen::Vector2d& uv, double z, double tol_abs, double tol_rel,
                         int radius) const {
  const int cell = grid_.cellOf(uv);
  if (cell < 0) return false;
  const int cx = cell % cols_, cy = cell / cols_;
  const double limit = z - (tol_abs + tol_rel * z);
  for (int y = std::max(0, cy - radius); y <= std::min(rows_ - 1, cy + radius); ++y) {
    for (int x = std::max(0, cx - radius); x <= std::min(cols_ - 1, cx + radius); ++x) {
      if (depth_[static_cast<size_t>(y * cols_ + x)] < limit) return true;
    }
  }
  return false;
}

int DepthGrid::filledCells() const {
  return static_cast<int>(
      std::count_if(depth_.begin(), depth_.end(), [](float d) { return std::isfinite(d); }));
}

}  // namespace omnilivo
