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

// The steps and the data size agree, so that every point lies inside the data.
Status checkCloudSizes(const PointCloud2Layout& layout, const uint8_t* data, size_t size) {
  const uint64_t num_points = static_cast<uint64_t>(layout.width) * layout.height;
  if (num_points > 0 && layout.point_step == 0) return Error{"point_step is 0"};
  std::ostringstream os;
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
  return Status::success();
}

// The points of a checked cloud in row-major order; the padding at a row's end is skipped.
struct CloudPoints {
  const uint8_t* data;
  uint64_t count;
  uint32_t width;
  uint32_t row_step;
  uint32_t point_step;

  const uint8_t* at(uint64_t i) const {
    return data + (i / width) * row_step + (i % width) * point_step;
  }
};

// The readers of the fields decodePointCloud2 uses, and the time convention they carry.
struct CloudFields {
  std::optional<FieldReader> axes[3];    // x, y, z
  std::optional<FieldReader> intensity;  // `intensity`, else `reflectivity`
  std::optional<FieldReader> ring;       // `ring`, else Livox `line`
  std::optional<FieldReader> time;       // the convention's field (none for kNone)
  PointTimeConvention convention = PointTimeConvention::kNone;
};

// The reader of field `name` once it fits the point (checkField); nullopt for an optional field
// that the cloud does not have.
Result<std::optional<FieldReader>> cloudFieldReader(const PointCloud2Layout& layout,
                                                    const char* name, bool required, bool swap) {
  const PointFieldDesc* f = findField(layout.fields, name);
  if (f == nullptr) {
    if (required) return Error{std::string("no field '") + name + "'"};
    return std::optional<FieldReader>();
  }
  Status st = checkField(*f, layout.point_step);
  if (!st.ok()) return Error{st.error()};
  return std::optional<FieldReader>(FieldReader(*f, swap));
}

// The time field of the convention the fields name (detectTimeConvention); a field with a time
// name but a datatype no convention uses is an error rather than a cloud without time.
Result<std::optional<FieldReader>> cloudTimeReader(const PointCloud2Layout& layout,
                                                   PointTimeConvention convention, bool swap) {
  if (convention != PointTimeConvention::kNone) {
    return cloudFieldReader(layout, timeFieldOf(convention)->name, true, swap);
  }
  for (const char* name : {"t", "offset_time", "time", "timestamp"}) {
    if (const PointFieldDesc* f = findField(layout.fields, name)) {
      std::ostringstream os;
      os << "time field '" << name << "' has unsupported datatype " << fieldTypeName(f->datatype);
      return Error{os.str()};
    }
  }
  return std::optional<FieldReader>();
}

// x, y, z (required), intensity, ring, then the time field, checked in this order.
Result<CloudFields> findCloudFields(const PointCloud2Layout& layout) {
  const bool swap = layout.is_bigendian != hostIsBigEndian();
  CloudFields fields;
  const char* axis_names[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    auto r = cloudFieldReader(layout, axis_names[i], true, swap);
    if (!r.ok()) return Error{r.error()};
    fields.axes[i] = *r;
  }
  auto intensity = cloudFieldReader(
      layout, findField(layout.fields, "intensity") ? "intensity" : "reflectivity", false, swap);
  if (!intensity.ok()) return Error{intensity.error()};
  fields.intensity = *intensity;
  auto ring =
      cloudFieldReader(layout, findField(layout.fields, "ring") ? "ring" : "line", false, swap);
  if (!ring.ok()) return Error{ring.error()};
  fields.ring = *ring;
  fields.convention = detectTimeConvention(layout.fields);
  auto time = cloudTimeReader(layout, fields.convention, swap);
  if (!time.ok()) return Error{time.error()};
  fields.time = *time;
  return fields;
}

// FLOAT64 `timestamp` without Livox's tag/line fields: ns or s, whichever puts the first finite
// value closer to the header stamp.
PointTimeConvention resolveTimestampUnit(const FieldReader& time, const CloudPoints& points,
                                         int64_t stamp_ns) {
  const double stamp_s = static_cast<double>(stamp_ns) * 1e-9;
  for (uint64_t i = 0; i < points.count; ++i) {
    const double v = time.asDouble(points.at(i));
    if (!std::isfinite(v)) continue;
    if (std::abs(v * 1e-9 - stamp_s) < std::abs(v - stamp_s)) {
      return PointTimeConvention::kLivoxTimestampNs;
    }
    break;
  }
  return PointTimeConvention::kHesaiTimestampS;
}

// A finite time value as ns after header.stamp; nullopt when the convention cannot read it.
std::optional<int64_t> pointTimeOffsetNs(PointTimeConvention convention, double v,
                                         int64_t stamp_ns) {
  switch (convention) {
    case PointTimeConvention::kLivoxTimestampNs: {
      const auto abs = absNsToNs(v);
      if (abs) return *abs - stamp_ns;
      return std::nullopt;
    }
    case PointTimeConvention::kHesaiTimestampS: {
      const auto abs = absSecondsToNs(v);
      if (abs) return *abs - stamp_ns;
      return std::nullopt;
    }
    case PointTimeConvention::kOffsetTimeNs:
    case PointTimeConvention::kOusterT:
      return static_cast<int64_t>(v);
    case PointTimeConvention::kVelodyneTime:
      if (std::abs(v) < 1e6) return std::llround(v * 1e9);
      return std::nullopt;
    case PointTimeConvention::kNone:
      return 0;
  }
  return std::nullopt;
}

// Position, intensity and ring of one point; false when a coordinate or the intensity is not
// finite.
bool readPointFields(const CloudFields& fields, const uint8_t* p, LidarPoint* pt) {
  bool finite = true;
  for (int k = 0; k < 3; ++k) {
    const double v = fields.axes[k]->asDouble(p);
    finite = finite && std::isfinite(v);
    pt->p_l[k] = static_cast<float>(v);
  }
  finite = finite && pt->p_l.allFinite();
  if (fields.intensity) {
    pt->intensity = static_cast<float>(fields.intensity->asDouble(p));
    finite = finite && std::isfinite(pt->intensity);
  }
  if (fields.ring) {
    const double v = fields.ring->asDouble(p);
    // NaN would survive the clamp and make the cast undefined: a NaN ring is ring 0.
    pt->ring = std::isnan(v) ? 0 : static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return finite;
}

// Appends the finite points to out->scan and counts the others in out->dropped_nonfinite. A time
// value that is not within kMaxPointOffsetNs of header.stamp is an error naming the point.
Status decodePoints(const CloudFields& fields, const CloudPoints& points, int64_t stamp_ns,
                    DecodedPointCloud2* out) {
  out->scan.points.reserve(points.count);
  for (uint64_t i = 0; i < points.count; ++i) {
    const uint8_t* p = points.at(i);
    LidarPoint pt;
    bool finite = readPointFields(fields, p, &pt);
    if (fields.time) {
      const double v = fields.time->asDouble(p);
      if (!std::isfinite(v)) {
        finite = false;
      } else {
        const std::optional<int64_t> offset = pointTimeOffsetNs(fields.convention, v, stamp_ns);
        if (!offset || std::abs(*offset) > kMaxPointOffsetNs) {
          std::ostringstream os;
          os << "point " << i << ": time value " << v << " (" << toString(fields.convention)
             << ") is not within 60 s of header.stamp " << stamp_ns << " ns";
          return Error{os.str()};
        }
        pt.t_offset_ns = *offset;
      }
    }
    if (!finite) {
      ++out->dropped_nonfinite;
      continue;
    }
    out->scan.points.push_back(pt);
  }
  return Status::success();
}

// Moves scan.t_ns to the earliest point when the driver stamped the scan after it, so that every
// t_offset_ns >= 0.
void rereferenceToEarliestPoint(LidarScan* scan) {
  int64_t min_offset = 0;
  for (const auto& pt : scan->points) min_offset = std::min(min_offset, pt.t_offset_ns);
  if (min_offset < 0) {
    scan->t_ns += min_offset;
    for (auto& pt : scan->points) pt.t_offset_ns -= min_offset;
  }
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
  const Status sizes = checkCloudSizes(layout, data, size);
  if (!sizes.ok()) return Error{sizes.error()};
  auto fields = findCloudFields(layout);
  if (!fields.ok()) return Error{fields.error()};
  const CloudPoints points{data, static_cast<uint64_t>(layout.width) * layout.height, layout.width,
                           layout.row_step, layout.point_step};
  if (fields->convention == PointTimeConvention::kHesaiTimestampS) {
    fields->convention = resolveTimestampUnit(*fields->time, points, stamp_ns);
  }

  DecodedPointCloud2 out;
  out.convention = fields->convention;
  out.scan.t_ns = stamp_ns;
  const Status decoded = decodePoints(*fields, points, stamp_ns, &out);
  if (!decoded.ok()) return Error{decoded.error()};
  rereferenceToEarliestPoint(&out.scan);
  return out;
}

}  // namespace omnilivo
