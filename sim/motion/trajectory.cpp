#include "sim/motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include <Eigen/LU>

#include "estimator/core/math_constants.h"

namespace omnilivo {
namespace {

/// Natural cubic spline through (t_i, y_i), extrapolated linearly beyond the ends.
class NaturalCubic {
 public:
  NaturalCubic(std::vector<double> t, std::vector<double> y)
      : t_(std::move(t)), y_(std::move(y)), m_(t_.size(), 0.0) {
    const size_t n = t_.size();
    if (n < 3) return;
    // Tridiagonal system for the second derivatives m_1..m_{n-2} (m_0 = m_{n-1} = 0).
    std::vector<double> diag(n, 0.0), rhs(n, 0.0), upper(n, 0.0);
    for (size_t i = 1; i + 1 < n; ++i) {
      const double h0 = t_[i] - t_[i - 1], h1 = t_[i + 1] - t_[i];
      diag[i] = 2.0 * (h0 + h1);
      upper[i] = h1;
      rhs[i] = 6.0 * ((y_[i + 1] - y_[i]) / h1 - (y_[i] - y_[i - 1]) / h0);
      if (i > 1) {  // eliminate the sub-diagonal entry h0
        const double w = h0 / diag[i - 1];
        diag[i] -= w * upper[i - 1];
        rhs[i] -= w * rhs[i - 1];
      }
    }
    for (size_t i = n - 2; i >= 1; --i) {
      m_[i] = (rhs[i] - upper[i] * m_[i + 1]) / diag[i];
      if (i == 1) break;
    }
  }

  double operator()(double t) const {
    const size_t n = t_.size();
    if (t <= t_[0]) return y_[0] + slope(0, 0.0) * (t - t_[0]);
    if (t >= t_[n - 1]) return y_[n - 1] + slope(n - 2, 1.0) * (t - t_[n - 1]);
    size_t i = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
    const double h = t_[i + 1] - t_[i];
    const double a = (t_[i + 1] - t) / h, b = (t - t_[i]) / h;
    return a * y_[i] + b * y_[i + 1] +
           ((a * a * a - a) * m_[i] + (b * b * b - b) * m_[i + 1]) * h * h / 6.0;
  }

 private:
  /// dy/dt on interval i at fraction x (0: left end, 1: right end).
  double slope(size_t i, double x) const {
    const double h = t_[i + 1] - t_[i];
    const double a = 1.0 - x, b = x;
    return (y_[i + 1] - y_[i]) / h +
           (-(3.0 * a * a - 1.0) * m_[i] + (3.0 * b * b - 1.0) * m_[i + 1]) * h / 6.0;
  }

  std::vector<double> t_, y_, m_;
};

double unwrap(double angle, double reference) {
  return angle - 2.0 * kPi * std::round((angle - reference) / (2.0 * kPi));
}

std::string waypointError(size_t i, const std::string& what) {
  std::ostringstream os;
  os << "SplineTrajectory: waypoint " << i << ": " << what;
  return os.str();
}

}  // namespace

Eigen::Matrix3d rotationFromYpr(double yaw, double pitch, double roll) {
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cr = std::cos(roll), sr = std::sin(roll);
  Eigen::Matrix3d Rz, Ry, Rx;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  return Rz * Ry * Rx;
}

Eigen::Vector3d yprFromRotation(const Eigen::Matrix3d& R) {
  const double pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
  return Eigen::Vector3d(std::atan2(R(1, 0), R(0, 0)), pitch, std::atan2(R(2, 1), R(2, 2)));
}

Waypoint waypointFromYpr(double t_s, const Eigen::Vector3d& p_w, double yaw, double pitch,
                         double roll) {
  return Waypoint{t_s, p_w, rotationFromYpr(yaw, pitch, roll)};
}

Result<SplineTrajectory> SplineTrajectory::fromWaypoints(const std::vector<Waypoint>& waypoints,
                                                         double knot_dt_s) {
  if (!(knot_dt_s > 0.0) || !std::isfinite(knot_dt_s)) {
    return Error{"SplineTrajectory: knot_dt_s must be positive, got " + std::to_string(knot_dt_s)};
  }
  if (waypoints.size() < 2) {
    return Error{"SplineTrajectory: need at least 2 waypoints, got " +
                 std::to_string(waypoints.size())};
  }
  const size_t n = waypoints.size();
  std::vector<double> t(n);
  std::vector<std::vector<double>> coord(6, std::vector<double>(n));  // x y z yaw pitch roll
  for (size_t i = 0; i < n; ++i) {
    const Waypoint& w = waypoints[i];
    if (!std::isfinite(w.t_s) || !w.p_w.allFinite() || !w.R_w_b.allFinite()) {
      return Error{waypointError(i, "non-finite time, position or rotation")};
    }
    if (i > 0 && !(w.t_s > waypoints[i - 1].t_s)) {
      return Error{waypointError(i, "time " + std::to_string(w.t_s) +
                                        " s is not after the previous waypoint's " +
                                        std::to_string(waypoints[i - 1].t_s) + " s")};
    }
    if ((w.R_w_b.transpose() * w.R_w_b - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
        w.R_w_b.determinant() < 0.0) {
      return Error{waypointError(i, "rotation is not orthonormal")};
    }
    Eigen::Vector3d ypr = yprFromRotation(w.R_w_b);
    if (std::abs(ypr.y()) > 85.0 * kPi / 180.0) {
      return Error{waypointError(
          i, "|pitch| " + std::to_string(ypr.y() * 180.0 / kPi) + " deg exceeds 85 deg")};
    }
    if (i > 0) {
      ypr.x() = unwrap(ypr.x(), coord[3][i - 1]);
      ypr.z() = unwrap(ypr.z(), coord[5][i - 1]);
    }
    t[i] = w.t_s;
    for (int k = 0; k < 3; ++k) coord[k][i] = w.p_w[k];
    for (int k = 0; k < 3; ++k) coord[3 + k][i] = ypr[k];
  }

  std::vector<NaturalCubic> reference;
  for (auto& c : coord) reference.emplace_back(t, c);
  const double span = t[n - 1] - t[0];
  const size_t num_knots = static_cast<size_t>(std::ceil(span / knot_dt_s - 1e-9)) + 1;
  std::vector<Eigen::Matrix3d> R_knot(std::max<size_t>(num_knots, 2));
  std::vector<Eigen::Vector3d> p_knot(R_knot.size());
  for (size_t k = 0; k < R_knot.size(); ++k) {
    const double tk = t[0] + static_cast<double>(k) * knot_dt_s;
    double v[6];
    for (int c = 0; c < 6; ++c) v[c] = reference[c](tk);
    p_knot[k] = Eigen::Vector3d(v[0], v[1], v[2]);
    R_knot[k] = rotationFromYpr(v[3], v[4], v[5]);
  }
  Result<BSplineSE3> spline = BSplineSE3::interpolateKnots(t[0], knot_dt_s, R_knot, p_knot);
  if (!spline.ok()) return Error{"SplineTrajectory: " + spline.error()};
  return SplineTrajectory(std::move(spline).value());
}

}  // namespace omnilivo
