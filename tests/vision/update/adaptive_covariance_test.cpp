// Adaptive photometric covariance (Eq. 19-20): within [sigma_min, sigma_max], monotone in the
// error, geometric convergence (rate 1 - lambda) to the mapped value under a constant error,
// per-camera independence, reset and first-frame rules, and the disabled ("w/o ac") mode.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "estimator/vision/update/adaptive_covariance.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::genUniform;

rc::Gen<AdaptiveCovarianceConfig> genConfig() {
  return rc::gen::exec([] {
    AdaptiveCovarianceConfig c;
    c.sigma_min = *genUniform(1, 500);
    c.sigma_max = c.sigma_min + *genUniform(0, 2000);
    c.e_max = *genUniform(1.5, 400);
    c.lambda = *genUniform(0.01, 1.0);
    c.initial = *rc::gen::arbitrary<bool>() ? AdaptiveCovarianceConfig::Initial::kSigmaMin
                                            : AdaptiveCovarianceConfig::Initial::kFirstMapped;
    return c;
  });
}

// Errors including negative, huge, NaN, infinite and "no rows".
rc::Gen<std::optional<double>> genError() {
  using Opt = std::optional<double>;
  return rc::gen::weightedOneOf<Opt>(
      {{8, rc::gen::map(genUniform(0, 300), [](double e) { return Opt(e); })},
       {1, rc::gen::element<Opt>(Opt(), Opt(std::nan("")),
                                 Opt(std::numeric_limits<double>::infinity()), Opt(-5.0),
                                 Opt(1e12))}});
}

TEST(AdaptiveCovariance, PaperDefaultsAndMapping) {
  const AdaptiveCovarianceConfig c;
  EXPECT_EQ(c.sigma_min, 100.0);
  EXPECT_EQ(c.sigma_max, 1000.0);
  EXPECT_EQ(c.e_max, 100.0);
  EXPECT_EQ(c.lambda, 0.3);
  EXPECT_TRUE(c.enabled);
  EXPECT_TRUE(validate(c).ok());
  EXPECT_DOUBLE_EQ(mappedSigma(1.0, c), 100.0);
  EXPECT_DOUBLE_EQ(mappedSigma(100.0, c), 1000.0);
  EXPECT_DOUBLE_EQ(mappedSigma(50.5, c), 550.0);  // Eq. (19) midpoint
  EXPECT_DOUBLE_EQ(mappedSigma(0.2, c), 100.0);   // clamped below
  EXPECT_DOUBLE_EQ(mappedSigma(5e3, c), 1000.0);  // clamped above
  EXPECT_DOUBLE_EQ(mappedSigma(std::nan(""), c), 1000.0);
  // Eq. (20) by hand: sigma~ = 0.3 * 550 + 0.7 * 100 = 235, then 0.3 * 550 + 0.7 * 235.
  AdaptiveCovariance ac(2);
  EXPECT_DOUBLE_EQ(ac.sigma(0), 100.0);
  EXPECT_DOUBLE_EQ(ac.update(0, 50.5), 235.0);
  EXPECT_DOUBLE_EQ(ac.update(0, 50.5), 0.3 * 550 + 0.7 * 235);
  EXPECT_DOUBLE_EQ(ac.sigma(1), 100.0);                                 // cameras are independent
  EXPECT_DOUBLE_EQ(ac.update(0, std::nullopt), 0.3 * 550 + 0.7 * 235);  // no rows: held
  ac.reset(0);
  EXPECT_DOUBLE_EQ(ac.sigma(0), 100.0);
  EXPECT_DOUBLE_EQ(ac.update(7, 10.0), 1000.0);  // unknown camera: conservative, no crash
  EXPECT_DOUBLE_EQ(ac.sigma(-1), 1000.0);
}

TEST(AdaptiveCovariance, ConfigErrorsNameTheField) {
  AdaptiveCovarianceConfig c;
  c.e_max = 1.0;
  auto r = AdaptiveCovariance::create(3, c);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("e_max"), std::string::npos);
  c = {};
  c.sigma_max = 50;
  EXPECT_NE(validate(c).error().find("sigma_max"), std::string::npos);
  c = {};
  c.lambda = 0;
  EXPECT_NE(validate(c).error().find("lambda"), std::string::npos);
  c = {};
  c.fixed_sigma = -1;
  EXPECT_NE(validate(c).error().find("fixed_sigma"), std::string::npos);
  EXPECT_FALSE(AdaptiveCovariance::create(-1, AdaptiveCovarianceConfig{}).ok());
  EXPECT_TRUE(AdaptiveCovariance::create(3, AdaptiveCovarianceConfig{}).ok());
}

TEST(AdaptiveCovariance, FirstFrameRules) {
  AdaptiveCovarianceConfig c;
  c.initial = AdaptiveCovarianceConfig::Initial::kFirstMapped;
  auto ac = AdaptiveCovariance::create(1, c);
  ASSERT_TRUE(ac.ok());
  EXPECT_DOUBLE_EQ(ac->sigma(0), 100.0);  // before any error: sigma_min
  EXPECT_DOUBLE_EQ(ac->update(0, std::nullopt), 100.0);
  EXPECT_DOUBLE_EQ(ac->update(0, 50.5), 550.0);  // the first error is taken as is
  EXPECT_DOUBLE_EQ(ac->update(0, 1.0), 0.3 * 100 + 0.7 * 550);
  ac->reset();
  EXPECT_DOUBLE_EQ(ac->update(0, 100.0), 1000.0);
}

RC_GTEST_PROP(AdaptiveCovariance, StaysWithinBounds, ()) {
  const AdaptiveCovarianceConfig c = *genConfig();
  auto ac = AdaptiveCovariance::create(3, c);
  RC_ASSERT(ac.ok());
  const auto errors = *rc::gen::container<std::vector<std::optional<double>>>(genError());
  for (size_t t = 0; t < errors.size(); ++t) {
    const int cam = static_cast<int>(t % 3);
    const double sigma = ac->update(cam, errors[t]);
    RC_ASSERT(sigma >= c.sigma_min);
    RC_ASSERT(sigma <= c.sigma_max);
    RC_ASSERT(sigma == ac->sigma(cam));
  }
}

// Two cameras with the same history except the last error: the larger error never gives the
// smaller sigma~ (Eq. 19 is non-decreasing and Eq. 20 keeps the order).
RC_GTEST_PROP(AdaptiveCovariance, MonotoneInTheError, ()) {
  const AdaptiveCovarianceConfig c = *genConfig();
  auto ac = AdaptiveCovariance::create(2, c);
  RC_ASSERT(ac.ok());
  const auto history = *rc::gen::container<std::vector<std::optional<double>>>(genError());
  for (const auto& e : history) {
    ac->update(0, e);
    ac->update(1, e);
  }
  const double e_low = *genUniform(-10, 500);
  const double e_high = e_low + *genUniform(0, 500);
  RC_ASSERT(mappedSigma(e_low, c) <= mappedSigma(e_high, c));
  RC_ASSERT(ac->update(0, e_low) <= ac->update(1, e_high));
}

// Under a constant error e the distance to sigma(e) shrinks exactly by (1 - lambda) per frame.
RC_GTEST_PROP(AdaptiveCovariance, ConvergesGeometricallyToTheMappedValue, ()) {
  const AdaptiveCovarianceConfig c = *genConfig();
  auto ac = AdaptiveCovariance::create(1, c);
  RC_ASSERT(ac.ok());
  const auto warmup = *rc::gen::container<std::vector<std::optional<double>>>(genError());
  for (const auto& e : warmup) ac->update(0, e);
  const double e = *genUniform(0, 300);
  const double target = mappedSigma(e, c);
  double prev = ac->sigma(0);
  const bool first = !std::any_of(warmup.begin(), warmup.end(),
                                  [](const auto& w) { return w && std::isfinite(*w); });
  for (int t = 0; t < 60; ++t) {
    const double now = ac->update(0, e);
    if (t == 0 && first && c.initial == AdaptiveCovarianceConfig::Initial::kFirstMapped) {
      RC_ASSERT(now == target);
    } else {
      RC_ASSERT(std::abs((now - target) - (1 - c.lambda) * (prev - target)) <= 1e-9 * c.sigma_max);
    }
    prev = now;
  }
  RC_ASSERT(std::abs(prev - target) <=
            std::pow(1 - c.lambda, 60) * c.sigma_max + 1e-9 * c.sigma_max);
}

RC_GTEST_PROP(AdaptiveCovariance, DisabledIsConstant, ()) {
  AdaptiveCovarianceConfig c = *genConfig();
  c.enabled = false;
  c.fixed_sigma = *genUniform(1, 5000);
  auto ac = AdaptiveCovariance::create(2, c);
  RC_ASSERT(ac.ok());
  const auto errors = *rc::gen::container<std::vector<std::optional<double>>>(genError());
  RC_ASSERT(ac->sigma(0) == c.fixed_sigma);
  for (const auto& e : errors) {
    RC_ASSERT(ac->update(0, e) == c.fixed_sigma);
    RC_ASSERT(ac->sigma(1) == c.fixed_sigma);
  }
}

}  // namespace
}  // namespace omnilivo
