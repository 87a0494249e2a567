// The estimator configuration written as preset YAML (estimator_config_yaml.h): reading it back
// gives the same configuration for the presets and for drawn values of every key, and the
// built-in defaults are estimator/config/default.yaml's.

#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/core/math_constants.h"
#include "estimator/io/estimator_config_keys.h"
#include "estimator/io/estimator_config_yaml.h"

namespace omnilivo {
namespace {

using config_keys::Range;

std::string presetPath(const std::string& name) {
  return std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/" + name;
}

/// Draws a value for each key, in its allowed range, with probability 1/2 (else keeps it).
class DrawingVisitor {
 public:
  DrawingVisitor child(const std::string&) { return {}; }
  void real(const std::string&, double* v, const Range& r) {
    if (!draw()) return;
    const double lo = std::isinf(r.lo) ? -1e3 : r.lo;
    const double hi = std::isinf(r.hi) ? lo + 1e3 : r.hi;
    // Uniform in [lo, hi] from a 52-bit integer, nudged inside an open end.
    const double u = static_cast<double>(*rc::gen::inRange<int64_t>(0, int64_t{1} << 52)) /
                     static_cast<double>(int64_t{1} << 52);
    double x = lo + u * (hi - lo);
    if (r.lo_open && x <= r.lo) x = std::nextafter(r.lo, hi);
    if (r.hi_open && x >= r.hi) x = std::nextafter(r.hi, lo);
    *v = x;
  }
  void integer(const std::string&, int* v, const Range& r) {
    if (!draw()) return;
    const int lo = std::isinf(r.lo) ? -1000 : static_cast<int>(r.lo);
    const int hi = std::isinf(r.hi) ? lo + 1000 : static_cast<int>(r.hi);
    *v = *rc::gen::inRange(lo, hi + 1);
  }
  void boolean(const std::string&, bool* v) {
    if (draw()) *v = *rc::gen::arbitrary<bool>();
  }
  template <typename E>
  void choice(const std::string&, E* v, const std::vector<std::pair<const char*, E>>& names) {
    if (draw()) *v = names[*rc::gen::inRange<size_t>(0, names.size())].second;
  }
  void duration(const std::string&, int64_t* v, const Range& r, double ns_per_unit) {
    if (!draw()) return;
    const int64_t lo = r.lo > 0 || r.lo_open ? 1 : 0;
    *v = *rc::gen::inRange<int64_t>(lo, int64_t{1} << 40);  // ns, up to ~18 min
    (void)ns_per_unit;
  }
  void degrees(const std::string&, double* rad, const Range& r_deg) {
    double deg = *rad / kDegToRad;
    real("", &deg, r_deg);
    *rad = deg * kDegToRad;
    // An open end's nudge (a denormal in degrees) must not underflow to the end in radians.
    if (r_deg.lo_open && !(*rad / kDegToRad > r_deg.lo)) {
      *rad = std::nextafter(r_deg.lo * kDegToRad, 1.0);
    }
  }
  void cameraList(const std::string&, std::vector<int>* ids, std::vector<std::string>* names) {
    if (!draw()) return;
    *ids = *rc::gen::container<std::vector<int>>(rc::gen::inRange(0, 8));
    *names = *rc::gen::container<std::vector<std::string>>(
        rc::gen::element<std::string>("cam_front", "cam_left", "cam 2"));
  }
  bool checking() const { return false; }
  bool has(const std::string&) const { return false; }
  void fail(const std::string&, const std::string&) {}

 private:
  static bool draw() { return *rc::gen::arbitrary<bool>(); }
};

/// The cross-field rules of the reader, restored after the draw.
void makeConsistent(EstimatorConfig* c) {
  if (!(c->preprocess.min_range_m < c->preprocess.max_range_m)) {
    c->preprocess.max_range_m = c->preprocess.min_range_m + 1.0;
  }
  if (c->map.map_error_epochs) c->map.map_error_whole_state = false;
  if (c->map.max_points_per_node < c->map.min_points_to_fit) {
    c->map.max_points_per_node = c->map.min_points_to_fit;
  }
  if (c->vision.update.max_warp_scale <= 1.0) c->vision.update.max_warp_scale = 0.0;
  if (c->vision.covariance.sigma_max < c->vision.covariance.sigma_min) {
    std::swap(c->vision.covariance.sigma_max, c->vision.covariance.sigma_min);
  }
}

TEST(EstimatorConfigDefaults, AreTheDefaultPresetsValuesKeyForKey) {
  auto preset = loadEstimatorConfig(presetPath("default.yaml"));
  ASSERT_TRUE(preset.ok()) << preset.error();
  EXPECT_EQ(estimatorConfigToYaml(EstimatorConfig{}), estimatorConfigToYaml(*preset));
}

TEST(EstimatorConfigWrite, EveryPresetReadsBackAsItself) {
  for (const char* name : {"default.yaml", "livo_sim.yaml", "lio_mid360.yaml"}) {
    auto preset = loadEstimatorConfig(presetPath(name));
    ASSERT_TRUE(preset.ok()) << preset.error();
    const std::string text = estimatorConfigToYaml(*preset);
    auto back = parseEstimatorConfig(text, name);
    ASSERT_TRUE(back.ok()) << back.error() << "\n" << text;
    EXPECT_EQ(estimatorConfigToYaml(*back), text) << name;
  }
}

TEST(EstimatorConfigWrite, AnEmptyBaseDoesNotChangeTheResult) {
  // The written file holds every key: read over different defaults, it gives the same config.
  auto preset = loadEstimatorConfig(presetPath("livo_sim.yaml"));
  ASSERT_TRUE(preset.ok()) << preset.error();
  EstimatorConfig other;
  other.lidar.min_residuals = 77;
  other.vision.enabled = !preset->vision.enabled;
  other.map.voxel_size_m = 3.0;
  auto back = parseEstimatorConfig(estimatorConfigToYaml(*preset), "written", other);
  ASSERT_TRUE(back.ok()) << back.error();
  EXPECT_EQ(estimatorConfigToYaml(*back), estimatorConfigToYaml(*preset));
}

RC_GTEST_PROP(EstimatorConfigWrite, DrawnValuesOfEveryKeyReadBackExactly, ()) {
  EstimatorConfig c;
  DrawingVisitor draw;
  config_keys::visitConfig(draw, &c);
  makeConsistent(&c);
  const std::string text = estimatorConfigToYaml(c);
  auto back = parseEstimatorConfig(text, "drawn");
  if (!back.ok()) RC_FAIL(back.error() + "\n" + text);
  RC_ASSERT(estimatorConfigToYaml(*back) == text);
  // The numbers are exact, not only their text: a few fields bit for bit.
  RC_ASSERT(back->lidar.noise.sigma_bearing_rad == c.lidar.noise.sigma_bearing_rad);
  RC_ASSERT(back->packets.sync_tolerance_ns == c.packets.sync_tolerance_ns);
  RC_ASSERT(back->vision.covariance.lambda == c.vision.covariance.lambda);
}

TEST(EstimatorConfigWrite, UnwritablePathIsAnErrorNamingIt) {
  const Status s = writeEstimatorConfig("/nonexistent-dir/config.yaml", EstimatorConfig{});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("/nonexistent-dir/config.yaml"), std::string::npos) << s.error();
}

}  // namespace
}  // namespace omnilivo
