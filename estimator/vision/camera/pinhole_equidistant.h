#pragma once
// Kalibr "pinhole-equi" fisheye model (same as OpenCV's cv::fisheye):
//   x = X/Z, y = Y/Z, r = |(x, y)|, theta = atan(r),
//   theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//   (x_d, y_d) = (theta_d / r) (x, y),  u = fx x_d + cx,  v = fy y_d + cy.
// Used for theta in [0, theta_max): theta_max is where d theta_d / d theta first drops to
// kMinSlope (the fold, where undistortion is ill conditioned), or just below 90 degrees since only
// z > 0 is projected; beyond it a point is kInvalid.

#include "estimator/vision/camera/camera_model.h"

namespace omnilivo {

class PinholeEquidistantCamera final : public CameraModel {
 public:
  static constexpr double kMinSlope = 0.05;

  explicit PinholeEquidistantCamera(const CameraCalib& calib);

  ProjectionStatus project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                           Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr,
                           double border = 0.0) const override;
  bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_c) const override;

  /// Incidence angle (rad) up to which the model is used.
  double maxTheta() const { return theta_max_; }

 private:
  double distortTheta(double theta, double* d_theta_d = nullptr) const;

  double fx_, fy_, cx_, cy_, k1_, k2_, k3_, k4_;
  double theta_max_;
};

}  // namespace omnilivo
