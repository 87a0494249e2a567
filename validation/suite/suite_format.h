#pragma once
// Number formatting shared by the suite's tables and log lines.

#include <string>

namespace omnilivo {

/// One double through a printf format ("%.4f", "%.0f%%"...); the text is cut at 63 characters.
std::string formatNumber(const char* fmt, double v);

}  // namespace omnilivo
