#include "estimator/vision/camera/pinhole_equidistant.h"

#include <algorithm>
#include <cmath>

namespace omnilivo {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

}  // namespace

PinholeEquidistantCamera::PinholeEquidistantCamera(const CameraCalib& calib)
    : PinholeCamera(calib),
      k1_(calib.distortion[0]),
      k2_(calib.distortion[1]),
      k3_(calib.distortion[2]),
      k4_(calib.distortion[3]),
      theta_max_(kHalfPi - 1e-9) {
  // First theta in (0, pi/2) where d theta_d / d theta <= kMinSlope: coarse scan, then bisection.
  constexpr int kSteps = 2000;
  for (int i = 1; i <= kSteps; ++i) {
    const double theta = theta_max_ * i / kSteps;
    double d;
    distortTheta(theta, &d);
    if (!(d > kMinSlope)) {
      double lo = theta_max_ * (i - 1) / kSteps, hi = theta;
      for (int b = 0; b < 60; ++b) {
        const double mid = 0.5 * (lo + hi);
        distortTheta(mid, &d);
        (d > kMinSlope ? lo : hi) = mid;
      }
      theta_max_ = lo;
      break;
    }
  }
}

double PinholeEquidistantCamera::distortTheta(double theta, double* d_theta_d) const {
  const double t2 = theta * theta;
  const double poly = 1.0 + t2 * (k1_ + t2 * (k2_ + t2 * (k3_ + t2 * k4_)));
  if (d_theta_d != nullptr) {
    *d_theta_d = 1.0 + t2 * (3.0 * k1_ + t2 * (5.0 * k2_ + t2 * (7.0 * k3_ + t2 * 9.0 * k4_)));
  }
  return theta * poly;
}

bool PinholeEquidistantCamera::distortPoint(const Eigen::Vector3d& p_c, const Eigen::Vector2d& xy,
                                            Eigen::Vector2d* xd, Eigen::Matrix2d* J_uv_xy) const {
  const double r = xy.norm();
  const double theta = std::atan2(std::hypot(p_c.x(), p_c.y()), p_c.z());
  if (!(theta < theta_max_)) return false;
  double d_theta_d = 1.0;
  const double theta_d = distortTheta(theta, &d_theta_d);
  // s = theta_d / r -> 1 as r -> 0 (its derivative is O(r) and negligible below 1e-8).
  constexpr double kSmallR = 1e-8;
  const double s = r > kSmallR ? theta_d / r : 1.0;
  *xd = s * xy;
  if (J_uv_xy != nullptr) {
    Eigen::Matrix2d J_xd_xy = s * Eigen::Matrix2d::Identity();
    if (r > kSmallR) {
      const double ds_dr = (d_theta_d / (1.0 + r * r) - s) / r;
      J_xd_xy += (ds_dr / r) * xy * xy.transpose();
    }
    *J_uv_xy = Eigen::Vector2d(fx(), fy()).asDiagonal() * J_xd_xy;
  }
  return true;
}

bool PinholeEquidistantCamera::bearingOf(const Eigen::Vector2d& xd,
                                         Eigen::Vector3d* bearing_c) const {
  const double theta_d = xd.norm();
  if (theta_d < 1e-15) {
    *bearing_c = Eigen::Vector3d(xd.x(), xd.y(), 1.0).normalized();
    return true;
  }
  if (!(theta_d < distortTheta(theta_max_))) return false;
  // Safeguarded Newton on theta_d(theta) = theta_d over the bracket [0, theta_max): the map is
  // increasing there, so the root is unique and bisection takes over when Newton leaves it.
  double lo = 0.0, hi = theta_max_;
  double theta = std::min(theta_d, theta_max_);
  constexpr int kMaxIterations = 100;
  bool converged = false;
  for (int it = 0; it < kMaxIterations; ++it) {
    double d;
    const double f = distortTheta(theta, &d) - theta_d;
    if (std::abs(f) <= 1e-15 * std::max(1.0, theta_d)) {
      converged = true;
      break;
    }
    (f > 0.0 ? hi : lo) = theta;
    double next = theta - f / d;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    if (std::abs(next - theta) <= 1e-16 * std::max(1.0, theta)) {
      theta = next;
      converged = true;
      break;
    }
    theta = next;
  }
  if (!converged) {
    double d;
    converged = std::abs(distortTheta(theta, &d) - theta_d) <= 1e-12 * std::max(1.0, theta_d);
  }
  if (!converged) return false;
  const double sin_theta = std::sin(theta);
  *bearing_c =
      Eigen::Vector3d(sin_theta * xd.x() / theta_d, sin_theta * xd.y() / theta_d, std::cos(theta));
  return true;
}

}  // namespace omnilivo
