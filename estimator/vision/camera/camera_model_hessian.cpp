#include "estimator/vision/camera/camera_model_hessian.h"

#include <cmath>

namespace omnilivo {
namespace {

using Mat23 = Eigen::Matrix<double, 2, 3>;

// J_d = d x_d / d (x, y) and its derivatives d J_d / d x, d J_d / d y (pinhole_radtan.h).
void radtanDistortionHessian(const std::array<double, 4>& k, double x, double y, Eigen::Matrix2d* J,
                             Eigen::Matrix2d* dJ_dx, Eigen::Matrix2d* dJ_dy) {
  const double k1 = k[0], k2 = k[1], p1 = k[2], p2 = k[3];
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + k2 * r2);
  const double g = k1 + 2.0 * k2 * r2;  // d radial / d r^2
  const double cross = 2.0 * x * y * g + 2.0 * p1 * x + 2.0 * p2 * y;
  *J << radial + 2.0 * x * x * g + 2.0 * p1 * y + 6.0 * p2 * x, cross, cross,
      radial + 2.0 * y * y * g + 6.0 * p1 * y + 2.0 * p2 * x;
  // d g / d x = 4 k2 x, d radial / d x = 2 x g (same in y).
  const double d00_dx = 6.0 * x * g + 8.0 * k2 * x * x * x + 6.0 * p2;
  const double d00_dy = 2.0 * y * g + 8.0 * k2 * x * x * y + 2.0 * p1;  // = d01_dx
  const double d01_dy = 2.0 * x * g + 8.0 * k2 * x * y * y + 2.0 * p2;  // = d11_dx
  const double d11_dy = 6.0 * y * g + 8.0 * k2 * y * y * y + 6.0 * p1;
  *dJ_dx << d00_dx, d00_dy, d00_dy, d01_dy;
  *dJ_dy << d00_dy, d01_dy, d01_dy, d11_dy;
}

// Same for pinhole-equidistant (pinhole_equidistant.h): x_d = s(r) v with v = (x, y),
// s = theta_d(atan r) / r, so J_d = s I + a v v^T with a = s'(r) / r, and
//   d J_d / d v_n = s' (v_n / r) I + a' (v_n / r) v v^T + a (e_n v^T + v e_n^T).
// Below r = 1e-3 s' and a come from the series s = 1 + c2 r^2 + c4 r^4 (no cancellation);
// below 1e-8 project() uses s = 1, J_d = I, and so does this.
void equidistantDistortionHessian(const std::array<double, 4>& k, double x, double y,
                                  Eigen::Matrix2d* J, Eigen::Matrix2d* dJ_dx,
                                  Eigen::Matrix2d* dJ_dy) {
  const double k1 = k[0], k2 = k[1], k3 = k[2], k4 = k[3];
  const Eigen::Vector2d v(x, y);
  const double r = v.norm();
  constexpr double kSmallR = 1e-8;  // as PinholeEquidistantCamera::distortPoint
  if (!(r > kSmallR)) {
    J->setIdentity();
    dJ_dx->setZero();
    dJ_dy->setZero();
    return;
  }
  const double theta = std::atan(r);
  const double t2 = theta * theta;
  const double theta_d = theta * (1.0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * k4))));
  const double s = theta_d / r;
  double ds_dr, a, da_dr;
  if (r < 1e-3) {
    const double c2 = k1 - 1.0 / 3.0, c4 = 0.2 - k1 + k2;
    ds_dr = 2.0 * c2 * r + 4.0 * c4 * r * r * r;
    a = 2.0 * c2 + 4.0 * c4 * r * r;
    da_dr = 8.0 * c4 * r;
  } else {
    const double d1 = 1.0 + t2 * (3.0 * k1 + t2 * (5.0 * k2 + t2 * (7.0 * k3 + t2 * 9.0 * k4)));
    const double d2 = theta * (6.0 * k1 + t2 * (20.0 * k2 + t2 * (42.0 * k3 + t2 * 72.0 * k4)));
    const double q = 1.0 / (1.0 + r * r);                 // d theta / d r
    const double f1 = d1 * q;                             // d theta_d / d r
    const double f2 = d2 * q * q - d1 * 2.0 * r * q * q;  // d^2 theta_d / d r^2
    ds_dr = (f1 - s) / r;
    a = ds_dr / r;
    const double d2s_dr2 = (f2 - 2.0 * ds_dr) / r;
    da_dr = (d2s_dr2 - a) / r;
  }
  const Eigen::Matrix2d vvT = v * v.transpose();
  *J = s * Eigen::Matrix2d::Identity() + a * vvT;
  for (int n = 0; n < 2; ++n) {
    const double w = v(n) / r;
    Eigen::Matrix2d E_n = Eigen::Matrix2d::Zero();  // e_n v^T + v e_n^T
    E_n.row(n) += v.transpose();
    E_n.col(n) += v;
    const Eigen::Matrix2d d = ds_dr * w * Eigen::Matrix2d::Identity() + da_dr * w * vvT + a * E_n;
    *(n == 0 ? dJ_dx : dJ_dy) = d;
  }
}

}  // namespace

bool projectionHessian(const CameraModel& camera, const Eigen::Vector3d& p_c,
                       std::array<Mat23, 3>* dJ_dp) {
  if (!p_c.allFinite() || p_c.z() < CameraModel::kMinDepth) return false;
  const CameraCalib& calib = camera.calib();
  const double z_inv = 1.0 / p_c.z();
  const double x = p_c.x() * z_inv, y = p_c.y() * z_inv;
  Mat23 J_n;  // d (x, y) / d p_c
  J_n << z_inv, 0.0, -x * z_inv, 0.0, z_inv, -y * z_inv;
  // d J_n / d p_k.
  const double z2 = z_inv * z_inv;
  std::array<Mat23, 3> dJn;
  dJn[0] << 0.0, 0.0, -z2, 0.0, 0.0, 0.0;
  dJn[1] << 0.0, 0.0, 0.0, 0.0, 0.0, -z2;
  dJn[2] << -z2, 0.0, 2.0 * x * z2, 0.0, -z2, 2.0 * y * z2;
  Eigen::Matrix2d J_d, dJd_dx, dJd_dy;
  switch (calib.model) {
    case CameraModelType::kPinholeRadtan:
      radtanDistortionHessian(calib.distortion, x, y, &J_d, &dJd_dx, &dJd_dy);
      break;
    case CameraModelType::kPinholeEquidistant:
      equidistantDistortionHessian(calib.distortion, x, y, &J_d, &dJd_dx, &dJd_dy);
      break;
    default:
      return false;
  }
  const Eigen::DiagonalMatrix<double, 2> F(calib.fx, calib.fy);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Matrix2d dJd = dJd_dx * J_n(0, k) + dJd_dy * J_n(1, k);
    (*dJ_dp)[k] = F * (dJd * J_n + J_d * dJn[k]);
  }
  return true;
}

}  // namespace omnilivo
