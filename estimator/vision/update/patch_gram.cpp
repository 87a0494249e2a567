#include "estimator/vision/update/patch_gram.h"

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
  // T = Φ K, then M = K^T T (one triangle), in plain loops that skip K's zeros: its pose columns
  // use the six gradient features, the others one or two features each.
  const int c = static_cast<int>(K.cols());
  double T[kNumPatchFeatures][16];
  for (int j = 0; j < c; ++j) {
    for (int a = 0; a < kNumPatchFeatures; ++a) T[a][j] = 0.0;
    for (int b = 0; b < kNumPatchFeatures; ++b) {
      const double k_bj = K(b, j);
      if (k_bj == 0.0) continue;
      for (int a = 0; a < kNumPatchFeatures; ++a) T[a][j] += phi(a, b) * k_bj;
    }
  }
  ColumnGram M(c, c);
  for (int i = 0; i < c; ++i) {
    for (int j = i; j < c; ++j) {
      double sum = 0.0;
      for (int a = 0; a < kNumPatchFeatures; ++a) sum += K(a, i) * T[a][j];
      M(i, j) = M(j, i) = sum;
    }
  }
  return M;
}

}  // namespace omnilivo
