#include "estimator/vision/camera/pinhole_camera.h"

namespace omnilivo {

PinholeCamera::PinholeCamera(const CameraCalib& calib)
    : CameraModel(calib), fx_(calib.fx), fy_(calib.fy), cx_(calib.cx), cy_(calib.cy) {}

ProjectionStatus PinholeCamera::project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                                        Eigen::Matrix<double, 2, 3>* J_uv_p, double border) const {
  if (!p_c.allFinite()) return ProjectionStatus::kInvalid;
  if (p_c.z() < kMinDepth) return ProjectionStatus::kBehind;
  const double z_inv = 1.0 / p_c.z();
  const Eigen::Vector2d xy(p_c.x() * z_inv, p_c.y() * z_inv);
  Eigen::Vector2d xd;
  Eigen::Matrix2d J_uv_xy;
  if (!distortPoint(p_c, xy, &xd, J_uv_p != nullptr ? &J_uv_xy : nullptr)) {
    return ProjectionStatus::kInvalid;
  }
  *uv = Eigen::Vector2d(fx_ * xd.x() + cx_, fy_ * xd.y() + cy_);
  if (J_uv_p != nullptr) {
    Eigen::Matrix<double, 2, 3> J_xy_p;
    J_xy_p << z_inv, 0.0, -xy.x() * z_inv, 0.0, z_inv, -xy.y() * z_inv;
    *J_uv_p = J_uv_xy * J_xy_p;
  }
  return boundsStatus(*uv, border);
}

bool PinholeCamera::unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_c) const {
  if (!uv.allFinite()) return false;
  const Eigen::Vector2d xd((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
  return bearingOf(xd, bearing_c);
}

}  // namespace omnilivo
