#include "sim/sensors/image_formation.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "estimator/vision/image/photometric.h"

namespace omnilivo {
Result<ImageFormation> ImageFormation::create(const CameraCalib& calib,
                                              const ImageFormationConfig& config) {
  const std::string who = "image formation (camera '" + calib.name + "')";
  Result<VignettingModel> model = VignettingModel::create(calib);
  if (!model.ok()) return Error{who + ": " + model.error()};
  if (!std::isfinite(config.noise_sigma_dn) || config.noise_sigma_dn < 0) {
    return Error{who + ": noise_sigma_dn must be finite and >= 0"};
  }
  if (!(config.nominal_exposure_us > 0) || !std::isfinite(config.nominal_exposure_us)) {
    return Error{who + ": nominal_exposure_us must be > 0"};
  }
  cv::Mat v_map = model->map();
  for (int v = 0; v < calib.height; ++v) {
    const float* row = v_map.ptr<float>(v);
    for (int u = 0; u < calib.width; ++u) {
      if (!(row[u] > 0.f) || !std::isfinite(row[u])) {
        return Error{who + ": vignetting V(r^2) = " + std::to_string(row[u]) + " <= 0 at pixel (" +
                     std::to_string(u) + ", " + std::to_string(v) + "); check vignetting_beta"};
      }
    }
  }
  return ImageFormation(calib, config, std::move(v_map));
}

ImageFormation::ImageFormation(const CameraCalib& calib, const ImageFormationConfig& config,
                               cv::Mat v_map)
    : calib_(calib), config_(config), v_map_(std::move(v_map)) {}

Result<FormedImage> ImageFormation::form(const cv::Mat& radiance_rgb, double t_c,
                                         int64_t frame_index) const {
  if (radiance_rgb.type() != CV_8UC3 || radiance_rgb.rows != calib_.height ||
      radiance_rgb.cols != calib_.width) {
    return Error{"image formation (camera '" + calib_.name + "'): expected a " +
                 std::to_string(calib_.width) + "x" + std::to_string(calib_.height) +
                 " CV_8UC3 radiance image"};
  }
  if (!(t_c > 0) || !std::isfinite(t_c)) {
    return Error{"image formation (camera '" + calib_.name + "'): exposure ratio must be > 0"};
  }
  const uint64_t k = static_cast<uint64_t>(frame_index);
  std::seed_seq seq{static_cast<uint32_t>(config_.seed), static_cast<uint32_t>(config_.seed >> 32),
                    static_cast<uint32_t>(k), static_cast<uint32_t>(k >> 32)};
  std::mt19937_64 rng(seq);
  std::normal_distribution<double> noise(0.0, config_.noise_sigma_dn);
  const bool noisy = config_.noise_sigma_dn > 0;

  FormedImage out;
  out.gray_f32.create(calib_.height, calib_.width, CV_32FC1);
  out.gray.create(calib_.height, calib_.width, CV_8UC1);
  for (int v = 0; v < calib_.height; ++v) {  // gray first: its noise does not depend on RGB
    const unsigned char* src = radiance_rgb.ptr<unsigned char>(v);
    const float* V = v_map_.ptr<float>(v);
    float* dst_f = out.gray_f32.ptr<float>(v);
    unsigned char* dst = out.gray.ptr<unsigned char>(v);
    for (int u = 0; u < calib_.width; ++u) {
      const double B = 0.299 * src[3 * u] + 0.587 * src[3 * u + 1] + 0.114 * src[3 * u + 2];
      const double I = formIntensity(B, t_c, V[u], noisy ? noise(rng) : 0.0);
      dst_f[u] = static_cast<float>(I);
      dst[u] = static_cast<unsigned char>(std::lround(I));
    }
  }
  if (config_.produce_rgb) {
    out.rgb.create(calib_.height, calib_.width, CV_8UC3);
    for (int v = 0; v < calib_.height; ++v) {
      const unsigned char* src = radiance_rgb.ptr<unsigned char>(v);
      const float* V = v_map_.ptr<float>(v);
      unsigned char* dst = out.rgb.ptr<unsigned char>(v);
      for (int u = 0; u < 3 * calib_.width; ++u) {
        dst[u] = formPixel(src[u], t_c, V[u / 3], noisy ? noise(rng) : 0.0);
      }
    }
  }
  return out;
}

Result<CameraFrame> ImageFormation::makeFrame(int cam_id, int64_t t_ns, const cv::Mat& radiance_rgb,
                                              double t_c, int64_t frame_index) const {
  Result<FormedImage> formed = form(radiance_rgb, t_c, frame_index);
  if (!formed.ok()) return Error{formed.error()};
  CameraFrame frame;
  frame.cam_id = cam_id;
  frame.t_ns = t_ns;
  frame.gray = formed->gray;
  frame.rgb = formed->rgb;
  frame.exposure_us = t_c * config_.nominal_exposure_us;
  return frame;
}

double meanIntensity(const cv::Mat& gray) {
  if (gray.empty() || gray.type() != CV_8UC1) return 0.0;
  double sum = 0.0;
  for (int v = 0; v < gray.rows; ++v) {
    const unsigned char* row = gray.ptr<unsigned char>(v);
    for (int u = 0; u < gray.cols; ++u) sum += row[u];
  }
  return sum / (static_cast<double>(gray.rows) * gray.cols);
}

AutoExposure::AutoExposure(const AutoExposureConfig& config, double initial_ratio)
    : config_(config), ratio_(std::clamp(initial_ratio, config.min_ratio, config.max_ratio)) {}

double AutoExposure::update(double measured_mean) {
  const double mean = std::isfinite(measured_mean) ? std::max(measured_mean, 1.0) : 1.0;
  const double gain = std::clamp(config_.gain, 0.0, 1.0);
  const double log_next =
      std::log(ratio_) + gain * (std::log(config_.target_mean) - std::log(mean));
  ratio_ = std::clamp(std::exp(log_next), config_.min_ratio, config_.max_ratio);
  return ratio_;
}

}  // namespace omnilivo
