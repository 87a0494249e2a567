#include "validation/suite/suite_format.h"

#include <cstdio>

namespace omnilivo {

std::string formatNumber(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}

}  // namespace omnilivo
