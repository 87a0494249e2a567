#include "estimator/vision/image/photometric.h"

#include <algorithm>
#include <cmath>

#include "estimator/vision/image/interpolation.h"

namespace omnilivo {

Result<VignettingNorm> parseVignettingNorm(const std::string& name) {
  if (name == "half_diagonal") return VignettingNorm::kHalfDiagonal;
  if (name == "focal") return VignettingNorm::kFocal;
  return Error{"vignetting_norm: expected \"half_diagonal\" or \"focal\", got \"" + name + "\""};
}

Result<VignettingModel> VignettingModel::create(const CameraCalib& calib) {
  const std::string who = "camera '" + calib.name + "': ";
  Result<VignettingNorm> norm = parseVignettingNorm(calib.vignetting_norm);
  if (!norm.ok()) return Error{who + norm.error()};
  if (calib.width <= 0 || calib.height <= 0) {
    return Error{who + "image size must be positive, got " + std::to_string(calib.width) + "x" +
                 std::to_string(calib.height)};
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(calib.vignetting_beta[i])) {
      return Error{who + "vignetting_beta[" + std::to_string(i) + "] is not finite"};
    }
  }
  VignettingModel m;
  m.beta_ = calib.vignetting_beta;
  m.norm_ = *norm;
  m.cx_ = calib.cx;
  m.cy_ = calib.cy;
  m.width_ = calib.width;
  m.height_ = calib.height;
  if (m.norm_ == VignettingNorm::kHalfDiagonal) {
    const double half_diagonal = 0.5 * std::hypot(calib.width, calib.height);
    m.scale_u_ = m.scale_v_ = 1.0 / half_diagonal;
  } else {
    if (!(calib.fx > 0.0 && calib.fy > 0.0 && std::isfinite(calib.fx) && std::isfinite(calib.fy))) {
      return Error{who + "vignetting_norm \"focal\" needs positive fx, fy, got fx=" +
                   std::to_string(calib.fx) + " fy=" + std::to_string(calib.fy)};
    }
    m.scale_u_ = 1.0 / calib.fx;
    m.scale_v_ = 1.0 / calib.fy;
  }
  return m;
}

double VignettingModel::radiusSquared(const Eigen::Vector2d& uv) const {
  const double du = (uv.x() - cx_) * scale_u_, dv = (uv.y() - cy_) * scale_v_;
  return du * du + dv * dv;
}

cv::Mat VignettingModel::map() const {
  cv::Mat out(height_, width_, CV_32FC1);
  for (int v = 0; v < height_; ++v) {
    float* row = out.ptr<float>(v);
    for (int u = 0; u < width_; ++u) row[u] = static_cast<float>(value(Eigen::Vector2d(u, v)));
  }
  return out;
}

double formIntensity(double radiance, double exposure_time_s, double vignetting, double noise,
                     double max_value) {
  const double i = exposure_time_s * radiance / vignetting + noise;
  if (!(i > 0.0)) return 0.0;  // also NaN
  return std::min(i, max_value);
}

uint8_t formPixel(double radiance, double exposure_time_s, double vignetting, double noise) {
  return static_cast<uint8_t>(
      std::lround(formIntensity(radiance, exposure_time_s, vignetting, noise, 255.0)));
}

cv::Mat normaliseImage(const cv::Mat& raw, const cv::Mat& vignetting_map) {
  cv::Mat out;
  if (!normaliseImage(raw, vignetting_map, &out)) return cv::Mat();
  return out;
}

bool normaliseImage(const cv::Mat& raw, const cv::Mat& vignetting_map, cv::Mat* out) {
  if (raw.size() != vignetting_map.size() || vignetting_map.type() != CV_32FC1) return false;
  if (raw.type() != CV_8UC1 && raw.type() != CV_32FC1) return false;
  // Another header on the buffer (a caller kept this frame's image): leave it to them.
  if (out->u != nullptr && out->u->refcount > 1) out->release();
  // One pass into one buffer (convertTo then mul would write and fault in two full-size float
  // images).
  out->create(raw.size(), CV_32FC1);
  dispatchPixelType(raw.type(), [&](auto pixel) {
    using T = typename decltype(pixel)::Type;
    for (int v = 0; v < raw.rows; ++v) {
      const float* map = vignetting_map.ptr<float>(v);
      const T* in = raw.ptr<T>(v);
      float* row = out->ptr<float>(v);
      for (int u = 0; u < raw.cols; ++u) row[u] = static_cast<float>(in[u]) * map[u];
    }
  });
  return true;
}

namespace {

template <typename T>
double normalisedCorner(const cv::Mat& raw, const cv::Mat& map, int u, int v) {
  return static_cast<double>(map.ptr<float>(v)[u]) * static_cast<double>(raw.ptr<T>(v)[u]);
}

template <typename T>
double sampleNormalised(const cv::Mat& raw, const cv::Mat& map, int u0, int v0, double fu,
                        double fv, Eigen::RowVector2d* grad) {
  return bilinearBlend(normalisedCorner<T>(raw, map, u0, v0),
                       normalisedCorner<T>(raw, map, u0 + 1, v0),
                       normalisedCorner<T>(raw, map, u0, v0 + 1),
                       normalisedCorner<T>(raw, map, u0 + 1, v0 + 1), fu, fv, grad);
}

}  // namespace

bool interpolateNormalised(const cv::Mat& raw, const cv::Mat& vignetting_map,
                           const Eigen::Vector2d& uv, double* value,
                           Eigen::RowVector2d* d_value_d_uv) {
  if (raw.size() != vignetting_map.size() || vignetting_map.type() != CV_32FC1) return false;
  int u0, v0;
  double fu, fv;
  if (!bilinearCell(uv, raw.cols, raw.rows, &u0, &v0, &fu, &fv)) return false;
  return dispatchPixelType(raw.type(), [&](auto pixel) {
    using T = typename decltype(pixel)::Type;
    *value = sampleNormalised<T>(raw, vignetting_map, u0, v0, fu, fv, d_value_d_uv);
  });
}

}  // namespace omnilivo
