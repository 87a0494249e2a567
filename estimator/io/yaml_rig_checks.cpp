#include "estimator/io/yaml_rig_checks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Dense>

#include "estimator/io/yaml_helpers.h"

namespace omnilivo {
namespace yaml_io {
namespace {

std::optional<CheckFailure> fail(std::string key, std::string problem, std::string value) {
  return CheckFailure{std::move(key), std::move(problem), std::move(value)};
}

// A computed quantity (not a value from the file) for a message: 6 significant digits.
std::string sixDigits(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string matrixText(const Eigen::Matrix4d& T) {
  std::string s = "[";
  for (int r = 0; r < 4; ++r) {
    Eigen::Vector4d row = T.row(r).transpose();
    s += (r ? ", " : "") + formatDoubles(row.data(), 4);
  }
  return s + "]";
}

double orthonormalityError(const Eigen::Matrix3d& R) {
  double e = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return std::max(e, std::abs(R.determinant() - 1.0));
}

// Kalibr radtan on normalised coordinates.
Eigen::Vector2d distortRadtan(const std::array<double, 4>& d, const Eigen::Vector2d& m) {
  const double x = m.x(), y = m.y(), r2 = x * x + y * y;
  const double radial = 1.0 + d[0] * r2 + d[1] * r2 * r2;
  return {x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x),
          y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y};
}

// Undistorted normalised coordinates of a distorted one (Newton, numeric Jacobian).
std::optional<Eigen::Vector2d> undistortRadtan(const std::array<double, 4>& d,
                                               const Eigen::Vector2d& m_d) {
  Eigen::Vector2d m = m_d;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d f = distortRadtan(d, m) - m_d;
    if (f.norm() < 1e-12 * (1.0 + m_d.norm())) return m;
    Eigen::Matrix2d J;
    const double h = 1e-7 * (1.0 + m.norm());
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d dm = Eigen::Vector2d::Zero();
      dm[k] = h;
      J.col(k) = (distortRadtan(d, m + dm) - distortRadtan(d, m - dm)) / (2.0 * h);
    }
    if (!(std::abs(J.determinant()) > 1e-12)) return std::nullopt;
    m -= J.inverse() * f;
    if (!m.allFinite()) return std::nullopt;
  }
  const Eigen::Vector2d f = distortRadtan(d, m) - m_d;
  if (f.norm() < 1e-9 * (1.0 + m_d.norm())) return m;
  return std::nullopt;
}

// Kannala-Brandt (Kalibr "equidistant"): theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
// Returns the undistorted radius tan(theta) of a distorted radius theta_d, nullopt at >= 90 deg.
std::optional<double> undistortEquidistantRadius(const std::array<double, 4>& k, double theta_d) {
  auto f = [&](double t) {
    const double t2 = t * t;
    return t * (1.0 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3])))) - theta_d;
  };
  double t = theta_d;
  for (int it = 0; it < 60; ++it) {
    const double h = 1e-7 * (1.0 + t);
    const double df = (f(t + h) - f(t - h)) / (2.0 * h);
    if (!(std::abs(df) > 1e-12)) return std::nullopt;
    t -= f(t) / df;
    if (!std::isfinite(t)) return std::nullopt;
  }
  if (!(std::abs(f(t)) < 1e-9 * (1.0 + theta_d)) || t < 0.0) return std::nullopt;
  if (t >= M_PI / 2.0 - 1e-6) return std::nullopt;
  return std::tan(t);
}

}  // namespace

std::optional<CheckFailure> checkRigidTransform(const Eigen::Matrix4d& T, const std::string& key) {
  if (!T.allFinite()) return fail(key, "must be finite (NaN/inf not allowed)", matrixText(T));
  const Eigen::RowVector4d bottom(0, 0, 0, 1);
  if ((T.row(3) - bottom).cwiseAbs().maxCoeff() > 1e-9) {
    return fail(key, "last row must be [0, 0, 0, 1]", matrixText(T));
  }
  const double err = orthonormalityError(T.topLeftCorner<3, 3>());
  if (err > kRotationTolerance) {
    return fail(key,
                "rotation block is not orthonormal with det +1 (max |R^T R - I|, |det R - 1| = " +
                    sixDigits(err) + " > " + sixDigits(kRotationTolerance) + ")",
                matrixText(T));
  }
  return std::nullopt;
}

Eigen::Isometry3d toIsometry(const Eigen::Matrix4d& T) {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.matrix() = T;
  iso.matrix().row(3) << 0, 0, 0, 1;
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if (orthonormalityError(R) > 1e-12) {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R_proj = svd.matrixU() * svd.matrixV().transpose();
    if (R_proj.determinant() < 0) {
      Eigen::Matrix3d U = svd.matrixU();
      U.col(2) *= -1.0;
      R_proj = U * svd.matrixV().transpose();
    }
    iso.linear() = R_proj;
  }
  return iso;
}

std::optional<double> vignettingMaxR2(const CameraCalib& cam) {
  const double corners[4][2] = {{0.0, 0.0},
                                {double(cam.width), 0.0},
                                {0.0, double(cam.height)},
                                {double(cam.width), double(cam.height)}};
  double max_r2 = 0.0;
  if (cam.vignetting_norm == "focal") {
    for (const auto& c : corners) {
      const Eigen::Vector2d m_d((c[0] - cam.cx) / cam.fx, (c[1] - cam.cy) / cam.fy);
      if (cam.model == CameraModelType::kPinholeRadtan) {
        auto m_u = undistortRadtan(cam.distortion, m_d);
        if (!m_u) return std::nullopt;
        max_r2 = std::max(max_r2, m_u->squaredNorm());
      } else {
        auto r_u = undistortEquidistantRadius(cam.distortion, m_d.norm());
        if (!r_u) return std::nullopt;
        max_r2 = std::max(max_r2, *r_u * *r_u);
      }
    }
    return max_r2;
  }
  const double half_diag2 =
      0.25 * (double(cam.width) * cam.width + double(cam.height) * cam.height);
  for (const auto& c : corners) {
    const double du = c[0] - cam.cx, dv = c[1] - cam.cy;
    max_r2 = std::max(max_r2, (du * du + dv * dv) / half_diag2);
  }
  return max_r2;
}

double vignettingMin(const std::array<double, 3>& b, double s_max, double* s_at_min) {
  auto V = [&](double s) { return 1.0 + s * (b[0] + s * (b[1] + s * b[2])); };
  double best_s = 0.0, best = V(0.0);
  auto consider = [&](double s) {
    if (!(s >= 0.0 && s <= s_max)) return;
    const double v = V(s);
    if (v < best) best = v, best_s = s;
  };
  consider(s_max);
  // V'(s) = b1 + 2 b2 s + 3 b3 s^2 = 0.
  const double a = 3.0 * b[2], bb = 2.0 * b[1], c = b[0];
  if (a == 0.0) {
    if (bb != 0.0) consider(-c / bb);
  } else {
    const double disc = bb * bb - 4.0 * a * c;
    if (disc >= 0.0) {
      const double q = -0.5 * (bb + std::copysign(std::sqrt(disc), bb));
      consider(q / a);
      if (q != 0.0) consider(c / q);
    }
  }
  if (s_at_min) *s_at_min = best_s;
  return best;
}

std::optional<CheckFailure> checkCamera(const CameraCalib& cam) {
  if (cam.name.empty()) return fail("name", "must not be empty", "''");
  if (cam.topic.empty()) return fail("topic", "must not be empty", "''");
  const std::string res_text =
      "[" + std::to_string(cam.width) + ", " + std::to_string(cam.height) + "]";
  if (cam.width <= 0 || cam.height <= 0) {
    return fail("resolution", "width and height must be > 0", res_text);
  }
  const double k[4] = {cam.fx, cam.fy, cam.cx, cam.cy};
  const std::string k_text = formatDoubles(k, 4);
  if (!Eigen::Map<const Eigen::Vector4d>(k).allFinite()) {
    return fail("intrinsics", "must be finite (NaN/inf not allowed)", k_text);
  }
  if (!(cam.fx > 0.0) || !(cam.fy > 0.0)) {
    return fail("intrinsics", "focal lengths fu, fv must be > 0", k_text);
  }
  if (cam.cx < 0.0 || cam.cx > cam.width || cam.cy < 0.0 || cam.cy > cam.height) {
    return fail("intrinsics",
                "principal point (pu, pv) must lie inside the image [0, " +
                    std::to_string(cam.width) + "] x [0, " + std::to_string(cam.height) + "]",
                k_text);
  }
  const std::string d_text = formatDoubles(cam.distortion.data(), 4);
  for (double d : cam.distortion) {
    if (!std::isfinite(d)) return fail("distortion_coeffs", "must be finite", d_text);
  }
  if (auto f = checkRigidTransform(cam.T_b_c.matrix(), "T_b_c")) return f;
  if (cam.vignetting_norm != "half_diagonal" && cam.vignetting_norm != "focal") {
    return fail("vignetting_norm", "unknown normalisation (expected half_diagonal or focal)",
                cam.vignetting_norm);
  }
  const std::string b_text = formatDoubles(cam.vignetting_beta.data(), 3);
  for (double b : cam.vignetting_beta) {
    if (!std::isfinite(b)) return fail("vignetting_beta", "must be finite", b_text);
  }
  const std::optional<double> s_max = vignettingMaxR2(cam);
  if (!s_max) {
    return fail("vignetting_norm",
                "cannot bound r^2 over the image with 'focal' normalisation (image corners at or "
                "beyond 90 degrees, or distortion not invertible there); use half_diagonal",
                cam.vignetting_norm);
  }
  double s_at_min = 0.0;
  const double v_min = vignettingMin(cam.vignetting_beta, *s_max, &s_at_min);
  if (!(v_min > 0.0)) {
    return fail("vignetting_beta",
                "vignetting V(r^2) = 1 + b1 r^2 + b2 r^4 + b3 r^6 (Eq. 6) reaches " +
                    sixDigits(v_min) + " <= 0 at r^2 = " + sixDigits(s_at_min) +
                    " (the image spans r^2 in [0, " + sixDigits(*s_max) + "])",
                b_text);
  }
  if (!std::isfinite(cam.time_offset_s)) {
    return fail("time_offset_s", "must be finite", formatDouble(cam.time_offset_s));
  }
  return std::nullopt;
}

std::optional<CheckFailure> checkLidar(const LidarCalib& lidar) {
  if (lidar.topic.empty()) return fail("topic", "must not be empty", "''");
  if (auto f = checkRigidTransform(lidar.T_b_l.matrix(), "T_b_l")) return f;
  if (!std::isfinite(lidar.min_range_m) || lidar.min_range_m < 0.0) {
    return fail("min_range_m", "must be finite and >= 0", formatDouble(lidar.min_range_m));
  }
  if (!std::isfinite(lidar.max_range_m) || !(lidar.max_range_m > lidar.min_range_m)) {
    return fail("max_range_m",
                "must be finite and > min_range_m (" + formatDouble(lidar.min_range_m) + ")",
                formatDouble(lidar.max_range_m));
  }
  if (!std::isfinite(lidar.time_offset_s)) {
    return fail("time_offset_s", "must be finite", formatDouble(lidar.time_offset_s));
  }
  return std::nullopt;
}

std::optional<CheckFailure> checkImu(const ImuCalib& imu) {
  if (imu.topic.empty()) return fail("topic", "must not be empty", "''");
  if (!std::isfinite(imu.rate_hz) || !(imu.rate_hz > 0.0)) {
    return fail("update_rate", "must be finite and > 0", formatDouble(imu.rate_hz));
  }
  const std::pair<const char*, double> noises[] = {
      {"accelerometer_noise_density", imu.accelerometer_noise_density},
      {"accelerometer_random_walk", imu.accelerometer_random_walk},
      {"gyroscope_noise_density", imu.gyroscope_noise_density},
      {"gyroscope_random_walk", imu.gyroscope_random_walk}};
  for (const auto& [key, v] : noises) {
    if (!std::isfinite(v) || !(v > 0.0))
      return fail(key, "must be finite and > 0", formatDouble(v));
  }
  if (!std::isfinite(imu.accel_scale) || !(imu.accel_scale > 0.0)) {
    return fail("accel_scale", "must be finite and > 0", formatDouble(imu.accel_scale));
  }
  return std::nullopt;
}

}  // namespace yaml_io
}  // namespace omnilivo
