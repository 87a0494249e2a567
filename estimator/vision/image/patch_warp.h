#pragma once
// Photometric patches: direct sampling in the current camera and affine warping of a reference
// patch into the current camera's frame (Eq. 10's W_H). Layout (FAST-LIVO2's): patch_size^2
// samples, row-major; sample (x, y) lies at offset o = (x - patch_size/2, y - patch_size/2) pixels
// of the sampled pyramid level from the patch centre, e.g. -4..3 for the default size 8.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace omnilivo {

constexpr int kDefaultPatchSize = 8;

/// Samples `image` (pyramid level `level`, i.e. level-0 size / 2^level; CV_8UC1 or CV_32FC1)
/// bilinearly around uv (level-0 pixels) at uv / 2^level + o. Samples outside the image are 0 and
/// make the result false. patch is resized to patch_size^2.
bool samplePatch(const cv::Mat& image, const Eigen::Vector2d& uv, int level,
                 std::vector<float>* patch, int patch_size = kDefaultPatchSize);

/// Warps the reference patch at uv_i (level-0 pixels) of image_i (pyramid level level_i) into
/// camera j's frame with A_j_i (affineWarp(..., level_i, ...)): sample (x, y) reads image_i at
/// uv_i / 2^level_i + A_j_i^-1 (o 2^search_level), so that the result lines up with
/// samplePatch(image_j at level search_level, uv_j, search_level). Out-of-image samples are 0 and
/// make the result false; false (patch zeroed) for a singular A_j_i.
bool warpPatchAffine(const Eigen::Matrix2d& A_j_i, const cv::Mat& image_i,
                     const Eigen::Vector2d& uv_i, int level_i, int search_level,
                     std::vector<float>* patch, int patch_size = kDefaultPatchSize);

}  // namespace omnilivo
