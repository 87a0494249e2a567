#pragma once
// RapidCheck generators for the vision tests: realistic 80-120 deg cameras (radtan |k1| < 0.3,
// small fisheye k's), cameras whose radtan model folds inside the image, fixed cameras for the
// tests on the optical axis, rigid poses and numeric helpers.

#include <rapidcheck.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/types/rig.h"
#include "estimator/vision/camera/camera_model.h"

namespace omnilivo::vision_test {

using ::omnilivo::kPi;  // estimator/core/math_constants.h
// I(u, v) = a u + b v + c, which bilinear interpolation reproduces exactly.
inline cv::Mat linearImage(int cols, int rows, double a, double b, double c) {
  cv::Mat img(rows, cols, CV_32FC1);
  for (int v = 0; v < rows; ++v) {
    for (int u = 0; u < cols; ++u) img.at<float>(v, u) = static_cast<float>(a * u + b * v + c);
  }
  return img;
}

inline double deg(double d) { return d * kPi / 180.0; }

/// Uniform integer in [lo, hi) whatever RapidCheck's current size (gen::inRange alone scales its
/// range with the size, so early cases would all sit at lo); shrinks towards lo.
inline rc::Gen<int> genInt(int lo, int hi) {
  return rc::gen::resize(rc::kNominalSize, rc::gen::inRange(lo, hi));
}

/// Uniform double in [lo, hi] on a grid of 2^30 steps, size independent (shrinks towards lo).
inline rc::Gen<double> genUniform(double lo, double hi) {
  constexpr int64_t kSteps = int64_t{1} << 30;
  return rc::gen::map(rc::gen::resize(rc::kNominalSize, rc::gen::inRange<int64_t>(0, kSteps + 1)),
                      [lo, hi](int64_t i) {
                        return lo +
                               (hi - lo) * (static_cast<double>(i) / static_cast<double>(kSteps));
                      });
}

inline std::string describe(const CameraCalib& c) {
  std::ostringstream os;
  os.precision(17);
  os << (c.model == CameraModelType::kPinholeRadtan ? "radtan" : "equidistant") << " " << c.width
     << "x" << c.height << " fx=" << c.fx << " fy=" << c.fy << " cx=" << c.cx << " cy=" << c.cy
     << " dist=[" << c.distortion[0] << ", " << c.distortion[1] << ", " << c.distortion[2] << ", "
     << c.distortion[3] << "]";
  return os.str();
}

/// Camera whose horizontal field of view is hfov_deg with the given distortion: fx is chosen so
/// that the ray at hfov/2 on the x axis lands on the image edge. width in [min_w, max_w].
inline CameraCalib makeCalib(CameraModelType model, int width, double aspect, double hfov_deg,
                             double cx_frac, double cy_frac, double fy_ratio,
                             const std::array<double, 4>& dist) {
  CameraCalib c;
  c.name = "gen";
  c.model = model;
  c.width = width;
  c.height = std::max(16, static_cast<int>(std::lround(width * aspect)));
  c.distortion = dist;
  const double half = deg(hfov_deg) / 2.0;
  double xd_edge;
  if (model == CameraModelType::kPinholeRadtan) {
    const double x = std::tan(half), r2 = x * x;
    xd_edge = x * (1.0 + dist[0] * r2 + dist[1] * r2 * r2);
  } else {
    const double t2 = half * half;
    xd_edge = half * (1.0 + t2 * (dist[0] + t2 * (dist[1] + t2 * (dist[2] + t2 * dist[3]))));
  }
  c.cx = (c.width - 1) * cx_frac;
  c.cy = (c.height - 1) * cy_frac;
  c.fx = (c.width / 2.0) / xd_edge;
  c.fy = c.fx * fy_ratio;
  return c;
}

/// Realistic radtan: k1 in (-0.3, 0.3); for barrel k1 < 0, k2 >= 0.5 k1^2 keeps r*radial(r)
/// increasing (as real lenses with k1 ~ -0.3 have k2 ~ +0.1); p1, p2 ~ 1e-3; HFoV 80-100 deg.
inline rc::Gen<CameraCalib> genRadtanCalib(int min_w = 64, int max_w = 1280) {
  return rc::gen::exec([=] {
    const double k1 = *genUniform(-0.29, 0.29);
    const double k2 =
        k1 < 0 ? *genUniform(0.5 * k1 * k1, 0.5 * k1 * k1 + 0.05) : *genUniform(-0.01, 0.05);
    const std::array<double, 4> dist{k1, k2, *genUniform(-2e-3, 2e-3), *genUniform(-2e-3, 2e-3)};
    return makeCalib(CameraModelType::kPinholeRadtan, *genInt(min_w, max_w + 1),
                     *genUniform(0.5, 1.0), *genUniform(80, 100), *genUniform(0.45, 0.55),
                     *genUniform(0.45, 0.55), *genUniform(0.98, 1.02), dist);
  });
}

/// Realistic Kalibr pinhole-equi: small k's (d theta_d / d theta stays above 0.2 up to 80 deg),
/// HFoV 80-100 deg.
inline rc::Gen<CameraCalib> genEquidistantCalib(int min_w = 64, int max_w = 1280) {
  return rc::gen::exec([=] {
    const std::array<double, 4> dist{*genUniform(-0.05, 0.05), *genUniform(-0.01, 0.01),
                                     *genUniform(-2e-3, 2e-3), *genUniform(-1e-3, 1e-3)};
    return makeCalib(CameraModelType::kPinholeEquidistant, *genInt(min_w, max_w + 1),
                     *genUniform(0.5, 1.0), *genUniform(80, 100), *genUniform(0.45, 0.55),
                     *genUniform(0.45, 0.55), *genUniform(0.98, 1.02), dist);
  });
}

inline rc::Gen<CameraCalib> genRealisticCalib(int min_w = 64, int max_w = 1280) {
  return rc::gen::oneOf(genRadtanCalib(min_w, max_w), genEquidistantCalib(min_w, max_w));
}

/// Strong barrel radtan (k1 in [-0.3, -0.2], |k2| < 0.01) whose radial map folds at
/// r ~ 1.05-1.3: rays beyond the fold would alias back into the image.
inline rc::Gen<CameraCalib> genFoldingRadtanCalib() {
  return rc::gen::exec([] {
    const std::array<double, 4> dist{*genUniform(-0.3, -0.2), *genUniform(-0.01, 0.01),
                                     *genUniform(-1e-3, 1e-3), *genUniform(-1e-3, 1e-3)};
    return makeCalib(CameraModelType::kPinholeRadtan, *genInt(200, 800), *genUniform(0.6, 1.0),
                     *genUniform(70, 85), 0.5, 0.5, 1.0, dist);
  });
}

/// One camera of each model (radtan, then equidistant): 640x480, HFoV 90 deg, mild distortion
/// (0.02, -0.01, 1e-3, -1e-3), for the checks on and near the optical axis.
inline std::vector<CameraCalib> opticalAxisCalibs() {
  std::vector<CameraCalib> calibs;
  for (CameraModelType type :
       {CameraModelType::kPinholeRadtan, CameraModelType::kPinholeEquidistant}) {
    calibs.push_back(makeCalib(type, 640, 0.75, 90, 0.5, 0.5, 1.0, {0.02, -0.01, 1e-3, -1e-3}));
  }
  return calibs;
}

inline std::unique_ptr<CameraModel> makeModelOrFail(const CameraCalib& c) {
  std::string error;
  auto model = makeCameraModel(c, &error);
  RC_ASSERT(model != nullptr);
  return model;
}

/// Unit vector, uniform on the sphere.
inline rc::Gen<Eigen::Vector3d> genUnitVector() {
  return rc::gen::map(rc::gen::tuple(genUniform(-1, 1), genUniform(0, 2 * kPi)),
                      [](const std::tuple<double, double>& t) {
                        const double z = std::get<0>(t), phi = std::get<1>(t);
                        const double s = std::sqrt(std::max(0.0, 1 - z * z));
                        return Eigen::Vector3d(s * std::cos(phi), s * std::sin(phi), z);
                      });
}

/// Rotation about a random axis by an angle in [min_angle, max_angle] (radians).
inline rc::Gen<Eigen::Matrix3d> genRotation(double min_angle = 0.0, double max_angle = kPi) {
  return rc::gen::map(rc::gen::tuple(genUnitVector(), genUniform(min_angle, max_angle)),
                      [](const std::tuple<Eigen::Vector3d, double>& t) {
                        return Eigen::Matrix3d(
                            Eigen::AngleAxisd(std::get<1>(t), std::get<0>(t)).toRotationMatrix());
                      });
}

inline rc::Gen<Eigen::Vector3d> genVector(double lo, double hi) {
  return rc::gen::map(rc::gen::tuple(genUniform(lo, hi), genUniform(lo, hi), genUniform(lo, hi)),
                      [](const std::tuple<double, double, double>& t) {
                        return Eigen::Vector3d(std::get<0>(t), std::get<1>(t), std::get<2>(t));
                      });
}

inline rc::Gen<Eigen::Isometry3d> genPose(double max_translation = 10.0) {
  return rc::gen::map(rc::gen::tuple(genRotation(), genVector(-max_translation, max_translation)),
                      [](const std::tuple<Eigen::Matrix3d, Eigen::Vector3d>& t) {
                        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
                        T.linear() = std::get<0>(t);
                        T.translation() = std::get<1>(t);
                        return T;
                      });
}

/// Angle (rad) between two non-zero vectors, accurate for tiny angles.
inline double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

}  // namespace omnilivo::vision_test
