#include "tests/pipeline/synthetic_livo.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/photometric.h"

namespace omnilivo::testing_lio {
namespace {

/// Body -> camera looking along `z_b` (image y down = -z_b), 5 cm out along it.
Eigen::Isometry3d extrinsic(const Eigen::Vector3d& z_b) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = z_b.normalized(), y = -Eigen::Vector3d::UnitZ(), x = y.cross(z);
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = 0.05 * z + Eigen::Vector3d(0.0, 0.0, 0.05);
  return T;
}

}  // namespace

double SyntheticLivo::radiance(const Eigen::Vector3d& p) {
  const double w = 6.0;
  return 120.0 + 45.0 * std::sin(w * p.x() + 0.5) * std::cos(0.8 * w * p.y() - 0.3) +
         25.0 * std::sin(0.7 * w * (p.z() + 0.6 * p.x()) + 1.1) +
         20.0 * std::cos(0.55 * w * (p.y() - p.z()) + 0.4);
}

SyntheticLivo::SyntheticLivo(const SyntheticLivoOptions& options)
    : lio_(options.lio), rig_(lio_.rig()) {
  const Eigen::Vector3d dirs[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                   -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
  const char* names[4] = {"cam_front", "cam_left", "cam_back", "cam_right"};
  const int n = std::clamp(options.num_cameras, 0, 4);
  for (int c = 0; c < n; ++c) {
    CameraCalib cam;
    cam.name = names[c];
    cam.topic = std::string("/") + names[c] + "/image_raw";
    cam.width = options.width;
    cam.height = options.height;
    cam.fx = cam.fy = 0.5 * options.width;  // 90 deg horizontal FoV
    cam.cx = 0.5 * (options.width - 1);
    cam.cy = 0.5 * (options.height - 1);
    cam.T_b_c = extrinsic(dirs[c]);
    cam.vignetting_beta = {0.2, 0.02, 0.0};
    rig_.cameras.push_back(cam);
  }
  std::vector<std::unique_ptr<CameraModel>> models;
  std::vector<VignettingModel> vig;
  for (const CameraCalib& cam : rig_.cameras) {
    models.push_back(makeCameraModel(cam));
    vig.push_back(*VignettingModel::create(cam));
  }
  std::mt19937_64 rng(options.lio.seed * 31 + 5);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (const SensorMeasurement& m : lio_.stream()) {
    stream_.push_back(m);
    const auto* scan = std::get_if<LidarScan>(&m);
    if (scan == nullptr || n == 0) continue;
    // Cameras triggered at the scan's last point (its arrival stamp).
    const int64_t t = scan->t_ns + scan->points.back().t_offset_ns;
    const Eigen::Isometry3d T_w_b = lio_.poseAt(t, /*relative_to_start=*/false);
    for (int c = 0; c < n; ++c) {
      const CameraModel& model = *models[static_cast<size_t>(c)];
      const Eigen::Isometry3d T_w_c = T_w_b * rig_.cameras[static_cast<size_t>(c)].T_b_c;
      const double exposure = c < static_cast<int>(options.exposure.size())
                                  ? options.exposure[static_cast<size_t>(c)]
                                  : 1.0;
      CameraFrame frame;
      frame.cam_id = c;
      frame.t_ns = t;
      frame.exposure_us = exposure * 1e4;
      frame.gray = cv::Mat(options.height, options.width, CV_8UC1);
      frame.rgb = cv::Mat(options.height, options.width, CV_8UC3);
      for (int v = 0; v < options.height; ++v) {
        for (int u = 0; u < options.width; ++u) {
          Eigen::Vector3d f;
          model.unproject(Eigen::Vector2d(u, v), &f);
          const Eigen::Vector3d d = T_w_c.linear() * f;
          const double s = SyntheticLio::castRay(T_w_c.translation(), d);
          const double B = s > 0.0 ? radiance(T_w_c.translation() + s * d) : 0.0;
          const double noise = options.pixel_noise > 0.0 ? options.pixel_noise * normal(rng) : 0.0;
          const uint8_t g = formPixel(
              B, exposure, vig[static_cast<size_t>(c)].value(Eigen::Vector2d(u, v)), noise);
          frame.gray.at<uint8_t>(v, u) = g;
          frame.rgb.at<cv::Vec3b>(v, u) =
              cv::Vec3b(g, static_cast<uint8_t>(0.8 * g), static_cast<uint8_t>(0.6 * g));
        }
      }
      stream_.push_back(std::move(frame));
      ++images_;
    }
  }
}

}  // namespace omnilivo::testing_lio
