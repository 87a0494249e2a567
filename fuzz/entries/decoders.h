#pragma once
// Fuzz entry: the message decoders on raw serialized bytes (the first byte picks the decoder),
// plus DecodePointCloud2 and DecodeRawImage on a layout built from the input (odd fields,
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

inline void CheckCloud(const DecodedPointCloud2& cloud) {
  for (const LidarPoint& p : cloud.scan.points) {
    if (!p.p_l.allFinite()) ContractViolation("PointCloud2 decoder returned a non-finite point");
    if (p.t_offset_ns < 0) ContractViolation("PointCloud2 decoder returned a negative offset");
  }
}

inline void CheckImage(const cv::Mat& gray, const cv::Mat& rgb) {
  if (gray.empty() || gray.type() != CV_8UC1) ContractViolation("image without 8-bit gray");
  if (!rgb.empty() && (rgb.type() != CV_8UC3 || rgb.size() != gray.size())) {
    ContractViolation("rgb image not matching its gray image");
  }
}

/// A PointCloud2 layout from the input: field names from the drivers' vocabulary (or raw text).
inline PointCloud2Layout FuzzLayout(FuzzInput& in) {
  static const char* const kNames[] = {"x",    "y",          "z",   "intensity", "reflectivity",
                                       "ring", "line",       "tag", "timestamp", "t",
                                       "time", "offset_time"};
  PointCloud2Layout layout;
  layout.height = in.Byte() % 4;
  layout.width = in.Take<uint16_t>() % 300;
  const int num_fields = in.Byte() % 10;
  for (int i = 0; i < num_fields; ++i) {
    PointFieldDesc f;
    const uint8_t name = in.Byte();
    f.name = name < 12 * 20 ? kNames[name % 12] : std::string(1, static_cast<char>(name));
    f.offset = in.Byte() % 2 == 0 ? in.Byte() : in.Take<uint32_t>();
    f.datatype = in.Byte() % 10;
    f.count = in.Byte() % 8 == 0 ? in.Take<uint32_t>() : 1;
    layout.fields.push_back(f);
  }
  layout.is_bigendian = in.Byte() % 8 == 0;
  layout.point_step = in.Byte() % 2 == 0 ? in.Byte() : in.Take<uint32_t>();
  const uint8_t row = in.Byte();
  layout.row_step = row % 4 == 0 ? in.Take<uint32_t>() : layout.point_step * layout.width;
  layout.is_dense = in.Bool();
  return layout;
}

inline int FuzzDecoders(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const uint8_t selector = data[0] % 7;
  const uint8_t* msg = data + 1;
  const size_t len = size - 1;
  switch (selector) {
    case 0: {
      auto imu = DecodeImuMessage(msg, len);
      if (imu.ok()) CheckMeasurement(*imu);
      break;
    }
    case 1: {
      auto frame = DecodeImageMessage(msg, len, 0);
      if (frame.ok()) CheckImage(frame->gray, frame->rgb);
      break;
    }
    case 2: {
      auto frame = DecodeCompressedImageMessage(msg, len, 1);
      if (frame.ok()) CheckImage(frame->gray, frame->rgb);
      break;
    }
    case 3: {
      auto cloud = DecodePointCloud2Message(msg, len);
      if (cloud.ok()) CheckCloud(*cloud);
      break;
    }
    case 4: {
      auto custom = DecodeLivoxCustomMessage(msg, len);
      if (custom.ok()) {
        for (const LidarPoint& p : custom->scan.points) {
          if (!p.p_l.allFinite())
            ContractViolation("CustomMsg decoder returned a non-finite point");
        }
      }
      break;
    }
    case 5: {
      FuzzInput in(msg, len);
      const PointCloud2Layout layout = FuzzLayout(in);
      const int64_t stamp_ns = in.Range(0, int64_t{1} << 62);
      auto cloud = DecodePointCloud2(layout, in.current(), in.remaining(), stamp_ns);
      if (cloud.ok()) CheckCloud(*cloud);
      break;
    }
    case 6: {
      static const char* const kEncodings[] = {"mono8",  "rgb8",  "bgr8",        "rgba8", "bgra8",
                                               "mono16", "16UC1", "bayer_rggb8", ""};
      FuzzInput in(msg, len);
      const std::string encoding = kEncodings[in.Byte() % 9];
      const uint32_t width = in.Byte() % 2 == 0 ? in.Byte() : in.Take<uint32_t>();
      const uint32_t height = in.Byte() % 2 == 0 ? in.Byte() : in.Take<uint32_t>();
      const uint32_t step = in.Byte() % 2 == 0 ? in.Take<uint16_t>() : in.Take<uint32_t>();
      const bool big = in.Bool();
      auto img = DecodeRawImage(encoding, width, height, step, big, in.current(), in.remaining());
      if (img.ok()) CheckImage(img->gray, img->rgb);
      break;
    }
  }
  // Every datatype/md5 pair answers without crashing.
  std::string why;
  const std::string text(reinterpret_cast<const char*>(msg), std::min<size_t>(len, 64));
  (void)DecodableKind(text.substr(0, text.size() / 2), text.substr(text.size() / 2), &why);
  return 0;
}

}  // namespace omnilivo::fuzz
