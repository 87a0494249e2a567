#pragma once
// Mathematical constants shared across layers (C++17 has no std::numbers).

namespace omnilivo {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace omnilivo
