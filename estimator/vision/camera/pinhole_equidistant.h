#pragma once
// Kalibr "pinhole-equi" fisheye model (same as OpenCV's cv::fisheye):
//   x = X/Z, y = Y/Z, r = |(x, y)|, theta = atan(r),
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//   (x_d, y_d) = (theta_d / r) (x, y),  u = fx x_d + cx,  v = fy y_d + cy.
// Used for theta in [0, theta_max): theta_max is where d theta_d / d theta first drops to
// kMinSlope (the fold, where undistortion is ill conditioned), or just below 90 degrees since only
// z > 0 is projected; beyond it a point is kInvalid.

#include "estimator/vision/camera/pinhole_camera.h"

namespace omnilivo {

class PinholeEquidistantCamera final : public PinholeCamera {
 public:
  static constexpr double kMinSlope = 0.05;

  explicit PinholeEquidistantCamera(const CameraCalib& calib);

  /// Incidence angle (rad) up to which the model is used.
  double maxTheta() const { return theta_max_; }

 private:
  bool distortPoint(const Eigen::Vector3d& p_c, const Eigen::Vector2d& xy, Eigen::Vector2d* xd,
                    Eigen::Matrix2d* J_uv_xy) const override;
  /// Safeguarded Newton on theta_d(theta) = |xd| over [0, maxTheta()).
  bool bearingOf(const Eigen::Vector2d& xd, Eigen::Vector3d* bearing_c) const override;
  /// theta_d(theta); d_theta_d (optional) = d theta_d / d theta.
  double distortTheta(double theta, double* d_theta_d = nullptr) const;

  double k1_, k2_, k3_, k4_;
  double theta_max_;
};

}  // namespace omnilivo
