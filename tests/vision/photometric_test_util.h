#pragma once
// Shared fixtures for the photometric tests: a 3-camera left/front/right rig of small (160x120)
// cameras, analytic images (no files), normalised pyramids, a textured plane rendered into any
// camera, and states with one tau per camera.

#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "estimator/core/state.h"
#include "estimator/types/rig.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/photometric.h"
#include "estimator/vision/image/reference_patch.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo::photometric_test {

using vision_test::deg;
using vision_test::genUniform;
using vision_test::kPi;

inline constexpr int kWidth = 160;
inline constexpr int kHeight = 120;

/// Body (FLU-like: x forward, y left, z up) -> camera looking along `z_b_dir` with image y down.
inline Eigen::Isometry3d cameraExtrinsic(const Eigen::Vector3d& z_b_dir,
                                         const Eigen::Vector3d& t_b_c) {
  const Eigen::Vector3d z = z_b_dir.normalized();
  const Eigen::Vector3d y = -Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d x = y.cross(z);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = t_b_c;
  return T;
}

/// The paper's rig: camera 0 left (+y), 1 front (+x), 2 right (-y), 90 deg apart.
inline std::vector<Eigen::Isometry3d> leftFrontRightRig() {
  return {cameraExtrinsic(Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.02, 0.05, 0.01)),
          cameraExtrinsic(Eigen::Vector3d::UnitX(), Eigen::Vector3d(0.06, 0.0, 0.01)),
          cameraExtrinsic(-Eigen::Vector3d::UnitY(), Eigen::Vector3d(0.02, -0.05, 0.01))};
}

/// 160x120 camera with horizontal FoV hfov_deg and the given model and distortion.
inline CameraCalib smallCalib(CameraModelType model, double hfov_deg,
                              const std::array<double, 4>& dist = {0, 0, 0, 0},
                              const std::array<double, 3>& beta = {0, 0, 0}) {
  CameraCalib c = vision_test::makeCalib(model, kWidth, 0.75, hfov_deg, 0.5, 0.5, 1.0, dist);
  c.vignetting_beta = beta;
  return c;
}

/// Random small camera: radtan or equidistant, HFoV 80-100 deg, mild distortion, vignetting that
/// darkens the corners (V >= 1 there, I = t B / V).
inline rc::Gen<CameraCalib> genSmallCalib() {
  return rc::gen::exec([] {
    const bool radtan = *rc::gen::arbitrary<bool>();
    std::array<double, 4> dist;
    if (radtan) {
      const double k1 = *genUniform(-0.2, 0.1);
      dist = {k1, k1 < 0 ? 0.5 * k1 * k1 + *genUniform(0, 0.02) : *genUniform(0, 0.02),
              *genUniform(-1e-3, 1e-3), *genUniform(-1e-3, 1e-3)};
    } else {
      dist = {*genUniform(-0.03, 0.03), *genUniform(-0.01, 0.01), 0.0, 0.0};
    }
    const std::array<double, 3> beta{*genUniform(0.0, 0.4), *genUniform(-0.05, 0.1), 0.0};
    return smallCalib(
        radtan ? CameraModelType::kPinholeRadtan : CameraModelType::kPinholeEquidistant,
        *genUniform(80, 100), dist, beta);
  });
}

/// The analytic test brightness B(u, v) = 128 + 60 sin(u/7 + v/11) cos(v/13), shifted
/// per camera so that different cameras see different content.
inline double analyticBrightness(double u, double v, double phase) {
  return 128.0 + 60.0 * std::sin(u / 7.0 + v / 11.0 + phase) * std::cos(v / 13.0 - phase);
}

/// Raw float image of brightness B formed with exposure time t and the calib's vignetting:
/// I = t B / V (photometric.h formIntensity, neither clipped at 255 nor rounded).
inline cv::Mat formRaw(const CameraCalib& calib, double exposure_t,
                       const std::function<double(double, double)>& brightness) {
  const auto vig = VignettingModel::create(calib);
  cv::Mat raw(calib.height, calib.width, CV_32FC1);
  for (int v = 0; v < calib.height; ++v) {
    for (int u = 0; u < calib.width; ++u) {
      raw.at<float>(v, u) = static_cast<float>(
          formIntensity(brightness(u, v), exposure_t, vig->value(Eigen::Vector2d(u, v)), 0.0, 1e9));
    }
  }
  return raw;
}

/// Normalised pyramid (Eq. 5 + pyrDown) of the analytic image of camera calib.
inline std::shared_ptr<ImagePyramid> analyticPyramid(const CameraCalib& calib, double exposure_t,
                                                     double phase, int levels = 3) {
  const auto vig = VignettingModel::create(calib);
  const cv::Mat raw = formRaw(
      calib, exposure_t, [phase](double u, double v) { return analyticBrightness(u, v, phase); });
  auto pyramid = buildNormalisedPyramid(raw, vig->map(), levels);
  return std::make_shared<ImagePyramid>(std::move(*pyramid));
}

inline NavState makeState(const Eigen::Isometry3d& T_w_b, const std::vector<double>& tau) {
  NavState x;
  x.R_w_b = T_w_b.linear();
  x.p_w = T_w_b.translation();
  x.tau = tau;
  return x;
}

inline Eigen::Isometry3d bodyPose(const NavState& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = x.R_w_b;
  T.translation() = x.p_w;
  return T;
}

inline Eigen::Isometry3d smallMotion(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

/// A textured plane n^T X = d: radiance from the plane's own coordinates (so every camera sees
/// the same radiance at the same 3D point). omega: radians per metre.
struct PlaneTexture {
  Eigen::Vector3d n_w = Eigen::Vector3d::UnitZ(), origin_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1_w = Eigen::Vector3d::UnitX(), e2_w = Eigen::Vector3d::UnitY();
  double d_w = 0.0, omega = 10.0;
  double radiance(const Eigen::Vector3d& X_w) const {
    const double a = e1_w.dot(X_w - origin_w), b = e2_w.dot(X_w - origin_w);
    return 128.0 + 50.0 * std::sin(omega * a) * std::cos(0.7 * omega * b + 0.3) +
           20.0 * std::sin(0.45 * omega * (a - b) + 1.1);
  }
  static PlaneTexture through(const Eigen::Vector3d& X_w, const Eigen::Vector3d& n_w,
                              double omega) {
    PlaneTexture t;
    t.n_w = n_w.normalized();
    t.d_w = t.n_w.dot(X_w);
    t.origin_w = X_w + 0.3 * t.n_w.unitOrthogonal();
    t.e1_w = t.n_w.unitOrthogonal();
    t.e2_w = t.n_w.cross(t.e1_w);
    t.omega = omega;
    return t;
  }
};

inline int levelSize(int size, int level) { return (size + (1 << level) - 1) >> level; }

/// Level-`level` normalised image I' = t B of the plane seen by camera (pose T_w_c) drawn from
/// the raw formation I = t B / V and Eq. (5), pixel k at level-0 position k 2^level (no blur),
/// only inside roi (level pixels), 0 elsewhere.
inline cv::Mat renderPlaneNormalised(const CameraModel& cam, const Eigen::Isometry3d& T_w_c,
                                     const PlaneTexture& tex, double exposure_t, int level,
                                     const cv::Rect& roi) {
  const auto vig = VignettingModel::create(cam.calib());
  cv::Mat img(levelSize(cam.height(), level), levelSize(cam.width(), level), CV_32FC1,
              cv::Scalar(0));
  const cv::Rect r = roi & cv::Rect(0, 0, img.cols, img.rows);
  const Eigen::Vector3d c_w = T_w_c.translation();
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      const Eigen::Vector2d uv0 = Eigen::Vector2d(u, v) * (1 << level);
      Eigen::Vector3d f_c;
      if (!cam.unproject(uv0, &f_c)) continue;
      const Eigen::Vector3d dir_w = T_w_c.linear() * f_c;
      const double s = (tex.d_w - tex.n_w.dot(c_w)) / tex.n_w.dot(dir_w);
      if (!(s > 0)) continue;
      const double V = vig->value(uv0);
      const float raw =
          static_cast<float>(formIntensity(tex.radiance(c_w + s * dir_w), exposure_t, V, 0.0, 1e9));
      img.at<float>(v, u) = static_cast<float>(V * raw);  // Eq. (5)
    }
  }
  return img;
}

/// Bounding box (pixels) of points, grown by `grow`.
inline cv::Rect boundingBox(const std::vector<Eigen::Vector2d>& pts, int grow) {
  double u0 = 1e18, v0 = 1e18, u1 = -1e18, v1 = -1e18;
  for (const auto& p : pts) {
    u0 = std::min(u0, p.x()), v0 = std::min(v0, p.y());
    u1 = std::max(u1, p.x()), v1 = std::max(v1, p.y());
  }
  const int x0 = static_cast<int>(std::floor(u0)) - grow,
            y0 = static_cast<int>(std::floor(v0)) - grow;
  return cv::Rect(x0, y0, static_cast<int>(std::ceil(u1)) + grow - x0 + 1,
                  static_cast<int>(std::ceil(v1)) + grow - y0 + 1);
}

/// max(|second difference in u| + |second difference in v|) over box.
inline double maxSecondDifference(const cv::Mat& img, const cv::Rect& box) {
  const cv::Rect r = box & cv::Rect(1, 1, img.cols - 2, img.rows - 2);
  double m = 0;
  for (int v = r.y; v < r.y + r.height; ++v) {
    for (int u = r.x; u < r.x + r.width; ++u) {
      const double c = img.at<float>(v, u);
      m = std::max(m, std::abs(img.at<float>(v, u + 1) - 2 * c + img.at<float>(v, u - 1)) +
                          std::abs(img.at<float>(v + 1, u) - 2 * c + img.at<float>(v - 1, u)));
    }
  }
  return m;
}

/// Rotation whose z axis is z_w, rolled by `roll` about it.
inline Eigen::Matrix3d lookAlong(const Eigen::Vector3d& z_w, double roll) {
  const Eigen::Vector3d z = z_w.normalized();
  const Eigen::Vector3d x0 = z.unitOrthogonal();
  const Eigen::Vector3d x = std::cos(roll) * x0 + std::sin(roll) * z.cross(x0);
  Eigen::Matrix3d R;
  R.col(0) = x, R.col(1) = z.cross(x), R.col(2) = z;
  return R;
}

}  // namespace omnilivo::photometric_test
