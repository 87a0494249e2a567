#include "estimator/vision/camera/camera_model.h"

#include <cmath>
#include <sstream>

#include "estimator/vision/camera/pinhole_equidistant.h"
#include "estimator/vision/camera/pinhole_radtan.h"

namespace omnilivo {

bool CameraModel::inImage(const Eigen::Vector2d& uv, double border) const {
  return uv.x() >= border && uv.y() >= border && uv.x() <= width() - 1 - border &&
         uv.y() <= height() - 1 - border;
}

namespace {

std::string checkCalib(const CameraCalib& c) {
  std::ostringstream os;
  const std::string who = "camera '" + c.name + "': ";
  if (c.width <= 0 || c.height <= 0) {
    os << who << "image size must be positive, got width=" << c.width << " height=" << c.height;
  } else if (!(std::isfinite(c.fx) && c.fx > 0.0)) {
    os << who << "fx must be positive and finite, got " << c.fx;
  } else if (!(std::isfinite(c.fy) && c.fy > 0.0)) {
    os << who << "fy must be positive and finite, got " << c.fy;
  } else if (!std::isfinite(c.cx) || !std::isfinite(c.cy)) {
    os << who << "cx/cy must be finite, got cx=" << c.cx << " cy=" << c.cy;
  } else {
    for (int i = 0; i < 4; ++i) {
      if (!std::isfinite(c.distortion[i])) {
        os << who << "distortion[" << i << "] must be finite, got " << c.distortion[i];
        break;
      }
    }
  }
  return os.str();
}

}  // namespace

std::unique_ptr<CameraModel> makeCameraModel(const CameraCalib& calib, std::string* error) {
  const std::string problem = checkCalib(calib);
  if (!problem.empty()) {
    if (error != nullptr) *error = problem;
    return nullptr;
  }
  switch (calib.model) {
    case CameraModelType::kPinholeRadtan:
      return std::make_unique<PinholeRadtanCamera>(calib);
    case CameraModelType::kPinholeEquidistant:
      return std::make_unique<PinholeEquidistantCamera>(calib);
  }
  if (error != nullptr) *error = "camera '" + calib.name + "': unknown camera model";
  return nullptr;
}

}  // namespace omnilivo
