#pragma once
// Mathematical constants shared across layers (C++17 has no std::numbers).

namespace omnilivo {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace omnilivo
