#include "estimator/vision/image/reference_patch.h"

#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "estimator/vision/image/photometric.h"

namespace omnilivo {

namespace {

Status checkLevels(int num_levels) {
  if (num_levels < 1) {
    return Error{"image pyramid: num_levels must be >= 1, got " + std::to_string(num_levels)};
  }
  return Status::success();
}

// Levels 1 .. num_levels - 1 from levels[0] (pyrDown into the existing buffers when unshared).
Status buildLevels(int num_levels, ImagePyramid* pyramid) {
  const int cols0 = pyramid->levels.front().cols, rows0 = pyramid->levels.front().rows;
  pyramid->levels.resize(static_cast<size_t>(num_levels));
  for (int l = 1; l < num_levels; ++l) {
    const cv::Mat& prev = pyramid->levels[static_cast<size_t>(l - 1)];
    if (prev.cols < 4 || prev.rows < 4) {
      return Error{"image pyramid: a " + std::to_string(cols0) + "x" + std::to_string(rows0) +
                   " image is too small for " + std::to_string(num_levels) + " levels"};
    }
    cv::Mat& next = pyramid->levels[static_cast<size_t>(l)];
    if (next.u != nullptr && next.u->refcount > 1) next.release();
    cv::pyrDown(prev, next);
  }
  if (pyramid->levels.back().cols < 2 || pyramid->levels.back().rows < 2) {
    return Error{"image pyramid: the last level is smaller than 2x2"};
  }
  return Status::success();
}

}  // namespace

Result<ImagePyramid> buildPyramid(const cv::Mat& normalised, int num_levels) {
  if (Status s = checkLevels(num_levels); !s.ok()) return Error{s.error()};
  if (normalised.empty() || normalised.type() != CV_32FC1) {
    return Error{"image pyramid: level 0 must be a non-empty CV_32FC1 image"};
  }
  ImagePyramid pyramid;
  pyramid.levels.push_back(normalised);
  if (Status s = buildLevels(num_levels, &pyramid); !s.ok()) return Error{s.error()};
  return pyramid;
}

Result<ImagePyramid> buildNormalisedPyramid(const cv::Mat& raw, const cv::Mat& vignetting_map,
                                            int num_levels) {
  ImagePyramid pyramid;
  if (Status s = buildNormalisedPyramid(raw, vignetting_map, num_levels, &pyramid); !s.ok()) {
    return Error{s.error()};
  }
  return pyramid;
}

Status buildNormalisedPyramid(const cv::Mat& raw, const cv::Mat& vignetting_map, int num_levels,
                              ImagePyramid* pyramid) {
  Status status = checkLevels(num_levels);
  if (status.ok()) {
    if (pyramid->levels.empty()) pyramid->levels.emplace_back();
    if (!normaliseImage(raw, vignetting_map, &pyramid->levels.front())) {
      status = Error{"image pyramid: raw image (" + std::to_string(raw.cols) + "x" +
                     std::to_string(raw.rows) + ", type " + std::to_string(raw.type()) +
                     ") does not match the vignetting map (" + std::to_string(vignetting_map.cols) +
                     "x" + std::to_string(vignetting_map.rows) + ", type " +
                     std::to_string(vignetting_map.type()) + ")"};
    } else {
      status = buildLevels(num_levels, pyramid);
    }
  }
  if (!status.ok()) pyramid->levels.clear();
  return status;
}

bool patchFits(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, int patch_size,
               int num_levels, double border) {
  if (num_levels < 1 || num_levels > pyramid.numLevels() || patch_size < 1 || !uv.allFinite()) {
    return false;
  }
  const int half = patch_size / 2;
  for (int l = 0; l < num_levels; ++l) {
    const cv::Mat& img = pyramid.levels[l];
    const Eigen::Vector2d c = uv * std::ldexp(1.0, -l);
    const double lo_u = c.x() - half, hi_u = c.x() + (patch_size - 1 - half);
    const double lo_v = c.y() - half, hi_v = c.y() + (patch_size - 1 - half);
    if (!(lo_u >= border && lo_v >= border && hi_u <= img.cols - 1 - border &&
          hi_v <= img.rows - 1 - border)) {
      return false;
    }
  }
  return true;
}

bool extractPatchPyramid(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, int patch_size,
                         int num_levels, PatchPyramid* out, double border) {
  out->patch_size = patch_size;
  out->levels.clear();
  if (!patchFits(pyramid, uv, patch_size, num_levels, border)) return false;
  out->levels.resize(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    if (!samplePatch(pyramid.levels[l], uv, l, &out->levels[l], patch_size)) {
      out->levels.clear();
      return false;
    }
  }
  return true;
}

}  // namespace omnilivo
