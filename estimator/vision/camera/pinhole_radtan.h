#pragma once
// Pinhole camera with radial-tangential distortion (OpenCV / Kalibr "pinhole-radtan"):
//   x = X/Z, y = Y/Z, r^2 = x^2 + y^2, radial = 1 + k1 r^2 + k2 r^4,
//   x_d = x radial + 2 p1 x y + p2 (r^2 + 2 x^2),  y_d = y radial + p1 (r^2 + 2 y^2) + 2 p2 x y,
//   u = fx x_d + cx,  v = fy y_d + cy.
// The model is used only where the radial map r -> r * radial(r) is increasing with slope at least
// kMinRadialSlope (below its first fold, where undistortion is well conditioned); points beyond
// would alias onto valid pixels and are kInvalid. Tangential terms are small and ignored there.

#include "estimator/vision/camera/pinhole_camera.h"

namespace omnilivo {

class PinholeRadtanCamera final : public PinholeCamera {
 public:
  static constexpr double kMinRadialSlope = 0.05;

  explicit PinholeRadtanCamera(const CameraCalib& calib);

  /// Distorts normalised coordinates xy; J (optional) = d x_d / d xy.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J = nullptr) const;
  /// Largest r^2 (normalised, undistorted) the model is used at (infinity when it never folds).
  double maxRadiusSquared() const { return r2_max_; }

 private:
  bool distortPoint(const Eigen::Vector3d& p_c, const Eigen::Vector2d& xy, Eigen::Vector2d* xd,
                    Eigen::Matrix2d* J_uv_xy) const override;
  /// Damped Newton on distort(xy) = xd inside the disc r^2 <= maxRadiusSquared().
  bool bearingOf(const Eigen::Vector2d& xd, Eigen::Vector3d* bearing_c) const override;

  double k1_, k2_, p1_, p2_;
  double r2_max_;
};

}  // namespace omnilivo
