#include "estimator/io/rosbag/point_cloud2_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <sstream>

#include "estimator/io/rosbag/byte_order.h"

namespace omnilivo {
namespace {

using byte_order::hostIsBigEndian;
using pointcloud2::kNsPerS;
// A point time further than this from header.stamp is garbage, not a time convention.
constexpr int64_t kMaxPointOffsetNs = 60 * kNsPerS;

std::string fieldTypeName(uint8_t datatype) {
  static const char* kNames[] = {"?",     "INT8",   "UINT8",   "INT16",  "UINT16",
                                 "INT32", "UINT32", "FLOAT32", "FLOAT64"};
  if (datatype >= 1 && datatype <= 8) return kNames[datatype];
  return "invalid(" + std::to_string(static_cast<int>(datatype)) + ")";
}

const PointFieldDesc* findField(const std::vector<PointFieldDesc>& fields,
                                const std::string& name) {
  for (const auto& f : fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

bool hasField(const std::vector<PointFieldDesc>& fields, const std::string& name, uint8_t type) {
  const PointFieldDesc* f = findField(fields, name);
  return f != nullptr && f->datatype == type;
}

/// Reads one scalar of a validated field from a point's bytes, swapping bytes when the cloud's
/// endianness differs from the host's.
class FieldReader {
 public:
  FieldReader(const PointFieldDesc& field, bool swap)
      : offset_(field.offset),
        type_(field.datatype),
        size_(pointFieldTypeSize(field.datatype)),
        swap_(swap) {}

  double asDouble(const uint8_t* point) const {
    uint8_t b[8];
    load(point, b);
    switch (static_cast<PointFieldType>(type_)) {
      case PointFieldType::kInt8:
        return get<int8_t>(b);
      case PointFieldType::kUint8:
        return get<uint8_t>(b);
      case PointFieldType::kInt16:
        return get<int16_t>(b);
      case PointFieldType::kUint16:
        return get<uint16_t>(b);
      case PointFieldType::kInt32:
        return get<int32_t>(b);
      case PointFieldType::kUint32:
        return get<uint32_t>(b);
      case PointFieldType::kFloat32:
        return get<float>(b);
      case PointFieldType::kFloat64:
        return get<double>(b);
    }
    return 0.0;
  }

  uint8_t type() const { return type_; }

 private:
  template <typename T>
  static double get(const uint8_t* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return static_cast<double>(v);
  }
  void load(const uint8_t* point, uint8_t* b) const {
    std::memcpy(b, point + offset_, size_);
    if (swap_) std::reverse(b, b + size_);
  }

  uint32_t offset_;
  uint8_t type_;
  uint32_t size_;
  bool swap_;
};

Status checkField(const PointFieldDesc& f, uint32_t point_step) {
  const uint32_t size = pointFieldTypeSize(f.datatype);
  std::ostringstream os;
  if (size == 0) {
    os << "field '" << f.name << "' has " << fieldTypeName(f.datatype) << " datatype";
    return Error{os.str()};
  }
  if (f.count < 1) {
    os << "field '" << f.name << "' has count 0";
    return Error{os.str()};
  }
  if (static_cast<uint64_t>(f.offset) + size > point_step) {
    os << "field '" << f.name << "' at offset " << f.offset << " with size " << size
       << " exceeds point_step " << point_step;
    return Error{os.str()};
  }
  return Status::success();
}

/// Absolute seconds as a double -> ns, splitting off the integer part so that the conversion
/// adds no error beyond the double's own.
std::optional<int64_t> absSecondsToNs(double v) {
  if (!(v >= 0.0) || v >= 9.0e9) return std::nullopt;
  const double whole = std::floor(v);
  const double frac = v - whole;  // exact
  return static_cast<int64_t>(whole) * kNsPerS + std::llround(frac * 1e9);
}

std::optional<int64_t> absNsToNs(double v) {
  if (!(v >= 0.0) || v >= 9.2e18) return std::nullopt;
  return static_cast<int64_t>(std::llround(v));
}

}  // namespace

uint32_t pointFieldTypeSize(uint8_t datatype) {
  switch (datatype) {
    case 1:
    case 2:
      return 1;
    case 3:
    case 4:
      return 2;
    case 5:
    case 6:
    case 7:
      return 4;
    case 8:
      return 8;
    default:
      return 0;
  }
}

std::optional<PointTimeField> timeFieldOf(PointTimeConvention c) {
  switch (c) {
    case PointTimeConvention::kNone:
      return std::nullopt;
    case PointTimeConvention::kLivoxTimestampNs:
    case PointTimeConvention::kHesaiTimestampS:
      return PointTimeField{"timestamp", PointFieldType::kFloat64};
    case PointTimeConvention::kOffsetTimeNs:
      return PointTimeField{"offset_time", PointFieldType::kUint32};
    case PointTimeConvention::kOusterT:
      return PointTimeField{"t", PointFieldType::kUint32};
    case PointTimeConvention::kVelodyneTime:
      return PointTimeField{"time", PointFieldType::kFloat32};
  }
  return std::nullopt;
}

const char* toString(PointTimeConvention convention) {
  switch (convention) {
    case PointTimeConvention::kNone:
      return "none";
    case PointTimeConvention::kLivoxTimestampNs:
      return "livox timestamp (float64 abs ns)";
    case PointTimeConvention::kOffsetTimeNs:
      return "offset_time (uint32 ns)";
    case PointTimeConvention::kOusterT:
      return "ouster t (uint32 ns)";
    case PointTimeConvention::kVelodyneTime:
      return "velodyne time (float32 rel s)";
    case PointTimeConvention::kHesaiTimestampS:
      return "hesai timestamp (float64 abs s)";
  }
  return "?";
}

PointTimeConvention pointCloud2ConventionFor(LidarType type) {
  switch (type) {
    case LidarType::kLivoxCustom:
    case LidarType::kLivoxPointCloud2:
      return PointTimeConvention::kLivoxTimestampNs;
    case LidarType::kOuster:
      return PointTimeConvention::kOusterT;
    case LidarType::kVelodyne:
      return PointTimeConvention::kVelodyneTime;
    case LidarType::kHesai:
      return PointTimeConvention::kHesaiTimestampS;
    case LidarType::kGeneric:
      return PointTimeConvention::kOffsetTimeNs;
  }
  return PointTimeConvention::kOffsetTimeNs;
}

PointTimeConvention detectTimeConvention(const std::vector<PointFieldDesc>& fields) {
  const auto u32 = static_cast<uint8_t>(PointFieldType::kUint32);
  const auto f32 = static_cast<uint8_t>(PointFieldType::kFloat32);
  const auto f64 = static_cast<uint8_t>(PointFieldType::kFloat64);
  if (hasField(fields, "t", u32)) return PointTimeConvention::kOusterT;
  if (hasField(fields, "offset_time", u32)) return PointTimeConvention::kOffsetTimeNs;
  if (hasField(fields, "time", f32) || hasField(fields, "time", f64)) {
    return PointTimeConvention::kVelodyneTime;
  }
  if (hasField(fields, "timestamp", f64)) {
    const bool livox = findField(fields, "tag") != nullptr || findField(fields, "line") != nullptr;
    return livox ? PointTimeConvention::kLivoxTimestampNs : PointTimeConvention::kHesaiTimestampS;
  }
  return PointTimeConvention::kNone;
}

Result<DecodedPointCloud2> decodePointCloud2(const PointCloud2Layout& layout, const uint8_t* data,
                                             size_t size, int64_t stamp_ns) {
  std::ostringstream os;
  const uint64_t num_points = static_cast<uint64_t>(layout.width) * layout.height;
  if (num_points > 0 && layout.point_step == 0) return Error{"point_step is 0"};
  if (static_cast<uint64_t>(layout.row_step) <
      static_cast<uint64_t>(layout.width) * layout.point_step) {
    os << "row_step " << layout.row_step << " < width " << layout.width << " * point_step "
       << layout.point_step;
    return Error{os.str()};
  }
  if (static_cast<uint64_t>(layout.row_step) * layout.height != size) {
    os << "data size " << size << " != row_step " << layout.row_step << " * height "
       << layout.height;
    return Error{os.str()};
  }
  if (size > 0 && data == nullptr) return Error{"null data"};

  const bool swap = layout.is_bigendian != hostIsBigEndian();
  auto reader_for = [&](const char* name, bool required) -> Result<std::optional<FieldReader>> {
    const PointFieldDesc* f = findField(layout.fields, name);
    if (f == nullptr) {
      if (required) return Error{std::string("no field '") + name + "'"};
      return std::optional<FieldReader>();
    }
    Status st = checkField(*f, layout.point_step);
    if (!st.ok()) return Error{st.error()};
    return std::optional<FieldReader>(FieldReader(*f, swap));
  };

  std::optional<FieldReader> axes[3];
  const char* axis_names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    auto r = reader_for(axis_names[i], true);
    if (!r.ok()) return Error{r.error()};
    axes[i] = *r;
  }
  auto intensity =
      reader_for(findField(layout.fields, "intensity") ? "intensity" : "reflectivity", false);
  if (!intensity.ok()) return Error{intensity.error()};
  auto ring = reader_for(findField(layout.fields, "ring") ? "ring" : "line", false);
  if (!ring.ok()) return Error{ring.error()};

  DecodedPointCloud2 out;
  out.convention = detectTimeConvention(layout.fields);
  std::optional<FieldReader> time;
  if (out.convention == PointTimeConvention::kNone) {
    for (const char* name : {"t", "offset_time", "time", "timestamp"}) {
      if (const PointFieldDesc* f = findField(layout.fields, name)) {
        os << "time field '" << name << "' has unsupported datatype " << fieldTypeName(f->datatype);
        return Error{os.str()};
      }
    }
  } else {
    auto r = reader_for(timeFieldOf(out.convention)->name, true);
    if (!r.ok()) return Error{r.error()};
    time = *r;
  }

  auto point_at = [&](uint64_t i) {
    return data + (i / layout.width) * layout.row_step + (i % layout.width) * layout.point_step;
  };
  // FLOAT64 `timestamp` without Livox's tag/line fields: ns or s, whichever puts the first
  // finite value closer to the header stamp.
  if (out.convention == PointTimeConvention::kHesaiTimestampS) {
    const double stamp_s = static_cast<double>(stamp_ns) * 1e-9;
    for (uint64_t i = 0; i < num_points; ++i) {
      const double v = time->asDouble(point_at(i));
      if (!std::isfinite(v)) continue;
      if (std::abs(v * 1e-9 - stamp_s) < std::abs(v - stamp_s)) {
        out.convention = PointTimeConvention::kLivoxTimestampNs;
      }
      break;
    }
  }

  out.scan.t_ns = stamp_ns;
  out.scan.points.reserve(num_points);
  for (uint64_t i = 0; i < num_points; ++i) {
    const uint8_t* p = point_at(i);
    LidarPoint pt;
    bool finite = true;
    for (int k = 0; k < 3; ++k) {
      const double v = axes[k]->asDouble(p);
      finite = finite && std::isfinite(v);
      pt.p_l[k] = static_cast<float>(v);
    }
    finite = finite && pt.p_l.allFinite();
    if (*intensity) {
      pt.intensity = static_cast<float>((*intensity)->asDouble(p));
      finite = finite && std::isfinite(pt.intensity);
    }
    if (*ring) {
      const double v = (*ring)->asDouble(p);
      // NaN would survive the clamp and make the cast undefined: a NaN ring is ring 0.
      pt.ring = std::isnan(v) ? 0 : static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
    }
    if (time) {
      const double v = time->asDouble(p);
      if (!std::isfinite(v)) {
        finite = false;
      } else {
        std::optional<int64_t> offset;
        switch (out.convention) {
          case PointTimeConvention::kLivoxTimestampNs: {
            const auto abs = absNsToNs(v);
            if (abs) offset = *abs - stamp_ns;
            break;
          }
          case PointTimeConvention::kHesaiTimestampS: {
            const auto abs = absSecondsToNs(v);
            if (abs) offset = *abs - stamp_ns;
            break;
          }
          case PointTimeConvention::kOffsetTimeNs:
          case PointTimeConvention::kOusterT:
            offset = static_cast<int64_t>(v);
            break;
          case PointTimeConvention::kVelodyneTime:
            if (std::abs(v) < 1e6) offset = std::llround(v * 1e9);
            break;
          case PointTimeConvention::kNone:
            offset = 0;
            break;
        }
        if (!offset || std::abs(*offset) > kMaxPointOffsetNs) {
          os << "point " << i << ": time value " << v << " (" << toString(out.convention)
             << ") is not within 60 s of header.stamp " << stamp_ns << " ns";
          return Error{os.str()};
        }
        pt.t_offset_ns = *offset;
      }
    }
    if (!finite) {
      ++out.dropped_nonfinite;
      continue;
    }
    out.scan.points.push_back(pt);
  }

  // Re-reference to the earliest point when the driver stamped the scan after it.
  int64_t min_offset = 0;
  for (const auto& pt : out.scan.points) min_offset = std::min(min_offset, pt.t_offset_ns);
  if (min_offset < 0) {
    out.scan.t_ns += min_offset;
    for (auto& pt : out.scan.points) pt.t_offset_ns -= min_offset;
  }
  return out;
}

}  // namespace omnilivo
