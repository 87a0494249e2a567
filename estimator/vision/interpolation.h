#pragma once
// Bilinear image sampling with its gradient d I / d uv, for photometric residual Jacobians
// (Eq. 9-10). uv = (column, row), pixel centres at integers. Single-channel CV_8UC1 or CV_32FC1.

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace omnilivo {

/// Integer cell and fractions of uv: fills (u0, v0) with 0 <= u0 <= cols-2 (same for v) and
/// (fu, fv) in [0, 1]. False unless 0 <= u <= cols-1 and 0 <= v <= rows-1 (and size >= 2x2).
bool bilinearCell(const Eigen::Vector2d& uv, int cols, int rows, int* u0, int* v0, double* fu,
                  double* fv);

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

/// Samples image at uv. False (outputs untouched) outside [0, cols-1] x [0, rows-1] or for an
/// unsupported type. d_value_d_uv (optional) = [dI/du, dI/dv] of the bilinear interpolant.
bool interpolateBilinear(const cv::Mat& image, const Eigen::Vector2d& uv, double* value,
                         Eigen::RowVector2d* d_value_d_uv = nullptr);

}  // namespace omnilivo
