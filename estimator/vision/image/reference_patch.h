#pragma once
// Normalised image pyramids and the multi-level patch of an observation (Eq. 5, Eq. 18's
// P_j^(k)). Level 0 is the vignetting-normalised image I' = V * I (CV_32FC1); level l + 1 is
// cv::pyrDown(level l), so level-l pixel k sits at level-0 position k 2^l (patch_warp.h's
// convention). Patches hold I' (not multiplied by tau) in patch_warp.h's row-major layout.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimator/core/status.h"
#include "estimator/vision/image/patch_warp.h"

namespace omnilivo {

/// One frame of one camera, normalised: levels[l] is CV_32FC1 of size ceil(size_0 / 2^l).
struct ImagePyramid {
  std::vector<cv::Mat> levels;
  int numLevels() const { return static_cast<int>(levels.size()); }
};

/// Builds `num_levels` levels from an already normalised CV_32FC1 image (level 0 is shared, not
/// copied). Fails, naming the problem, for num_levels < 1, a wrong type, or a level smaller
/// than 2x2.
Result<ImagePyramid> buildPyramid(const cv::Mat& normalised, int num_levels);

/// Eq. (5) then pyrDown: level 0 = normaliseImage(raw, vignetting_map) (photometric.h). Fails
/// for mismatched sizes or types (raw CV_8UC1/CV_32FC1, map CV_32FC1) and as buildPyramid.
Result<ImagePyramid> buildNormalisedPyramid(const cv::Mat& raw, const cv::Mat& vignetting_map,
                                            int num_levels);
/// The same into *pyramid, reusing its level buffers where they have the sizes and are not
/// shared (a camera's pyramid of the previous frame: no new full-size allocation per frame).
/// On failure *pyramid is left with no levels.
Status buildNormalisedPyramid(const cv::Mat& raw, const cv::Mat& vignetting_map, int num_levels,
                              ImagePyramid* pyramid);

/// The patch pyramid of one observation: levels[l] has patch_size^2 samples of pyramid level l
/// around uv / 2^l (uv in level-0 pixels).
struct PatchPyramid {
  int patch_size = kDefaultPatchSize;
  std::vector<std::vector<float>> levels;
  int numLevels() const { return static_cast<int>(levels.size()); }
};

/// True when, on every level l < num_levels, all samples uv / 2^l + o of a patch_size patch lie
/// in [border, cols_l - 1 - border] x [border, rows_l - 1 - border] (level-l pixels). False for
/// num_levels beyond the pyramid, num_levels < 1, patch_size < 1 or a non-finite uv.
bool patchFits(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, int patch_size,
               int num_levels, double border = 0.0);

/// Samples the patch pyramid of an observation at uv (level 0 pixels). Returns false (out
/// cleared) when patchFits(..., border) fails; never reads outside the images.
bool extractPatchPyramid(const ImagePyramid& pyramid, const Eigen::Vector2d& uv, int patch_size,
                         int num_levels, PatchPyramid* out, double border = 0.0);

}  // namespace omnilivo
