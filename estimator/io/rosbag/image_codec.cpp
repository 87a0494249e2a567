#include "estimator/io/rosbag/image_codec.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/io/rosbag/byte_order.h"

namespace omnilivo {
namespace {

/// Bytes per pixel of a supported raw encoding, 0 if unsupported.
int bytesPerPixel(const std::string& encoding) {
  if (encoding == "mono8") return 1;
  if (encoding == "mono16") return 2;
  if (encoding == "rgb8" || encoding == "bgr8") return 3;
  if (encoding == "rgba8" || encoding == "bgra8") return 4;
  return 0;
}

using byte_order::hostIsBigEndian;

/// From an 8-bit image of 1, 3 (order given) or 4 channels to gray + rgb.
DecodedImage fromColor(const cv::Mat& img, bool is_bgr) {
  DecodedImage out;
  if (img.channels() == 1) {
    out.gray = img.clone();
    return out;
  }
  if (img.channels() == 3) {
    if (is_bgr) {
      cv::cvtColor(img, out.rgb, cv::COLOR_BGR2RGB);
    } else {
      out.rgb = img.clone();
    }
  } else {
    cv::cvtColor(img, out.rgb, is_bgr ? cv::COLOR_BGRA2RGB : cv::COLOR_RGBA2RGB);
  }
  cv::cvtColor(out.rgb, out.gray, cv::COLOR_RGB2GRAY);
  return out;
}

}  // namespace

Result<DecodedImage> decodeRawImage(const std::string& encoding, uint32_t width, uint32_t height,
                                    uint32_t step, bool is_bigendian, const uint8_t* data,
                                    size_t size) {
  std::ostringstream os;
  const int bpp = bytesPerPixel(encoding);
  if (bpp == 0) return Error{"unsupported image encoding '" + encoding + "'"};
  if (width == 0 || height == 0) {
    os << "empty image " << width << "x" << height;
    return Error{os.str()};
  }
  if (width > (1u << 16) || height > (1u << 16)) {
    os << "image size " << width << "x" << height << " is implausible";
    return Error{os.str()};
  }
  if (static_cast<uint64_t>(step) < static_cast<uint64_t>(width) * bpp) {
    os << "step " << step << " < width " << width << " * " << bpp << " bytes (" << encoding << ")";
    return Error{os.str()};
  }
  if (static_cast<uint64_t>(step) * height != size) {
    os << "data size " << size << " != step " << step << " * height " << height;
    return Error{os.str()};
  }
  const int rows = static_cast<int>(height), cols = static_cast<int>(width);
  if (encoding == "mono16") {
    cv::Mat img16(rows, cols, CV_16UC1);
    for (int r = 0; r < rows; ++r) {
      std::memcpy(img16.ptr(r), data + static_cast<size_t>(r) * step, width * 2u);
      if (is_bigendian != hostIsBigEndian()) {
        uint8_t* b = img16.ptr(r);
        for (uint32_t c = 0; c < width; ++c) std::swap(b[2 * c], b[2 * c + 1]);
      }
    }
    DecodedImage out;
    img16.convertTo(out.gray, CV_8U, 1.0 / 256.0);
    return out;
  }
  const int type = CV_8UC(bpp);
  // Wrap without copying (cv::Mat needs a non-const pointer; fromColor copies before returning).
  const cv::Mat wrapped(rows, cols, type, const_cast<uint8_t*>(data), step);
  return fromColor(wrapped, encoding == "bgr8" || encoding == "bgra8");
}

Result<DecodedImage> decodeCompressedImage(const uint8_t* data, size_t size) {
  if (size == 0 || data == nullptr) return Error{"empty compressed image"};
  if (size > static_cast<size_t>(std::numeric_limits<int>::max())) {
    return Error{"compressed image too large"};
  }
  const cv::Mat buf(1, static_cast<int>(size), CV_8UC1, const_cast<uint8_t*>(data));
  cv::Mat img;
  try {
    img = cv::imdecode(buf, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    return Error{std::string("cv::imdecode failed: ") + e.what()};
  }
  if (img.empty()) return Error{"cv::imdecode could not decode the compressed image"};
  if (img.depth() == CV_16U) {
    cv::Mat img8;
    img.convertTo(img8, CV_8U, 1.0 / 256.0);
    img = img8;
  } else if (img.depth() != CV_8U) {
    return Error{"compressed image has unsupported depth " + std::to_string(img.depth())};
  }
  if (img.channels() != 1 && img.channels() != 3 && img.channels() != 4) {
    return Error{"compressed image has " + std::to_string(img.channels()) + " channels"};
  }
  return fromColor(img, /*is_bgr=*/true);
}

Result<EncodedRawImage> encodeRawImage(const CameraFrame& frame, RawImageEncoding encoding) {
  const bool rgb = encoding == RawImageEncoding::kRgb8;
  const cv::Mat& img = rgb ? frame.rgb : frame.gray;
  const int want = rgb ? CV_8UC3 : CV_8UC1;
  if (img.empty() || img.type() != want) {
    return Error{std::string("camera ") + std::to_string(frame.cam_id) + ": " +
                 (rgb ? "rgb image must be CV_8UC3" : "gray image must be CV_8UC1")};
  }
  EncodedRawImage out;
  out.encoding = rgb ? "rgb8" : "mono8";
  out.width = static_cast<uint32_t>(img.cols);
  out.height = static_cast<uint32_t>(img.rows);
  out.step = static_cast<uint32_t>(img.cols * img.elemSize());
  out.data.resize(static_cast<size_t>(out.step) * out.height);
  for (int r = 0; r < img.rows; ++r) {
    std::memcpy(out.data.data() + static_cast<size_t>(r) * out.step, img.ptr(r), out.step);
  }
  return out;
}

Result<EncodedCompressedImage> encodeCompressedImage(const CameraFrame& frame,
                                                     CompressedImageFormat format,
                                                     int jpeg_quality) {
  const bool color = !frame.rgb.empty();
  cv::Mat img;
  if (color) {
    if (frame.rgb.type() != CV_8UC3) return Error{"rgb image must be CV_8UC3"};
    cv::cvtColor(frame.rgb, img, cv::COLOR_RGB2BGR);
  } else {
    if (frame.gray.empty() || frame.gray.type() != CV_8UC1) {
      return Error{"gray image must be a non-empty CV_8UC1"};
    }
    img = frame.gray;
  }
  const bool jpeg = format == CompressedImageFormat::kJpeg;
  std::vector<int> params;
  if (jpeg) params = {cv::IMWRITE_JPEG_QUALITY, std::clamp(jpeg_quality, 1, 100)};
  EncodedCompressedImage out;
  try {
    if (!cv::imencode(jpeg ? ".jpg" : ".png", img, out.data, params)) {
      return Error{"cv::imencode failed"};
    }
  } catch (const cv::Exception& e) {
    return Error{std::string("cv::imencode failed: ") + e.what()};
  }
  out.format = std::string(color ? "rgb8" : "mono8") + "; " + (jpeg ? "jpeg" : "png") +
               " compressed " + (color ? "bgr8" : "mono8");
  return out;
}

}  // namespace omnilivo
