#pragma once
// sensor_msgs/Image and sensor_msgs/CompressedImage payloads <-> CameraFrame images, without ROS
// types. Decoding gives `gray` (CV_8UC1) always and `rgb` (CV_8UC3, RGB order) for colour
// sources. Raw encodings: mono8, rgb8, bgr8, rgba8, bgra8, and mono16 scaled to 8 bit by 1/256
// (cv_bridge's rule); any other encoding is an error naming it. Compressed: whatever
// cv::imdecode reads (JPEG, PNG incl. 16-bit PNG, scaled the same way). Sizes are checked before
// any pixel is read.

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"

namespace omnilivo {

struct DecodedImage {
  cv::Mat gray;  // CV_8UC1
  cv::Mat rgb;   // CV_8UC3 RGB, empty for monochrome sources
};

/// `data` holds `height` rows of `step` bytes (its size must be exactly step * height).
Result<DecodedImage> decodeRawImage(const std::string& encoding, uint32_t width, uint32_t height,
                                    uint32_t step, bool is_bigendian, const uint8_t* data,
                                    size_t size);

Result<DecodedImage> decodeCompressedImage(const uint8_t* data, size_t size);

enum class RawImageEncoding { kMono8, kRgb8 };

struct EncodedRawImage {
  std::string encoding;  // "mono8" or "rgb8"
  uint32_t width = 0, height = 0, step = 0;
  std::vector<uint8_t> data;
};

/// kMono8 writes frame.gray, kRgb8 writes frame.rgb; fails if that image is empty or of the wrong
/// type.
Result<EncodedRawImage> encodeRawImage(const CameraFrame& frame, RawImageEncoding encoding);

enum class CompressedImageFormat { kJpeg, kPng };

struct EncodedCompressedImage {
  std::string format;  // compressed_image_transport style, e.g. "rgb8; jpeg compressed bgr8"
  std::vector<uint8_t> data;
};

/// Compresses frame.rgb when present, else frame.gray.
Result<EncodedCompressedImage> encodeCompressedImage(const CameraFrame& frame,
                                                     CompressedImageFormat format,
                                                     int jpeg_quality = 95);

}  // namespace omnilivo
