#pragma once
// Host byte order, for the codecs of sensor_msgs data (declared little- or big-endian per message).

#include <cstdint>
#include <cstring>

namespace omnilivo::byte_order {

inline bool hostIsBigEndian() {
  const uint16_t probe = 1;
  uint8_t first = 0;
  std::memcpy(&first, &probe, 1);
  return first == 0;
}

}  // namespace omnilivo::byte_order
