#include "estimator/io/rosbag/bag_file_check.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <string_view>
#include <vector>

namespace omnilivo {
namespace {

constexpr char kVersion2[] = "#ROSBAG V2.0\n";
constexpr size_t kVersionLen = sizeof(kVersion2) - 1;
constexpr uint8_t kOpMessageData = 0x02, kOpBagHeader = 0x03, kOpIndexData = 0x04, kOpChunk = 0x05,
                  kOpChunkInfo = 0x06, kOpConnection = 0x07;
constexpr uint32_t kMaxHeaderLen = 64u << 20;  // far above any real record header

struct RecordHeader {
  uint8_t op = 0;
  std::map<std::string, std::string, std::less<>> fields;

  /// A little-endian integer field of exactly sizeof(T) bytes.
  template <typename T>
  std::optional<T> get(std::string_view name) const {
    auto it = fields.find(name);
    if (it == fields.end() || it->second.size() != sizeof(T)) return std::nullopt;
    T v;
    std::memcpy(&v, it->second.data(), sizeof(T));
    return v;
  }
  std::string compression() const {
    auto it = fields.find("compression");
    return it == fields.end() ? "" : it->second;
  }
};

/// Empty on success, else what is wrong with the header bytes.
std::string parseHeader(const uint8_t* h, size_t len, RecordHeader* out) {
  size_t pos = 0;
  bool has_op = false;
  while (pos < len) {
    if (len - pos < 4) return "a header field length is cut off";
    uint32_t field_len = 0;
    std::memcpy(&field_len, h + pos, 4);
    pos += 4;
    if (field_len > len - pos) {
      return "a header field of " + std::to_string(field_len) + " bytes overruns its " +
             std::to_string(len) + "-byte header";
    }
    const char* field = reinterpret_cast<const char*>(h + pos);
    const void* eq = std::memchr(field, '=', field_len);
    if (eq == nullptr) return "a header field has no '='";
    const size_t name_len = static_cast<size_t>(static_cast<const char*>(eq) - field);
    const std::string_view name(field, name_len);
    const std::string_view value(field + name_len + 1, field_len - name_len - 1);
    if (name == "op") {
      if (value.size() != 1) return "the op field has " + std::to_string(value.size()) + " bytes";
      out->op = static_cast<uint8_t>(value[0]);
      has_op = true;
    } else if (name != "message_definition") {
      out->fields.emplace(std::string(name), std::string(value));
    }
    pos += field_len;
  }
  if (!has_op) return "a record header has no op field";
  if (out->op < 0x02 || out->op > 0x07) return "unknown record op " + std::to_string(out->op);
  return "";
}

/// Records inside an uncompressed chunk: connection and message data records only.
std::string checkChunkRecords(const std::vector<uint8_t>& chunk,
                              std::set<uint32_t>* message_offsets) {
  size_t pos = 0;
  while (pos < chunk.size()) {
    const size_t at = pos;
    uint32_t header_len = 0, data_len = 0;
    if (chunk.size() - pos < 4) return "record at chunk byte " + std::to_string(at) + " cut off";
    std::memcpy(&header_len, chunk.data() + pos, 4);
    pos += 4;
    if (header_len > chunk.size() - pos) {
      return "record header at chunk byte " + std::to_string(at) + " overruns the chunk";
    }
    RecordHeader h;
    std::string err = parseHeader(chunk.data() + pos, header_len, &h);
    if (!err.empty()) return "record at chunk byte " + std::to_string(at) + ": " + err;
    if (h.op != kOpMessageData && h.op != kOpConnection) {
      return "record at chunk byte " + std::to_string(at) + " has op " + std::to_string(h.op);
    }
    if (h.op == kOpMessageData) message_offsets->insert(static_cast<uint32_t>(at));
    pos += header_len;
    if (chunk.size() - pos < 4) return "record at chunk byte " + std::to_string(at) + " cut off";
    std::memcpy(&data_len, chunk.data() + pos, 4);
    pos += 4;
    if (data_len > chunk.size() - pos) {
      return "record data at chunk byte " + std::to_string(at) + " overruns the chunk";
    }
    pos += data_len;
  }
  return "";
}

}  // namespace

Status checkBagFileStructure(const std::string& path, bool check_uncompressed_chunks) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{"cannot open ROS bag '" + path + "'"};
  in.seekg(0, std::ios::end);
  const uint64_t size = static_cast<uint64_t>(in.tellg());
  in.seekg(0);
  char version[kVersionLen] = {};
  in.read(version, kVersionLen);
  if (!in || std::memcmp(version, kVersion2, kVersionLen) != 0) {
    return Status::success();  // not format 2.0: rosbag gives its own verdict
  }
  auto fail = [&](uint64_t at, const std::string& what) {
    return Error{"ROS bag '" + path + "' is corrupt or truncated at byte " + std::to_string(at) +
                 ": " + what};
  };
  uint64_t pos = kVersionLen;
  std::vector<uint8_t> header, data;
  // Cross-references rosbag follows without checking them: the bag header's index_pos, each
  // chunk info's chunk_pos, and the index records' offsets into the chunk before them.
  std::set<uint64_t> record_starts;
  std::map<uint64_t, uint32_t> chunk_sizes;  // chunk record position -> uncompressed size
  std::optional<uint64_t> index_pos;
  std::vector<std::pair<uint64_t, uint64_t>> chunk_refs;  // (chunk info position, chunk_pos)
  uint32_t chunk_size = 0;
  bool chunk_offsets_known = false;
  std::set<uint32_t> chunk_message_offsets;
  while (pos < size) {
    const uint64_t at = pos;
    record_starts.insert(at);
    uint32_t header_len = 0, data_len = 0;
    if (size - pos < 4) return fail(at, "a record is cut off (an unclosed recording?)");
    in.seekg(static_cast<std::streamoff>(pos));
    in.read(reinterpret_cast<char*>(&header_len), 4);
    pos += 4;
    if (header_len > size - pos || header_len > kMaxHeaderLen) {
      return fail(at, "a record header of " + std::to_string(header_len) +
                          " bytes runs past the end of the file");
    }
    header.resize(header_len);
    in.read(reinterpret_cast<char*>(header.data()), header_len);
    pos += header_len;
    RecordHeader h;
    const std::string err = parseHeader(header.data(), header.size(), &h);
    if (!err.empty()) return fail(at, err);
    if (size - pos < 4) return fail(at, "a record is cut off (an unclosed recording?)");
    in.read(reinterpret_cast<char*>(&data_len), 4);
    pos += 4;
    if (data_len > size - pos) {
      return fail(at, "record data of " + std::to_string(data_len) +
                          " bytes runs past the end of the file (an unclosed recording?)");
    }
    const bool read_data =
        h.op == kOpIndexData || h.op == kOpChunkInfo ||
        (check_uncompressed_chunks && h.op == kOpChunk && h.compression() == "none");
    if (read_data) {
      data.resize(data_len);
      in.read(reinterpret_cast<char*>(data.data()), data_len);
    }
    if (!in) return fail(at, "read error");
    switch (h.op) {
      case kOpBagHeader:
        index_pos = h.get<uint64_t>("index_pos");
        if (!index_pos) return fail(at, "the bag header has no 8-byte index_pos");
        break;
      case kOpChunk: {
        const auto uncompressed = h.get<uint32_t>("size");
        if (!uncompressed) return fail(at, "a chunk header has no 4-byte size");
        chunk_size = *uncompressed;
        chunk_sizes[at] = chunk_size;
        chunk_offsets_known = read_data;
        chunk_message_offsets.clear();
        if (read_data) {
          if (data_len != chunk_size) return fail(at, "an uncompressed chunk's size is wrong");
          const std::string chunk_err = checkChunkRecords(data, &chunk_message_offsets);
          if (!chunk_err.empty()) return fail(at, "chunk: " + chunk_err);
        }
        break;
      }
      case kOpIndexData: {
        const auto count = h.get<uint32_t>("count");
        if (!count || static_cast<uint64_t>(*count) * 12 != data_len) {
          return fail(at, "an index record's count does not match its data");
        }
        for (uint32_t i = 0; i < *count; ++i) {
          uint32_t offset = 0;
          std::memcpy(&offset, data.data() + 12 * i + 8, 4);
          const bool bad = chunk_offsets_known ? chunk_message_offsets.count(offset) == 0
                                               : static_cast<uint64_t>(offset) + 8 > chunk_size;
          if (bad) {
            return fail(at, "an index entry points to chunk byte " + std::to_string(offset) +
                                ", which is no message record");
          }
        }
        break;
      }
      case kOpChunkInfo: {
        const auto chunk_pos = h.get<uint64_t>("chunk_pos");
        const auto count = h.get<uint32_t>("count");
        if (!chunk_pos || !count || static_cast<uint64_t>(*count) * 8 != data_len) {
          return fail(at, "a chunk info record is malformed");
        }
        chunk_refs.emplace_back(at, *chunk_pos);
        break;
      }
      default:
        break;
    }
    pos += data_len;
  }
  if (index_pos && *index_pos != 0 && record_starts.count(*index_pos) == 0) {
    return fail(kVersionLen, "index_pos " + std::to_string(*index_pos) + " is no record");
  }
  for (const auto& [at, chunk_pos] : chunk_refs) {
    if (chunk_sizes.count(chunk_pos) == 0) {
      return fail(at, "chunk_pos " + std::to_string(chunk_pos) + " is no chunk");
    }
  }
  return Status::success();
}

}  // namespace omnilivo
