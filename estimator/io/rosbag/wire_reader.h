#pragma once
// Bounded reader of the ROS1 serialization format (little-endian scalars; string and T[] as a
// uint32 count then the elements; T[N] without a count; time as uint32 sec, uint32 nsec). Every
// read checks the remaining length first, so a corrupt count is an error, never a huge
// allocation or an out-of-bounds read. Used to decode bag messages without ROS's deserializers
// (which resize a vector to the count they read before checking it against the buffer).

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

namespace omnilivo {
namespace rosbag_wire {

class WireReader {
 public:
  WireReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  template <typename T>
  bool read(T* out) {
    static_assert(std::is_arithmetic<T>::value, "scalars only");
    if (remaining() < sizeof(T)) return fail("scalar");
    std::memcpy(out, data_ + pos_, sizeof(T));  // ROS1 wire format is little-endian
    pos_ += sizeof(T);
    return true;
  }

  bool readString(std::string* out) {
    uint32_t len = 0;
    if (!read(&len)) return false;
    if (remaining() < len) return fail("string");
    out->assign(reinterpret_cast<const char*>(data_ + pos_), len);
    pos_ += len;
    return true;
  }

  /// A uint8[] field: returns a pointer into the buffer (no copy) and its length.
  bool readByteArray(const uint8_t** bytes, uint32_t* len) {
    if (!read(len)) return false;
    if (remaining() < *len) return fail("uint8[]");
    *bytes = data_ + pos_;
    pos_ += *len;
    return true;
  }

  /// The count of a T[] whose elements take at least `min_element_size` bytes each; fails if
  /// the rest of the buffer cannot hold that many.
  bool readArrayCount(uint32_t* count, size_t min_element_size) {
    if (!read(count)) return false;
    if (min_element_size > 0 && remaining() / min_element_size < *count) return fail("array");
    return true;
  }

  /// ROS time -> int64 ns (nsec must be < 1e9).
  bool readTime(int64_t* t_ns) {
    uint32_t sec = 0, nsec = 0;
    if (!read(&sec) || !read(&nsec)) return false;
    if (nsec >= 1000000000u) return fail("time (nsec >= 1e9)");
    *t_ns = static_cast<int64_t>(sec) * 1000000000 + nsec;
    return true;
  }

  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  /// What failed first ("" while everything read fine).
  const std::string& error() const { return error_; }

 private:
  bool fail(const char* what) {
    if (error_.empty()) {
      error_ = std::string("message truncated or corrupt reading ") + what + " at byte " +
               std::to_string(pos_) + " of " + std::to_string(size_);
    }
    return false;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  std::string error_;
};

/// std_msgs/Header.
struct WireHeader {
  uint32_t seq = 0;
  int64_t stamp_ns = 0;
  std::string frame_id;
};

inline bool readHeader(WireReader& r, WireHeader* h) {
  return r.read(&h->seq) && r.readTime(&h->stamp_ns) && r.readString(&h->frame_id);
}

}  // namespace rosbag_wire
}  // namespace omnilivo
