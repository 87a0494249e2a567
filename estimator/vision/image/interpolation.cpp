#include "estimator/vision/image/interpolation.h"

namespace omnilivo {
namespace {

template <typename T>
double sampleTyped(const cv::Mat& image, int u0, int v0, double fu, double fv,
                   Eigen::RowVector2d* grad) {
  const T* row0 = image.ptr<T>(v0);
  const T* row1 = image.ptr<T>(v0 + 1);
  return bilinearBlend(row0[u0], row0[u0 + 1], row1[u0], row1[u0 + 1], fu, fv, grad);
}

}  // namespace

bool interpolateBilinear(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                         Eigen::RowVector2d* d_value_d_uv) {
  int u0, v0;
  double fu, fv;
  if (!bilinearCell(uv, image.cols, image.rows, &u0, &v0, &fu, &fv)) return false;
  if (image.type() == CV_16FC1) {  // the stored warp windows (visual_point.h)
    *value = sampleTyped<cv::float16_t>(image, u0, v0, fu, fv, d_value_d_uv);
    return true;
  }
  return dispatchPixelType(image.type(), [&](auto pixel) {
    using T = typename decltype(pixel)::Type;
    *value = sampleTyped<T>(image, u0, v0, fu, fv, d_value_d_uv);
  });
}

}  // namespace omnilivo
