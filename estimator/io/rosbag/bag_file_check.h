#pragma once
// Structural check of a ROS1 bag (format 2.0) before rosbag_storage touches it. rosbag trusts the
// field lengths inside record headers: ros::Header::parse (cpp_common) accepts any field length
// up to 1e6 without comparing it to the bytes left, so one corrupt length makes Bag::open read
// past its buffer and crash. This walk checks every top-level record (header fields inside the
// header, data inside the file, a known op code) and, optionally, the records inside uncompressed
// chunks (which costs one read of the file). Records inside compressed chunks are checked only by
// the decompressor (bz2 has a CRC). Version 1.2 bags are passed through unchecked.

#include <string>

#include "estimator/core/status.h"

namespace omnilivo {

/// Error names the file, the byte offset and what is inconsistent.
Status checkBagFileStructure(const std::string& path, bool check_uncompressed_chunks = true);

}  // namespace omnilivo
