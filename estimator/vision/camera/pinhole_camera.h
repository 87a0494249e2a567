#pragma once
// The pinhole part shared by the lens models: the normalised image plane xy = (X/Z, Y/Z) of a
// point p_c, the lens map xy -> x_d that each model defines (distortion), and the intrinsics
//   u = fx x_d + cx,  v = fy y_d + cy.
// project() and unproject() are here; a model implements only its lens map, its inverse and
// their Jacobians.

#include <Eigen/Core>

#include "estimator/vision/camera/camera_model.h"

namespace omnilivo {

class PinholeCamera : public CameraModel {
 public:
  ProjectionStatus project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                           Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr,
                           double border = 0.0) const final;
  bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_c) const final;

 protected:
  explicit PinholeCamera(const CameraCalib& calib);

  /// The lens map of p_c (z >= kMinDepth, finite) at xy = (X/Z, Y/Z): fills xd; false where the
  /// model is not used (project() then returns kInvalid). J_uv_xy (when given) gets
  /// d uv / d xy = diag(fx, fy) d x_d / d xy.
  virtual bool distortPoint(const Eigen::Vector3d& p_c, const Eigen::Vector2d& xy,
                            Eigen::Vector2d* xd, Eigen::Matrix2d* J_uv_xy) const = 0;
  /// The unit bearing (z > 0) of the distorted normalised coordinates xd; false where the lens
  /// map cannot be inverted.
  virtual bool bearingOf(const Eigen::Vector2d& xd, Eigen::Vector3d* bearing_c) const = 0;

  double fx() const { return fx_; }
  double fy() const { return fy_; }

 private:
  double fx_, fy_, cx_, cy_;
};

}  // namespace omnilivo
