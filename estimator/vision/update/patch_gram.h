#pragma once
// The normal equations of one patch (patch_noise.h) from its compact samples (PatchSamples,
// photometric_residual.h). The patch's rows H = F K_H, its shared-error directions G = F K_G and
// its residuals r = F e_r are fixed linear maps K of the n x 9 sample features F, so
//   M = [H G r]^T [H G r] = K^T (F^T F) K,
// and the n rows enter only through the 9 x 9 feature Gram F^T F: 45 dot products over the
// samples, instead of forming the rows (n x (6 + N_c)) and the dot products of their columns.

#include <Eigen/Core>

#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {

using FeatureGram = Eigen::Matrix<double, kNumPatchFeatures, kNumPatchFeatures>;

/// F^T F over the features the samples hold (gradients only with samples.jacobian, reference
/// gradients only with samples.reference_jacobian; the others' rows and columns are zero).
FeatureGram featureGram(const PatchSamples& samples);

/// Columns K (kNumPatchFeatures x c) of one patch's stacked rows, and M = K^T Φ K.
using ColumnMap =
    Eigen::Matrix<double, kNumPatchFeatures, Eigen::Dynamic, 0, kNumPatchFeatures, 16>;
using ColumnGram = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 16, 16>;
ColumnGram columnGram(const FeatureGram& phi, const ColumnMap& K);

}  // namespace omnilivo
