#pragma once
// Fuzz entry: the message decoders on raw serialized bytes (the first byte picks the decoder),
// plus decodePointCloud2 and decodeRawImage on a layout built from the input (odd fields,
// offsets, datatypes, counts, steps, endianness). Decoded values must be well formed (see
// bag.h); anything else must be an error.

#include <cstdint>
#include <string>

#include "estimator/io/rosbag/image_codec.h"
#include "estimator/io/rosbag/message_decoders.h"
#include "estimator/io/rosbag/point_cloud2_codec.h"
#include "fuzz/entries/bag.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

inline void checkCloud(const DecodedPointCloud2& cloud) {
  for (const LidarPoint& p : cloud.scan.points) {
    if (!p.p_l.allFinite()) contractViolation("PointCloud2 decoder returned a non-finite point");
    if (p.t_offset_ns < 0) contractViolation("PointCloud2 decoder returned a negative offset");
  }
}

inline void checkImage(const cv::Mat& gray, const cv::Mat& rgb) {
  if (gray.empty() || gray.type() != CV_8UC1) contractViolation("image without 8-bit gray");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != gray.size())) {
    contractViolation("rgb image not matching its gray image");
  }
}

/// A PointCloud2 layout from the input: field names from the drivers' vocabulary (or raw text).
inline PointCloud2Layout fuzzLayout(FuzzInput& in) {
  static const char* const kNames[] = {"x",    "y",          "z",   "intensity", "reflectivity",
                                       "ring", "line",       "tag", "timestamp", "t",
                                       "time", "offset_time"};
  PointCloud2Layout layout;
  layout.height = in.byte() % 4;
  layout.width = in.take<uint16_t>() % 300;
  const int num_fields = in.byte() % 10;
  for (int i = 0; i < num_fields; ++i) {
    PointFieldDesc f;
    const uint8_t name = in.byte();
    f.name = name < 12 * 20 ? kNames[name % 12] : std::string(1, static_cast<char>(name));
    f.offset = in.byte() % 2 == 0 ? in.byte() : in.take<uint32_t>();
    f.datatype = in.byte() % 10;
    f.count = in.byte() % 8 == 0 ? in.take<uint32_t>() : 1;
    layout.fields.push_back(f);
  }
  layout.is_bigendian = in.byte() % 8 == 0;
  layout.point_step = in.byte() % 2 == 0 ? in.byte() : in.take<uint32_t>();
  const uint8_t row = in.byte();
  layout.row_step = row % 4 == 0 ? in.take<uint32_t>() : layout.point_step * layout.width;
  layout.is_dense = in.readBool();
  return layout;
}

inline int fuzzDecoders(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t selector = data[0] % 7;
  const uint8_t* msg = data + 1;
  const size_t len = size - 1;
  switch (selector) {
    case 0: {
      auto imu = decodeImuMessage(msg, len);
      if (imu.ok()) checkMeasurement(*imu);
      break;
    }
    case 1: {
      auto frame = decodeImageMessage(msg, len, 0);
      if (frame.ok()) checkImage(frame->gray, frame->rgb);
      break;
    }
    case 2: {
      auto frame = decodeCompressedImageMessage(msg, len, 1);
      if (frame.ok()) checkImage(frame->gray, frame->rgb);
      break;
    }
    case 3: {
      auto cloud = decodePointCloud2Message(msg, len);
      if (cloud.ok()) checkCloud(*cloud);
      break;
    }
    case 4: {
      auto custom = decodeLivoxCustomMessage(msg, len);
      if (custom.ok()) {
        for (const LidarPoint& p : custom->scan.points) {
          if (!p.p_l.allFinite())
            contractViolation("CustomMsg decoder returned a non-finite point");
        }
      }
      break;
    }
    case 5: {
      FuzzInput in(msg, len);
      const PointCloud2Layout layout = fuzzLayout(in);
      const int64_t stamp_ns = in.Range(0, int64_t{1} << 62);
      auto cloud = decodePointCloud2(layout, in.current(), in.remaining(), stamp_ns);
      if (cloud.ok()) checkCloud(*cloud);
      break;
    }
    case 6: {
      static const char* const kEncodings[] = {"mono8",  "rgb8",  "bgr8",        "rgba8", "bgra8",
                                               "mono16", "16UC1", "bayer_rggb8", ""};
      FuzzInput in(msg, len);
      const std::string encoding = kEncodings[in.byte() % 9];
      const uint32_t width = in.byte() % 2 == 0 ? in.byte() : in.take<uint32_t>();
      const uint32_t height = in.byte() % 2 == 0 ? in.byte() : in.take<uint32_t>();
      const uint32_t step = in.byte() % 2 == 0 ? in.take<uint16_t>() : in.take<uint32_t>();
      const bool big = in.readBool();
      auto img = decodeRawImage(encoding, width, height, step, big, in.current(), in.remaining());
      if (img.ok()) checkImage(img->gray, img->rgb);
      break;
    }
  }
  // Every datatype/md5 pair answers without crashing.
  std::string why;
  const std::string text(reinterpret_cast<const char*>(msg), std::min<size_t>(len, 64));
  (void)decodableKind(text.substr(0, text.size() / 2), text.substr(text.size() / 2), &why);
  return 0;
}

}  // namespace omnilivo::fuzz
