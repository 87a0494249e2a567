#pragma once
// Camera image formation on top of the rendered radiance (paper Eq. 5-6 run forwards):
//   I(u, v) = clamp(t_c * B(u, v) / V_c(r^2) + n,  0, 255),  n ~ N(0, sigma^2), rounded to 8 bit
// B: rendered radiance, the renderer's 8-bit output taken as radiance units (0..255 scale); gray
//    B = 0.299 R + 0.587 G + 0.114 B (ITU-R 601, as cv::cvtColor), RGB uses each channel alike.
// t_c: exposure ratio, dimensionless = exposure time / nominal exposure time
//    (CameraFrame::exposure_us = t_c * nominal_exposure_us). t_c = 2 doubles unclipped intensity.
// V_c(r^2) = 1 + b1 r^2 + b2 r^4 + b3 r^6 (Eq. 6) with the camera's vignetting_beta; r per
//    CameraCalib::vignetting_norm ("half_diagonal" or "focal"), computed by the estimator's own
//    estimator/vision/image/photometric.h (VignettingModel, formIntensity), so the estimator's
//    normalisation I' = V I (Eq. 5) recovers t_c B exactly when nothing clips.
// Noise is std::mt19937_64 seeded by (seed, frame index): a frame is reproducible on its own.

#include <array>
#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"

namespace omnilivo {

struct ImageFormationConfig {
  double noise_sigma_dn = 1.0;         // read noise, 8-bit digital numbers
  double nominal_exposure_us = 10000;  // exposure time of t_c = 1
  bool produce_rgb = true;
  uint64_t seed = 1;  // give each camera its own
};

struct FormedImage {
  cv::Mat gray;      // CV_8UC1
  cv::Mat rgb;       // CV_8UC3 (RGB order) when produce_rgb
  cv::Mat gray_f32;  // CV_32FC1: the same before rounding (clamped), for tests and diagnostics
};

class ImageFormation {
 public:
  /// Needs calib.width/height > 0, a known vignetting_norm and V > 0 over the whole image.
  static Result<ImageFormation> create(const CameraCalib& calib,
                                       const ImageFormationConfig& config);

  /// radiance_rgb: CV_8UC3 (RGB) of calib's size. exposure_ratio t_c > 0.
  Result<FormedImage> form(const cv::Mat& radiance_rgb, double exposure_ratio,
                           int64_t frame_index) const;

  /// form() packed as the estimator's CameraFrame (exposure_us = t_c * nominal_exposure_us).
  Result<CameraFrame> makeFrame(int cam_id, int64_t t_ns, const cv::Mat& radiance_rgb,
                                double exposure_ratio, int64_t frame_index) const;

  const cv::Mat& vignetting() const { return v_map_; }  // CV_32FC1, V(r^2) per pixel
  const ImageFormationConfig& config() const { return config_; }

 private:
  ImageFormation(const CameraCalib& calib, const ImageFormationConfig& config, cv::Mat v_map);
  CameraCalib calib_;
  ImageFormationConfig config_;
  cv::Mat v_map_;
};

/// Mean of an 8-bit gray image (0 for an empty one).
double meanIntensity(const cv::Mat& gray);

struct AutoExposureConfig {
  double target_mean = 110.0;  // desired mean gray level
  double gain = 0.5;           // in (0, 1]: fraction of the log error removed per frame
  double min_ratio = 0.01;
  double max_ratio = 100.0;
};

/// First-order auto exposure in the log domain:
///   log t_{k+1} = log t_k + gain * (log target - log max(mean_k, 1)), clamped to [min, max].
/// For a linear, unclipped sensor (mean proportional to t) the log error shrinks by (1 - gain)
/// every frame.
class AutoExposure {
 public:
  explicit AutoExposure(const AutoExposureConfig& config = {}, double initial_ratio = 1.0);
  double ratio() const { return ratio_; }
  /// Feeds the mean of the frame taken with ratio(); returns the ratio for the next frame.
  double update(double measured_mean);

 private:
  AutoExposureConfig config_;
  double ratio_;
};

}  // namespace omnilivo
