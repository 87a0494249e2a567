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
  // T = Φ K column by column (fixed-size 9 x 9 times 9: unrolled), then M = K^T T, one triangle.
  const int c = static_cast<int>(K.cols());
  Eigen::Matrix<double, kNumPatchFeatures, 16> T;
  for (int j = 0; j < c; ++j) {
    const Eigen::Matrix<double, kNumPatchFeatures, 1> k_j = K.col(j);
    T.col(j).noalias() = phi * k_j;
  }
  ColumnGram M(c, c);
  for (int i = 0; i < c; ++i) {
    const Eigen::Matrix<double, kNumPatchFeatures, 1> k_i = K.col(i);
    for (int j = i; j < c; ++j) M(i, j) = M(j, i) = k_i.dot(T.col(j));
  }
  return M;
}

}  // namespace omnilivo
