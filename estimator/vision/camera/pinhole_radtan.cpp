#include "estimator/vision/camera/pinhole_radtan.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace omnilivo {
namespace {

// Smallest s = r^2 > 0 where d(r * radial)/dr = 1 + 3 k1 s + 5 k2 s^2 drops to kMinRadialSlope.
double firstFoldRadiusSquared(double k1, double k2) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double a = 5.0 * k2, b = 3.0 * k1, c = 1.0 - PinholeRadtanCamera::kMinRadialSlope;
  if (std::abs(a) < 1e-15) return b < 0.0 ? -c / b : kInf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return kInf;  // a > 0 here: slope always above the threshold
  const double sq = std::sqrt(disc);
  double best = kInf;
  for (double s : {(-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)}) {
    if (s > 0.0 && s < best) best = s;
  }
  return best;
}

}  // namespace

PinholeRadtanCamera::PinholeRadtanCamera(const CameraCalib& calib)
    : PinholeCamera(calib),
      k1_(calib.distortion[0]),
      k2_(calib.distortion[1]),
      p1_(calib.distortion[2]),
      p2_(calib.distortion[3]),
      r2_max_(firstFoldRadiusSquared(calib.distortion[0], calib.distortion[1])) {}

Eigen::Vector2d PinholeRadtanCamera::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d* J) const {
  const double x = xy.x(), y = xy.y();
  const double x2 = x * x, y2 = y * y, xy2 = 2.0 * x * y, r2 = x2 + y2;
  const double radial = 1.0 + r2 * (k1_ + k2_ * r2);
  const Eigen::Vector2d xd(x * radial + p1_ * xy2 + p2_ * (r2 + 2.0 * x2),
                           y * radial + p1_ * (r2 + 2.0 * y2) + p2_ * xy2);
  if (J != nullptr) {
    const double dradial_dr2 = k1_ + 2.0 * k2_ * r2;  // d radial / d r^2; d r^2/dx = 2x
    (*J)(0, 0) = radial + 2.0 * x2 * dradial_dr2 + 2.0 * p1_ * y + 6.0 * p2_ * x;
    (*J)(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1_ * x + 2.0 * p2_ * y;
    (*J)(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1_ * x + 2.0 * p2_ * y;
    (*J)(1, 1) = radial + 2.0 * y2 * dradial_dr2 + 6.0 * p1_ * y + 2.0 * p2_ * x;
  }
  return xd;
}

bool PinholeRadtanCamera::distortPoint(const Eigen::Vector3d& /*p_c*/, const Eigen::Vector2d& xy,
                                       Eigen::Vector2d* xd, Eigen::Matrix2d* J_uv_xy) const {
  if (!(xy.squaredNorm() <= r2_max_)) return false;
  Eigen::Matrix2d J_xd_xy;
  *xd = distort(xy, J_uv_xy != nullptr ? &J_xd_xy : nullptr);
  if (J_uv_xy != nullptr) {
    const Eigen::Matrix2d J_uv_xd = Eigen::Vector2d(fx(), fy()).asDiagonal();
    *J_uv_xy = J_uv_xd * J_xd_xy;
  }
  return true;
}

bool PinholeRadtanCamera::bearingOf(const Eigen::Vector2d& xd, Eigen::Vector3d* bearing_c) const {
  const double tol = 1e-14 * std::max(1.0, xd.norm());
  // Damped Newton on distort(xy) = xd, kept inside the unfolded disc r^2 <= r2_max_.
  Eigen::Vector2d xy = xd;
  auto clampToDomain = [this](Eigen::Vector2d* p) {
    const double n2 = p->squaredNorm();
    if (n2 > r2_max_) *p *= std::sqrt(r2_max_ / n2) * (1.0 - 1e-12);
  };
  clampToDomain(&xy);
  Eigen::Matrix2d J;
  Eigen::Vector2d f = distort(xy, &J) - xd;
  constexpr int kMaxIterations = 50;
  for (int it = 0; it < kMaxIterations && f.norm() > tol; ++it) {
    const double det = J.determinant();
    if (!(std::abs(det) > 1e-12)) return false;
    const Eigen::Vector2d step = J.inverse() * f;
    double alpha = 1.0;
    bool improved = false;
    for (int ls = 0; ls < 30; ++ls, alpha *= 0.5) {
      Eigen::Vector2d candidate = xy - alpha * step;
      clampToDomain(&candidate);
      Eigen::Matrix2d J_c;
      const Eigen::Vector2d f_c = distort(candidate, &J_c) - xd;
      if (f_c.norm() < f.norm()) {
        xy = candidate, f = f_c, J = J_c;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  if (!(f.norm() <= 1e-10 * std::max(1.0, xd.norm()))) return false;
  if (!(xy.squaredNorm() <= r2_max_) || J.determinant() <= 0.0) return false;
  *bearing_c = Eigen::Vector3d(xy.x(), xy.y(), 1.0).normalized();
  return true;
}

}  // namespace omnilivo
