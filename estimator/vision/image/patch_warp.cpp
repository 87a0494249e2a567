#include "estimator/vision/image/patch_warp.h"

#include <cmath>

#include <Eigen/LU>

#include "estimator/vision/image/interpolation.h"

namespace omnilivo {
namespace {

// Fills patch with image samples at centre + M * o for every patch offset o; false if any is out.
bool sampleAffine(const cv::Mat& image, const Eigen::Vector2d& centre, const Eigen::Matrix2d& M,
                  std::vector<float>* patch, int patch_size) {
  if (patch_size <= 0) {
    patch->clear();
    return false;
  }
  patch->assign(static_cast<size_t>(patch_size) * patch_size, 0.f);
  const int half = patch_size / 2;
  bool all_inside = true;
  for (int y = 0; y < patch_size; ++y) {
    for (int x = 0; x < patch_size; ++x) {
      const Eigen::Vector2d uv = centre + M * Eigen::Vector2d(x - half, y - half);
      double value;
      if (interpolateBilinear(image, uv, &value)) {
        (*patch)[y * patch_size + x] = static_cast<float>(value);
      } else {
        all_inside = false;
      }
    }
  }
  return all_inside;
}

}  // namespace

bool samplePatch(const cv::Mat& image, const Eigen::Vector2d& uv, int level,
                 std::vector<float>* patch, int patch_size) {
  return sampleAffine(image, uv * std::ldexp(1.0, -level), Eigen::Matrix2d::Identity(), patch,
                      patch_size);
}

bool warpPatchAffine(const Eigen::Matrix2d& A_j_i, const cv::Mat& image_i,
                     const Eigen::Vector2d& uv_i, int level_i, int search_level,
                     std::vector<float>* patch, int patch_size) {
  const double det = A_j_i.determinant();
  if (!std::isfinite(det) || std::abs(det) < 1e-12) {
    patch->assign(static_cast<size_t>(patch_size) * patch_size, 0.f);
    return false;
  }
  const Eigen::Matrix2d A_i_j = A_j_i.inverse() * std::ldexp(1.0, search_level);
  return sampleAffine(image_i, uv_i * std::ldexp(1.0, -level_i), A_i_j, patch, patch_size);
}

}  // namespace omnilivo
