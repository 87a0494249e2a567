#pragma once
// Bilinear image sampling with its gradient d I / d uv, for photometric residual Jacobians
// (Eq. 9-10). uv = (column, row), pixel centres at integers. Single-channel CV_8UC1 or CV_32FC1.

#include <algorithm>
#include <cstdint>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace omnilivo {

/// The pixel type of a single-channel image, as a tag for dispatchPixelType's functor.
template <typename T>
struct PixelTag {
  using Type = T;
};

/// Calls f(PixelTag<T>{}) with the pixel type T of a CV_8UC1 (uint8_t) or CV_32FC1 (float)
/// image; false (f not called) for any other type.
template <typename F>
bool dispatchPixelType(int cv_type, F&& f) {
  switch (cv_type) {
    case CV_8UC1:
      f(PixelTag<uint8_t>{});
      return true;
    case CV_32FC1:
      f(PixelTag<float>{});
      return true;
    default:
      return false;
  }
}

/// Integer cell and fractions of uv: fills (u0, v0) with 0 <= u0 <= cols-2 (same for v) and
/// (fu, fv) in [0, 1]. False unless 0 <= u <= cols-1 and 0 <= v <= rows-1 (and size >= 2x2).
inline bool bilinearCell(const Eigen::Vector2d& uv, int cols, int rows, int* u0, int* v0,
                         double* fu, double* fv) {
  if (cols < 2 || rows < 2) return false;
  const double u = uv.x(), v = uv.y();
  if (!(u >= 0.0 && v >= 0.0 && u <= cols - 1 && v <= rows - 1)) return false;  // also NaN
  *u0 = std::min(static_cast<int>(u), cols - 2);  // u >= 0: truncation is floor
  *v0 = std::min(static_cast<int>(v), rows - 2);
  *fu = u - *u0;
  *fv = v - *v0;
  return true;
}

/// Bilinear blend of the cell corners c00 = I(u0,v0), c10 = I(u0+1,v0), c01 = I(u0,v0+1),
/// c11 = I(u0+1,v0+1); grad (optional) is the exact derivative of the interpolant in the cell.
inline double bilinearBlend(double c00, double c10, double c01, double c11, double fu, double fv,
                            Eigen::RowVector2d* grad) {
  const double top = c00 + fu * (c10 - c00);
  const double bottom = c01 + fu * (c11 - c01);
  if (grad != nullptr) {
    (*grad)(0) = (1.0 - fv) * (c10 - c00) + fv * (c11 - c01);
    (*grad)(1) = bottom - top;
  }
  return top + fv * (bottom - top);
}

/// interpolateBilinear for an image known to hold pixels of type T (float: CV_32FC1;
/// cv::float16_t: CV_16FC1, the stored warp windows), with no type dispatch (inlined in the
/// photometric residual's inner loop). Same values and gradient.
template <typename T>
inline bool interpolateBilinearAs(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                                  Eigen::RowVector2d* d_value_d_uv) {
  int u0, v0;
  double fu, fv;
  if (!bilinearCell(uv, image.cols, image.rows, &u0, &v0, &fu, &fv)) return false;
  const T* row0 = image.ptr<T>(v0) + u0;
  const T* row1 = image.ptr<T>(v0 + 1) + u0;
  *value = bilinearBlend(row0[0], row0[1], row1[0], row1[1], fu, fv, d_value_d_uv);
  return true;
}

inline bool interpolateBilinear32f(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                                   Eigen::RowVector2d* d_value_d_uv) {
  return interpolateBilinearAs<float>(image, uv, value, d_value_d_uv);
}
inline bool interpolateBilinear16f(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                                   Eigen::RowVector2d* d_value_d_uv) {
  return interpolateBilinearAs<cv::float16_t>(image, uv, value, d_value_d_uv);
}

/// Samples image (CV_8UC1, CV_16FC1 or CV_32FC1) at uv. False (outputs untouched) outside
/// [0, cols-1] x [0, rows-1] or for an unsupported type. d_value_d_uv (optional) = [dI/du, dI/dv]
/// of the bilinear interpolant.
bool interpolateBilinear(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                         Eigen::RowVector2d* d_value_d_uv = nullptr);

}  // namespace omnilivo
