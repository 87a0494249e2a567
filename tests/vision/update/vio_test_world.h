#pragma once
// An analytic textured world for the VIO tests (no files): the inside of a box room whose walls
// carry a smooth solid texture, rendered per pixel by ray-plane intersection into any camera with
// exposure time t and the calib's vignetting (I = t B / V, float, unclipped), visual points
// on its walls with one observation from a reference pose, a rig of up to four cameras, states
// and intra-camera tracks.

#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/so3.h"
#include "estimator/core/state.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/photometric.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/vio_update.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo::vio_test {

using photometric_test::cameraExtrinsic;
using photometric_test::smallCalib;

struct Room {
  Eigen::Vector3d lo{-3.0, -3.0, -1.5}, hi{3.0, 3.0, 1.5};

  /// Radiance of a wall point: a smooth solid texture (same value seen from every camera).
  static double radiance(const Eigen::Vector3d& p) {
    const double w = 9.0;
    return 128.0 + 45.0 * std::sin(w * p.x() + 0.5) * std::cos(0.8 * w * p.y() - 0.3) +
           25.0 * std::sin(0.7 * w * (p.z() + 0.6 * p.x()) + 1.1) +
           20.0 * std::cos(0.55 * w * (p.y() - p.z()) + 0.4);
  }

  /// Distance along unit d from inside point o to the wall, and the wall's normal.
  double cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d* n) const {
    double t = 1e30;
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      double ta = 1e30;
      if (d(a) > 1e-12) ta = (hi(a) - o(a)) / d(a);
      if (d(a) < -1e-12) ta = (lo(a) - o(a)) / d(a);
      if (ta < t) {
        t = ta;
        axis = a;
      }
    }
    if (n != nullptr) *n = Eigen::Vector3d::Unit(axis);
    return t;
  }
};

/// Raw float image of the room seen by camera `cam` at T_w_c with exposure time t.
inline cv::Mat renderRaw(const Room& room, const CameraModel& cam, const Eigen::Isometry3d& T_w_c,
                         double t) {
  const auto vig = VignettingModel::create(cam.calib());
  cv::Mat raw(cam.height(), cam.width(), CV_32FC1);
  for (int v = 0; v < cam.height(); ++v) {
    for (int u = 0; u < cam.width(); ++u) {
      Eigen::Vector3d f;
      cam.unproject(Eigen::Vector2d(u, v), &f);
      const Eigen::Vector3d d = T_w_c.linear() * f;
      const double s = room.cast(T_w_c.translation(), d, nullptr);
      const Eigen::Vector3d p = T_w_c.translation() + s * d;
      raw.at<float>(v, u) = static_cast<float>(
          formIntensity(Room::radiance(p), t, vig->value(Eigen::Vector2d(u, v)), 0.0, 1e9));
    }
  }
  return raw;
}

inline std::shared_ptr<const ImagePyramid> renderPyramid(const Room& room, const CameraModel& cam,
                                                         const Eigen::Isometry3d& T_w_c, double t,
                                                         int levels = 3) {
  const auto vig = VignettingModel::create(cam.calib());
  auto pyr = buildNormalisedPyramid(renderRaw(room, cam, T_w_c, t), vig->map(), levels);
  return std::make_shared<const ImagePyramid>(std::move(*pyr));
}

/// Visual points on the walls seen by camera `cam_id` at T_w_c, on a regular pixel grid with
/// `step` px spacing, each with one observation (tau) from that view.
inline std::vector<VisualPoint> makePoints(const Room& room, const CameraModel& cam, int cam_id,
                                           const Eigen::Isometry3d& T_w_c, double tau,
                                           std::shared_ptr<const ImagePyramid> image, int step,
                                           int64_t t_ns = 0) {
  std::vector<VisualPoint> out;
  VisualPointConfig config;
  for (int v = step / 2; v < cam.height(); v += step) {
    for (int u = step / 2; u < cam.width(); u += step) {
      Eigen::Vector3d f, n;
      cam.unproject(Eigen::Vector2d(u, v), &f);
      const Eigen::Vector3d d = T_w_c.linear() * f;
      const Eigen::Vector3d p = T_w_c.translation() + room.cast(T_w_c.translation(), d, &n) * d;
      auto obs = makeObservation(p, cam, cam_id, t_ns, T_w_c.inverse(), tau, image, config, 1.0);
      if (!obs) continue;
      VisualPoint pt(p, n);
      pt.addObservation(std::move(*obs), config);
      out.push_back(std::move(pt));
    }
  }
  return out;
}

inline Eigen::Isometry3d pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  return photometric_test::smallMotion(R, t);
}

inline Eigen::Matrix3d rotZ(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
}

/// The cameras of TestRig unless told otherwise: 160x120, 90 deg, vignetting beta_0 = 0.2.
inline CameraCalib rigCalib() {
  return smallCalib(CameraModelType::kPinholeRadtan, 90.0, {0, 0, 0, 0}, {0.2, 0, 0});
}

/// Up to four 90-deg cameras with the same calib: front (+x_b), left (+y_b), back, right, each
/// 5 cm from the body origin along its optical axis.
struct TestRig {
  std::vector<std::unique_ptr<CameraModel>> models;
  std::vector<const CameraModel*> ptrs;
  std::vector<Eigen::Isometry3d> T_b_c;
  explicit TestRig(int n, const CameraCalib& calib = rigCalib()) {
    const Eigen::Vector3d dirs[4] = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                     -Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY()};
    for (int c = 0; c < n; ++c) {
      models.push_back(makeCameraModel(calib));
      ptrs.push_back(models.back().get());
      T_b_c.push_back(cameraExtrinsic(dirs[c], 0.05 * dirs[c]));
    }
  }
  Eigen::Isometry3d T_w_c(const Eigen::Isometry3d& T_w_b, int c) const { return T_w_b * T_b_c[c]; }
};

/// The state at pose T_w_b with every camera's tau 1 (other fields default).
inline NavState stateAt(const Eigen::Isometry3d& T_w_b, int n_cams) {
  return photometric_test::makeState(T_w_b, std::vector<double>(static_cast<size_t>(n_cams), 1.0));
}

/// One intra-camera track per point: point i tracked now by camera point_cam[i] against its
/// first observation.
inline std::vector<VioTrack> intraTracks(const std::vector<VisualPoint>& points,
                                         const std::vector<int>& point_cam) {
  std::vector<VioTrack> tracks;
  for (size_t i = 0; i < points.size(); ++i) {
    VioTrack t;
    t.point = &points[i];
    t.cam_cur = point_cam[i];
    t.ref_index = 0;
    tracks.push_back(t);
  }
  return tracks;
}

}  // namespace omnilivo::vio_test
