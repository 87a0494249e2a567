#include "estimator/vision/patch_gram.h"

namespace omnilivo {

FeatureGram featureGram(const PatchSamples& s) {
  int active[kNumPatchFeatures];
  int f = 0;
  if (s.jacobian) {
    active[f++] = kFeatGcu;
    active[f++] = kFeatGcv;
    if (s.reference_jacobian) {
      for (int a = kFeatGruOu; a <= kFeatGrvOv; ++a) active[f++] = a;
    }
  }
  active[f++] = kFeatCurrent;
  active[f++] = kFeatReference;
  active[f++] = kFeatResidual;
  FeatureGram phi = FeatureGram::Zero();
  const int n = s.rows();
  for (int i = 0; i < f; ++i) {
    const int a = active[i];
    const auto col_a = s.F.col(a).head(n);
    for (int j = i; j < f; ++j) {
      const int b = active[j];
      phi(a, b) = phi(b, a) = col_a.dot(s.F.col(b).head(n));
    }
  }
  return phi;
}

ColumnGram columnGram(const FeatureGram& phi, const ColumnMap& K) {
  const Eigen::Matrix<double, kNumPatchFeatures, Eigen::Dynamic, 0, kNumPatchFeatures, 16> phi_K =
      phi.lazyProduct(K);
  return K.transpose().lazyProduct(phi_K);
}

}  // namespace omnilivo
