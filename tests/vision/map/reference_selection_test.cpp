// Eq. (4b): the reference re-selection returns the brute-force argmin of the mean photometric
// error over exposure-compensated patches (tau * I'), and prefers an observation of the current
// camera when there is one.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>
#include <limits>

#include "estimator/vision/map/migration.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::genUniform;

// Observations of one radiance patch with per-observation noise and exposure, from 3 cameras.
rc::Gen<std::vector<VisualObservation>> genObservations(int min_n, int max_n) {
  return rc::gen::exec([=] {
    const int n = *vision_test::genInt(min_n, max_n + 1);
    const int size = *rc::gen::element(4, 8);
    std::vector<double> radiance(size * size);
    for (double& b : radiance) b = *genUniform(20, 230);
    std::vector<VisualObservation> obs(n);
    for (int k = 0; k < n; ++k) {
      obs[k].cam_id = *vision_test::genInt(0, 3);
      obs[k].t_ns = *vision_test::genInt(0, 1000);
      obs[k].tau = *genUniform(0.5, 2.0);
      const double noise = *genUniform(0, 20);
      std::vector<float> patch(size * size);
      for (int s = 0; s < size * size; ++s) {
        patch[s] = static_cast<float>((radiance[s] + noise * std::sin(7.3 * s + k)) / obs[k].tau);
      }
      obs[k].patch.patch_size = size;
      obs[k].patch.levels = {patch};
    }
    return obs;
  });
}

double bruteForceError(const std::vector<VisualObservation>& obs, int k) {
  const auto& I_k = obs[k].patch.levels[0];
  double sum = 0;
  for (size_t m = 0; m < obs.size(); ++m) {
    if (static_cast<int>(m) == k) continue;
    const auto& I_m = obs[m].patch.levels[0];
    for (size_t s = 0; s < I_k.size(); ++s) {
      const double d = obs[k].tau * I_k[s] - obs[m].tau * I_m[s];
      sum += d * d;
    }
  }
  return obs.size() > 1 ? sum / (obs.size() - 1) : 0.0;
}

RC_GTEST_PROP(ReferenceSelection, ReturnsTheArgminOfEq4b, ()) {
  const auto obs = *genObservations(1, 8);
  ReferenceSelectionConfig config;
  config.prefer_current_camera = false;
  const ReferenceChoice choice = selectReference(obs, 0, config);
  int best = 0;
  for (int k = 0; k < static_cast<int>(obs.size()); ++k) {
    const double error = bruteForceError(obs, k);
    RC_ASSERT(std::abs(meanPhotometricError(obs, k) - error) <= 1e-9 * (1.0 + error));
    if (error < bruteForceError(obs, best)) best = k;
  }
  RC_ASSERT(choice.rule == ReferenceChoice::Rule::kMinError);
  RC_ASSERT(choice.index == best);
  RC_ASSERT(std::abs(choice.error - bruteForceError(obs, best)) <= 1e-9 * (1.0 + choice.error));
}

RC_GTEST_PROP(ReferenceSelection, PrefersTheCurrentCamera, ()) {
  const auto obs = *genObservations(1, 8);
  const int cam_cur = *vision_test::genInt(0, 3);
  for (auto rule : {ReferenceSelectionConfig::CurrentCameraRule::kMostRecent,
                    ReferenceSelectionConfig::CurrentCameraRule::kMinPhotometricError}) {
    ReferenceSelectionConfig config;
    config.current_camera_rule = rule;
    const ReferenceChoice choice = selectReference(obs, cam_cur, config);
    int expected = -1;
    for (int k = 0; k < static_cast<int>(obs.size()); ++k) {
      if (obs[k].cam_id != cam_cur) continue;
      const bool better =
          expected < 0 || (rule == ReferenceSelectionConfig::CurrentCameraRule::kMostRecent
                               ? obs[k].t_ns > obs[expected].t_ns
                               : bruteForceError(obs, k) < bruteForceError(obs, expected));
      if (better) expected = k;
    }
    if (expected >= 0) {
      RC_ASSERT(choice.rule == ReferenceChoice::Rule::kCurrentCamera);
      RC_ASSERT(choice.index == expected);
      RC_ASSERT(obs[choice.index].cam_id == cam_cur);
    } else {
      // No observation from the current camera: the Eq. (4b) argmin over all.
      config.prefer_current_camera = false;
      RC_ASSERT(choice.rule == ReferenceChoice::Rule::kMinError);
      RC_ASSERT(choice.index == selectReference(obs, cam_cur, config).index);
    }
  }
}

// Exposure differences are not photometric error: the same radiance seen with different tau
// has zero error, while comparing raw I' would not.
TEST(ReferenceSelection, ComparesExposureCompensatedIntensities) {
  std::vector<VisualObservation> obs(3);
  for (int k = 0; k < 3; ++k) {
    obs[k].tau = 0.5 + 0.5 * k;
    obs[k].patch.levels = {std::vector<float>(64, static_cast<float>(120.0 / obs[k].tau))};
  }
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(meanPhotometricError(obs, k), 0.0, 1e-6);
  // A fourth, brighter observation is the outlier, never the argmin.
  obs.push_back(obs[0]);
  obs[3].patch.levels[0].assign(64, 300.0f);
  const ReferenceChoice choice = selectReference(obs, -1, ReferenceSelectionConfig{});
  EXPECT_EQ(choice.rule, ReferenceChoice::Rule::kMinError);
  EXPECT_NE(choice.index, 3);
}

TEST(ReferenceSelection, EdgeCases) {
  std::vector<VisualObservation> obs;
  EXPECT_EQ(selectReference(obs, 0, {}).rule, ReferenceChoice::Rule::kNone);
  EXPECT_EQ(selectReference(obs, 0, {}).index, -1);
  obs.resize(2);
  obs[0].cam_id = 1;  // no patch: never chosen
  obs[1].cam_id = 2;
  obs[1].patch.levels = {std::vector<float>(16, 1.0f)};
  EXPECT_EQ(meanPhotometricError(obs, 0), std::numeric_limits<double>::infinity());
  EXPECT_EQ(meanPhotometricError(obs, 1), 0.0);  // no comparable other observation
  EXPECT_EQ(meanPhotometricError(obs, 5), std::numeric_limits<double>::infinity());
  EXPECT_EQ(selectReference(obs, 1, {}).index, 1);
  EXPECT_EQ(selectReference(obs, 1, {}).rule, ReferenceChoice::Rule::kMinError);
  // updateReferenceOnMigration changes the point only on M = 1.
  VisualPoint point(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ());
  for (auto& o : obs) point.addObservation(o, VisualPointConfig{});
  ASSERT_EQ(point.referenceIndex(), 0);
  MigrationDecision no;
  EXPECT_EQ(updateReferenceOnMigration(point, no, {}).rule, ReferenceChoice::Rule::kNone);
  EXPECT_EQ(point.referenceIndex(), 0);
  MigrationDecision yes;
  yes.migrated = true;
  yes.from_cam = 1;
  yes.to_cam = 2;
  EXPECT_EQ(updateReferenceOnMigration(point, yes, {}).rule, ReferenceChoice::Rule::kCurrentCamera);
  EXPECT_EQ(point.referenceIndex(), 1);
}

}  // namespace
}  // namespace omnilivo
