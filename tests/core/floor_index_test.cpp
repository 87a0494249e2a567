// floorIndex (estimator/core/floor_index.h) equals std::floor on the voxel keys' domain: random
// magnitudes from 1e-3 to 1e15, both signs, integers, values next to integers.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "estimator/core/floor_index.h"

namespace omnilivo {
namespace {

RC_GTEST_PROP(FloorIndex, EqualsStdFloor, ()) {
  const double magnitude = std::pow(10.0, *rc::gen::inRange(-3, 16));
  const double fraction = *rc::gen::inRange(0, 1 << 20) / static_cast<double>(1 << 20);
  const double sign = *rc::gen::arbitrary<bool>() ? 1.0 : -1.0;
  double x = sign * magnitude * fraction;
  switch (*rc::gen::inRange(0, 4)) {
    case 0:
      x = std::round(x);
      break;  // an integer
    case 1:
      x = std::nextafter(std::round(x), std::numeric_limits<double>::infinity());
      break;
    case 2:
      x = std::nextafter(std::round(x), -std::numeric_limits<double>::infinity());
      break;
    default:
      break;
  }
  RC_ASSERT(floorIndex(x) == static_cast<int64_t>(std::floor(x)));
}

TEST(FloorIndex, Edges) {
  EXPECT_EQ(floorIndex(0.0), 0);
  EXPECT_EQ(floorIndex(-0.0), 0);
  EXPECT_EQ(floorIndex(-1e-300), -1);
  EXPECT_EQ(floorIndex(-1.0), -1);
  EXPECT_EQ(floorIndex(-1.5), -2);
  EXPECT_EQ(floorIndex(2.999999), 2);
  EXPECT_EQ(floorIndex(-1e15 - 0.5), -1000000000000001);
}

}  // namespace
}  // namespace omnilivo
