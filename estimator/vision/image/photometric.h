#pragma once
// Photometric model of one camera: vignetting V(r^2) (Eq. 6), vignetting normalisation
// I' = V * I (Eq. 5, exactly as the paper writes it) and inverse exposure tau = 1 / t.
// Image formation (simulator) is its inverse: I = clamp(t * B / V + noise), so that
// tau * I' = B for radiance B when nothing clips.

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"

namespace omnilivo {

/// How r in Eq. (6) is normalised (CameraCalib::vignetting_norm).
enum class VignettingNorm {
  kHalfDiagonal,  // "half_diagonal": |uv - (cx,cy)| / (0.5 * sqrt(width^2 + height^2))
  kFocal,         // "focal": |((u-cx)/fx, (v-cy)/fy)|
};

/// Parses "half_diagonal" / "focal"; an error naming the value otherwise.
Result<VignettingNorm> parseVignettingNorm(const std::string& name);

/// Eq. (6): V(r^2) = 1 + b1 r^2 + b2 r^4 + b3 r^6.
inline double vignettingPolynomial(const std::array<double, 3>& beta, double r2) {
  return 1.0 + r2 * (beta[0] + r2 * (beta[1] + r2 * beta[2]));
}

class VignettingModel {
 public:
  /// Fails (naming camera and value) for an unknown vignetting_norm or unusable size/focal.
  static Result<VignettingModel> create(const CameraCalib& calib);

  /// Normalised r^2 at pixel uv (see VignettingNorm).
  double radiusSquared(const Eigen::Vector2d& uv) const;
  /// V(r^2(uv)), Eq. (6).
  double value(const Eigen::Vector2d& uv) const {
    return vignettingPolynomial(beta_, radiusSquared(uv));
  }
  /// Eq. (5): I' = V * I.
  double normalise(double raw, const Eigen::Vector2d& uv) const { return value(uv) * raw; }
  /// V at every integer pixel: CV_32FC1, height x width, so that I'(u,v) = map(v,u) * I(u,v).
  cv::Mat map() const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  VignettingModel() = default;

  std::array<double, 3> beta_{0, 0, 0};
  VignettingNorm norm_ = VignettingNorm::kHalfDiagonal;
  double cx_ = 0, cy_ = 0, scale_u_ = 1, scale_v_ = 1;  // r^2 = (su du)^2 + (sv dv)^2
  int width_ = 0, height_ = 0;
};

/// tau = 1 / exposure time (the state's per-camera inverse exposure).
inline double inverseExposure(double exposure_time_s) { return 1.0 / exposure_time_s; }

/// Simulator image formation: clamp(t * B / V + noise, 0, max_value) (not rounded).
double formIntensity(double radiance, double exposure_time_s, double vignetting, double noise = 0.0,
                     double max_value = 255.0);
/// The same, rounded to the nearest 8-bit value.
uint8_t formPixel(double radiance, double exposure_time_s, double vignetting, double noise = 0.0);

/// The whole normalised image V * I as CV_32FC1 (raw CV_8UC1 or CV_32FC1 of the map's size).
/// Empty Mat for mismatched sizes or types.
cv::Mat normaliseImage(const cv::Mat& raw, const cv::Mat& vignetting_map);
/// The same into *out (its buffer reused when it has the size and type and is not shared with
/// another Mat header; else a new one). False (out untouched) where the above gives an empty Mat.
bool normaliseImage(const cv::Mat& raw, const cv::Mat& vignetting_map, cv::Mat* out);

/// Bilinear sample of the normalised image I' = V * I at uv and its gradient dI'/duv (the
/// interpolant of the corner values map*raw, as if normaliseImage had been called). False outside
/// [0, cols-1] x [0, rows-1], for mismatched sizes or unsupported types (raw CV_8UC1/CV_32FC1,
/// map CV_32FC1).
bool interpolateNormalised(const cv::Mat& raw, const cv::Mat& vignetting_map,
                           const Eigen::Vector2d& uv, double* value,
                           Eigen::RowVector2d* d_value_d_uv = nullptr);

}  // namespace omnilivo
