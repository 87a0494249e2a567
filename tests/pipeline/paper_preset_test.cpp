// estimator/config/paper.yaml, the paper as written: it loads with the paper's rules and
// parameters, and the ablation suite's `paper` variant (default.yaml plus its overlay) is the
// same configuration, key for key.

#include <gtest/gtest.h>

#include <string>

#include "estimator/io/estimator_config_yaml.h"
#include "validation/suite/suite_spec.h"

namespace omnilivo {
namespace {

const std::string kSource = std::string(OMNILIVO_SOURCE_DIR);

TEST(PaperPreset, HasThePapersRulesAndParameters) {
  const auto c = loadEstimatorConfig(kSource + "/estimator/config/paper.yaml");
  ASSERT_TRUE(c.ok()) << c.error();
  EXPECT_TRUE(c->vision.enabled);
  EXPECT_DOUBLE_EQ(c->map.voxel_size_m, 1.0);               // Sec. IV-C
  EXPECT_DOUBLE_EQ(c->preprocess.downsample_voxel_m, 0.5);  // Sec. IV-C
  EXPECT_EQ(c->vision.max_tracks_per_frame, 150);           // Sec. IV-C
  EXPECT_EQ(c->vision.migration.cross_view_rows, MigrationConfig::CrossViewRows::kOnMigration);
  EXPECT_EQ(c->vision.migration.max_frame_gap, 1);
  EXPECT_EQ(c->vision.reference.rule, ReferenceSelectionConfig::Rule::kEq4b);
  EXPECT_EQ(c->vision.update.cross_reference_tau, VioUpdateConfig::CrossReferenceTau::kState);
  EXPECT_FALSE(c->vision.update.exposure_scale.enabled);
  EXPECT_FALSE(c->vision.model_map_error);
  EXPECT_FALSE(c->map.model_map_error);
  EXPECT_EQ(c->vision.update.max_warp_scale, 0.0);
  EXPECT_GE(c->vision.update.outlier_mean_sq, 1e9);
  EXPECT_GE(c->vision.update.max_intensity, 1e9);
  EXPECT_DOUBLE_EQ(c->vision.covariance.sigma_min, 100.0);  // Eq. (19-20)
  EXPECT_DOUBLE_EQ(c->vision.covariance.sigma_max, 1000.0);
  EXPECT_DOUBLE_EQ(c->vision.covariance.e_max, 100.0);
  EXPECT_DOUBLE_EQ(c->vision.covariance.lambda, 0.3);
  EXPECT_EQ(c->vision.update.esikf.max_iterations, 10);  // Alg. 1
}

TEST(PaperPreset, AblationVariantIsThePreset) {
  const auto suite = loadSuiteYaml(kSource + "/validation/suites/ablation.yaml");
  ASSERT_TRUE(suite.ok()) << suite.error();
  const SuiteVariant* paper = suite->variant("paper");
  ASSERT_NE(paper, nullptr);
  const auto merged = mergeVariantConfig(suite->base_config, paper->config_overlay_yaml);
  ASSERT_TRUE(merged.ok()) << merged.error();
  const auto from_suite = parseEstimatorConfig(*merged, "ablation paper variant");
  ASSERT_TRUE(from_suite.ok()) << from_suite.error();
  const auto preset = loadEstimatorConfig(kSource + "/estimator/config/paper.yaml");
  ASSERT_TRUE(preset.ok()) << preset.error();
  EXPECT_EQ(estimatorConfigToYaml(*from_suite), estimatorConfigToYaml(*preset));
}

}  // namespace
}  // namespace omnilivo
