#include "estimator/vision/update/vio_update.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "estimator/vision/update/patch_gram.h"
#include "estimator/vision/update/patch_noise.h"

namespace omnilivo {

ResidualKind VioTrack::kind() const {
  const VisualObservation* ref =
      point != nullptr && ref_index >= 0 && ref_index < point->numObservations()
          ? &point->observations()[ref_index]
          : nullptr;
  return ref != nullptr && ref->cam_id != cam_cur ? ResidualKind::kCrossView
                                                  : ResidualKind::kIntraCamera;
}

Status validate(const VioUpdateConfig& c) {
  auto bad = [](const std::string& field, double v) {
    return Status(Error{"vio." + field + " out of range: " + std::to_string(v)});
  };
  if (c.patch_size < 2 || c.patch_size > 32) return bad("patch_size", c.patch_size);
  if (c.levels < 1 || c.levels > 6) return bad("levels", c.levels);
  if (c.esikf.max_iterations < 1) return bad("max_iterations", c.esikf.max_iterations);
  if (!(c.outlier_mean_sq > 0.0)) return bad("outlier_mean_sq", c.outlier_mean_sq);
  if (!(c.border_px >= 0.0)) return bad("border_px", c.border_px);
  if (!validMaxWarpScale(c.max_warp_scale)) return bad("max_warp_scale", c.max_warp_scale);
  if (!(c.patch_gain_sigma >= 0.0) || !std::isfinite(c.patch_gain_sigma)) {
    return bad("patch_gain_sigma", c.patch_gain_sigma);
  }
  if (!(c.patch_shift_sigma_px >= 0.0) || !std::isfinite(c.patch_shift_sigma_px)) {
    return bad("patch_shift_sigma_px", c.patch_shift_sigma_px);
  }
  if (c.gauge_camera < -1) return bad("gauge_camera", c.gauge_camera);
  if (!(c.max_intensity > 0.0)) return bad("max_intensity", c.max_intensity);
  return validate(c.exposure_scale);
}

std::vector<StateBlock> vioBlocks(const StateLayout& layout, const VioUpdateConfig& config) {
  std::vector<StateBlock> blocks{layout.rot(), layout.pos()};
  if (!config.estimate_tau) return blocks;
  for (int c = 0; c < layout.numCameras(); ++c) {
    if (c != config.gauge_camera) blocks.push_back(layout.tau(c));
  }
  return blocks;
}

namespace {

/// Rows of the tracks at one level and linearisation point.
class Linearizer {
 public:
  Linearizer(const StateLayout& layout, const std::vector<VioCamera>& cameras,
             const std::vector<const CameraModel*>& models, const VioUpdateConfig& config)
      : layout_(layout),
        cameras_(cameras),
        models_(models),
        config_(config),
        blocks_(vioBlocks(layout, config)) {
    tau_col_.assign(static_cast<size_t>(layout.numCameras()), -1);
    int col = 6;
    for (size_t b = 2; b < blocks_.size(); ++b) {
      for (int c = 0; c < layout.numCameras(); ++c) {
        if (layout.tau(c).offset == blocks_[b].offset) tau_col_[static_cast<size_t>(c)] = col;
      }
      ++col;
    }
    camera_of_.assign(static_cast<size_t>(layout.numCameras()), nullptr);
    for (const VioCamera& cam : cameras_) {
      if (cam.cam_id >= 0 && cam.cam_id < layout.numCameras()) {
        camera_of_[static_cast<size_t>(cam.cam_id)] = &cam;
      }
    }
  }

  const std::vector<StateBlock>& blocks() const { return blocks_; }

  /// Residual rows of track t at level L and x; false when the point gives none.
  bool rowsOf(const VioTrack& t, const NavState& x, int level, PatchSamples* rows,
              bool jacobian = true) const {
    if (t.point == nullptr || t.cam_cur < 0 || t.cam_cur >= layout_.numCameras()) return false;
    const VioCamera* cur_cam = camera_of_[static_cast<size_t>(t.cam_cur)];
    if (cur_cam == nullptr || t.ref_index < 0 || t.ref_index >= t.point->numObservations()) {
      return false;
    }
    const VisualObservation& obs = t.point->observations()[static_cast<size_t>(t.ref_index)];
    if (obs.cam_id < 0 || obs.cam_id >= static_cast<int>(models_.size()) ||
        models_[static_cast<size_t>(obs.cam_id)] == nullptr) {
      return false;
    }
    ReferenceView ref = makeReferenceView(obs, *models_[static_cast<size_t>(obs.cam_id)]);
    ref.tau *= t.ref_tau_scale;
    CurrentView cur;
    cur.cam_id = cur_cam->cam_id;
    cur.camera = cur_cam->camera;
    cur.image = cur_cam->image;
    cur.T_b_c = cur_cam->T_b_c;
    ResidualOptions options;
    options.level = level;
    options.patch_size = config_.patch_size;
    options.reference_jacobian = config_.reference_jacobian && jacobian;
    options.jacobian = jacobian;
    options.border = config_.border_px;
    options.max_warp_scale = config_.max_warp_scale;
    if (t.kind() == ResidualKind::kIntraCamera) {
      options.reference_tau =
          config_.intra_reference_tau == VioUpdateConfig::IntraReferenceTau::kState
              ? ResidualOptions::ReferenceTau::kState
              : ResidualOptions::ReferenceTau::kStored;
    } else {
      options.reference_tau =
          config_.cross_reference_tau == VioUpdateConfig::CrossReferenceTau::kState
              ? ResidualOptions::ReferenceTau::kState
              : ResidualOptions::ReferenceTau::kStored;
    }
    if (photometricSamples(t.kind(), t.point->position_w(), t.point->normal_w(), ref, cur, x,
                           options, rows) != ResidualStatus::kOk) {
      return false;
    }
    const int n = rows->rows();
    return !(rows->F.col(kFeatCurrent).head(n).maxCoeff() >= config_.max_intensity ||
             rows->F.col(kFeatReference).head(n).maxCoeff() >= config_.max_intensity);
  }

  /// Adds the rows of `rows` (camera sigma) to m, as one block: A += H^T R^-1 H, b += H^T R^-1 r
  /// (a point with a non-finite value adds nothing). H, G and r are maps of the samples'
  /// features (photometric_residual.h), so the sums come from their Gram (patch_gram.h).
  void accumulate(const PatchSamples& rows, LinearizedMeasurement* m) const {
    const double w = 1.0 / camera_of_[static_cast<size_t>(rows.cam_cur)]->sigma;
    if (!(w > 0.0) || !std::isfinite(w) || !rows.jacobian) return;
    // kState: intra rows tau_c (I_c - W) say nothing about tau (see the config).
    const bool tau_rows =
        rows.kind == ResidualKind::kCrossView ||
        config_.intra_reference_tau == VioUpdateConfig::IntraReferenceTau::kStored;
    // H in compact form: the pose columns and the point's own (at most two) tau columns, whose
    // columns of m are in `target`; the other tau columns of m are zero for this point. Then
    // the shared-error directions G (patch_noise.h) with their sigmas, then r.
    std::array<int, 6 + 2> target{0, 1, 2, 3, 4, 5, -1, -1};
    int width = 6;
    K_.resize(kNumPatchFeatures, 6 + 2 + 3 + 1);
    K_.topLeftCorner<6, 6>() = rows.K_pose;  // poseMap(rows), without its zero rows' copy
    K_.bottomLeftCorner<kNumPatchFeatures - 6, 6>().setZero();
    for (size_t col = 0; col < rows.tau_cams.size() && col < 2 && tau_rows; ++col) {
      const int c = rows.tau_cams[col];
      const int j = c >= 0 && c < layout_.numCameras() ? tau_col_[static_cast<size_t>(c)] : -1;
      if (j < 0) continue;
      int k = 6;
      while (k < width && target[static_cast<size_t>(k)] != j) ++k;
      if (k == width) {
        target[static_cast<size_t>(width++)] = j;
        K_.col(k).setZero();
      }
      K_.col(k) += tauMap(rows, static_cast<int>(col));
    }
    // R = sigma I + G Σ G^T per patch: the shift (sigma_s) and the relative gain (tau_cur
    // I'_cur, sigma_g); both 0: R = sigma I.
    Eigen::Matrix<double, 3, 1> sigmas;
    int k = 0;
    if (config_.patch_shift_sigma_px > 0.0) {
      K_.middleCols<2>(width) = shiftMap(rows);
      sigmas(k++) = config_.patch_shift_sigma_px;
      sigmas(k++) = config_.patch_shift_sigma_px;
    }
    if (config_.patch_gain_sigma > 0.0) {
      K_.col(width + k) = gainMap(rows);
      sigmas(k++) = config_.patch_gain_sigma;
    }
    K_.col(width + k) = residualMap();
    K_.conservativeResize(Eigen::NoChange, width + k + 1);
    const FeatureGram phi = featureGram(rows);
    const ColumnGram M = columnGram(phi, K_);
    double chi2 = 0.0;
    if (!patchNormalEquationsFromGram(M, width, sigmas.head(k), 1.0 / w, &HtWH_, &HtWr_, &chi2)) {
      return;
    }
    for (int a = 0; a < width; ++a) {  // scattered to m's columns (distinct targets)
      const int ta = target[static_cast<size_t>(a)];
      m->HtWr(ta) += HtWr_(a);
      for (int b = 0; b < width; ++b) m->HtWH(ta, target[static_cast<size_t>(b)]) += HtWH_(a, b);
    }
    m->chi2 += chi2;
    m->sum_sq += phi(kFeatResidual, kFeatResidual);
    m->rows += rows.rows();
  }

 private:
  const StateLayout& layout_;
  const std::vector<VioCamera>& cameras_;
  const std::vector<const CameraModel*>& models_;
  const VioUpdateConfig& config_;
  std::vector<StateBlock> blocks_;
  std::vector<int> tau_col_;                 // column of tau(c) in H, -1: not estimated
  std::vector<const VioCamera*> camera_of_;  // by cam_id
  mutable ColumnMap K_;                      // scratch: one point's columns [H G r] (features)
  mutable Eigen::MatrixXd HtWH_;             // scratch: one point's normal equations
  mutable Eigen::VectorXd HtWr_;
};

double sumSq(const PatchSamples& rows) {
  return rows.F.col(kFeatResidual).head(rows.rows()).squaredNorm();
}

/// The best gain g with g c ~= w, c = tau_cur I_cur, w = tau_ref W (0 without a current patch).
double bestGain(const PatchSamples& rows) {
  const int n = rows.rows();
  const auto c = rows.tau_cur * rows.F.col(kFeatCurrent).head(n);
  const double cc = c.squaredNorm();
  return cc > 0.0 ? c.dot(rows.tau_ref * rows.F.col(kFeatReference).head(n)) / cc : 0.0;
}

/// The outlier test's error: the mean squared residual after the best gain g between the two
/// exposure-weighted patches, |g c - w|^2 / n with c = tau_cur I_cur, w = tau_ref W, so that an
/// exposure mismatch (which tau explains) is not an outlier, but a patch whose content differs
/// is. A gain outside [1/4, 4] (no plausible exposure ratio) counts as +inf.
double structureError(const PatchSamples& rows) {
  const int n = rows.rows();
  if (n == 0) return 0.0;
  const auto c = rows.tau_cur * rows.F.col(kFeatCurrent).head(n);
  const auto w = rows.tau_ref * rows.F.col(kFeatReference).head(n);
  const double cc = c.squaredNorm();
  if (!(cc > 0.0)) return w.squaredNorm() / n;
  const double g = c.dot(w) / cc;
  if (!(g >= 0.25 && g <= 4.0)) return std::numeric_limits<double>::infinity();
  return (g * c - w).squaredNorm() / n;
}

/// x_to [-] x_from restricted to (and stacked as) `blocks`.
Eigen::VectorXd blockDifference(const NavState& x_to, const NavState& x_from,
                                const StateLayout& layout, const std::vector<StateBlock>& blocks,
                                int cols) {
  const Eigen::VectorXd d = boxminus(x_to, x_from, layout);
  Eigen::VectorXd out(cols);
  int c = 0;
  for (const StateBlock& b : blocks) {
    out.segment(c, b.size) = d.segment(b.offset, b.size);
    c += b.size;
  }
  return out;
}

}  // namespace

VioUpdateResult vioUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                          const std::vector<VioCamera>& cameras, std::vector<VioTrack>& tracks,
                          const std::vector<const CameraModel*>& models_by_cam,
                          const VioUpdateConfig& config) {
  VioUpdateResult result;
  result.cameras.resize(static_cast<size_t>(std::max(0, layout.numCameras())));
  if (!validate(config).ok() || tracks.empty() || P.rows() != layout.dim() ||
      static_cast<int>(x.tau.size()) != layout.numCameras()) {
    return result;
  }
  int levels = config.levels;
  for (const VioCamera& cam : cameras) {
    if (cam.image != nullptr) levels = std::min(levels, cam.image->numLevels());
  }
  for (const VioTrack& t : tracks) {
    if (t.point == nullptr || t.ref_index < 0 || t.ref_index >= t.point->numObservations()) {
      continue;
    }
    const auto& img = t.point->observations()[static_cast<size_t>(t.ref_index)].image;
    if (img != nullptr) levels = std::min(levels, img->numLevels());
  }
  levels = std::max(levels, 1);

  const Linearizer lin(layout, cameras, models_by_cam, config);
  const NavState x_prior = x;
  const Eigen::MatrixXd P_prior = P;
  NavState x_start = x_prior;
  PatchSamples rows;
  std::vector<char> active(tracks.size(), 0);

  {  // The level-0 error at the prior (reported only).
    double sum = 0.0;
    int n = 0;
    for (const VioTrack& t : tracks) {
      if (lin.rowsOf(t, x_prior, 0, &rows, /*jacobian=*/false)) {
        sum += sumSq(rows);
        n += rows.rows();
      }
    }
    result.mean_sq_before = n > 0 ? sum / n : 0.0;
  }
  for (int level = levels - 1; level >= 0; --level) {
    // The level's track set: those with rows and below the outlier gate at x_start.
    LinearizedMeasurement first(lin.blocks());
    int level_outliers = 0;
    for (size_t i = 0; i < tracks.size(); ++i) {
      active[i] = 0;
      if (!lin.rowsOf(tracks[i], x_start, level, &rows)) continue;
      if (structureError(rows) > config.outlier_mean_sq) {
        ++level_outliers;
        continue;
      }
      active[i] = 1;
      lin.accumulate(rows, &first);
    }
    if (level == 0) result.outliers = level_outliers;
    if (first.rows == 0) continue;
    // Carry the first linearisation from x_start to the prior: b += A (x̂ [-] x_s).
    const Eigen::VectorXd delta =
        blockDifference(x_prior, x_start, layout, lin.blocks(), first.cols());
    first.HtWr += first.HtWH * delta;

    const MeasurementFunction measure = [&](const NavState& x_check, int iteration,
                                            LinearizedMeasurement& m) {
      if (iteration == 1) {
        m = first;
        return true;
      }
      m = LinearizedMeasurement(lin.blocks());
      for (size_t i = 0; i < tracks.size(); ++i) {
        if (active[i] && lin.rowsOf(tracks[i], x_check, level, &rows)) lin.accumulate(rows, &m);
      }
      return m.rows > 0;
    };
    NavState x_level = x_prior;
    Eigen::MatrixXd P_level = P_prior;
    EsikfReport report = esikfUpdate(x_level, P_level, layout, measure, config.esikf);
    // A cost rise at iteration 2 returns "iteration 1's point", which is x_start here.
    if (report.outcome == EsikfOutcome::kCostRose && report.iterations == 1) {
      x_level = x_start;
      x_level.t_ns = x_prior.t_ns;
    }
    result.levels.push_back(report);
    if (!report.updated) continue;
    x_start = x_level;
    if (level == 0) {
      result.esikf = report;
      result.updated = true;
      P = P_level;
    }
  }
  if (!result.updated && !result.levels.empty()) result.esikf = result.levels.back();
  // A coarse level may have moved the state even when the finest level could not run; keep
  // the state consistent with the covariance: only a finest-level update changes (x, P).
  if (result.updated) x = x_start;

  // Posterior figures at level 0: per-track error and inlier flag, per-camera mean (Eq. 19's e).
  const NavState& x_eval = result.updated ? x : x_prior;
  std::vector<double> sum(result.cameras.size(), 0.0);
  std::vector<int> count(result.cameras.size(), 0);
  double total = 0.0;
  int total_rows = 0;
  for (size_t i = 0; i < tracks.size(); ++i) {
    VioTrack& t = tracks[i];
    t.inlier = false;
    t.mean_sq = 0.0;
    if (!lin.rowsOf(t, x_eval, 0, &rows, /*jacobian=*/false)) continue;
    const double sq = sumSq(rows);
    t.mean_sq = rows.rows() > 0 ? sq / rows.rows() : 0.0;
    const size_t c = static_cast<size_t>(t.cam_cur);
    VioCameraStats& cs = result.cameras[c];
    if (structureError(rows) > config.outlier_mean_sq) {
      ++cs.outliers;
      continue;
    }
    t.inlier = true;
    ++cs.points;
    if (t.kind() == ResidualKind::kCrossView) ++cs.cross_view;
    sum[c] += sq;
    count[c] += rows.rows();
    total += sq;
    total_rows += rows.rows();
  }
  for (size_t c = 0; c < result.cameras.size(); ++c) {
    if (count[c] > 0) result.cameras[c].mean_sq = sum[c] / count[c];
    result.points += result.cameras[c].points;
    result.cross_view += result.cameras[c].cross_view;
  }
  result.rows = total_rows;
  result.mean_sq_after = total_rows > 0 ? total / total_rows : 0.0;
  return result;
}

std::vector<ScaleMeasurement> crossViewLogGains(
    const NavState& x, const StateLayout& layout, const std::vector<VioCamera>& cameras,
    const std::vector<VioTrack>& tracks, const std::vector<const CameraModel*>& models_by_cam,
    const VioUpdateConfig& config) {
  std::vector<ScaleMeasurement> out;
  if (!validate(config).ok() || static_cast<int>(x.tau.size()) != layout.numCameras()) return out;
  const Linearizer lin(layout, cameras, models_by_cam, config);
  PatchSamples rows;
  for (const VioTrack& t : tracks) {
    if (t.kind() != ResidualKind::kCrossView) continue;
    if (!lin.rowsOf(t, x, 0, &rows, /*jacobian=*/false)) continue;
    if (structureError(rows) > config.outlier_mean_sq) continue;
    const double g = bestGain(rows);
    if (!(g > 0.0) || !std::isfinite(g)) continue;
    out.push_back(ScaleMeasurement{rows.cam_ref, rows.cam_cur, std::log(g)});
  }
  return out;
}

}  // namespace omnilivo
