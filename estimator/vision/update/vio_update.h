#pragma once
// The multi-camera VIO update of one frame (paper Alg. 1 lines 4-16): the stacked intra-camera
// (Eq. 9) and Cross-View (Eq. 10, 10b) residuals of the tracked visual points over the error-state
// blocks rot, pos and one tau per estimated camera (width 6 + N_c, the gauge camera's tau left
// out), with R = sigma_c I per camera (Eq. 19-20), solved by the iterated ESIKF (esikf.h, stop on
// cost rise, l_max, 0.001 deg / 0.01 mm) coarse-to-fine over the pyramid levels.
//
// Coarse-to-fine with the one prior: every level L is one esikfUpdate from the prior (x̂^-, P^-);
// its first linearisation is taken at the previous (coarser) level's result x_s and carried to
// x̂^- by the linear model, r(x̂^-) ~= r(x_s) + H (x̂^- [-] x_s), i.e. b += A (x̂^- [-] x_s), so the
// first step lands where Gauss-Newton from x_s does; later iterations linearise where they are.
// Only the finest level's posterior covariance is kept (one use of the images), so P shrinks once.
// Outliers: at the first linearisation of each level a patch whose gain-compensated mean squared
// residual (min_g |g tau_cur I_cur - tau_ref W|^2 / n, g in [1/4, 4], so an exposure mismatch that
// tau explains is not an outlier) exceeds outlier_mean_sq, or which no longer projects, is left
// out of that level (counted at level 0); the same test at the posterior sets VioTrack::inlier.

#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/esikf.h"
#include "estimator/core/state.h"
#include "estimator/core/status.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/visual_point.h"
#include "estimator/vision/update/exposure_scale.h"
#include "estimator/vision/update/photometric_residual.h"

namespace omnilivo {

struct VioUpdateConfig {
  int patch_size = kDefaultPatchSize;
  int levels = 3;  // coarse-to-fine over levels levels-1 .. 0 (at most the pyramids' levels)
  EsikfConfig esikf = defaultVioEsikf();
  bool estimate_tau = true;  // tau_c of every camera but the gauge camera is in H
  // The exposure gauge. kFixedCamera: gauge_camera's tau is never estimated (fixed at 1 for the
  // whole run). kFirstFrame: every tau is estimated (gauge_camera = -1 in vioUpdate); the scale
  // is fixed once, by the first frame's stored references (tau = 1, as FAST-LIVO2 fixes its
  // first frame's exposure), and carried on by Eq. (9)'s stored tau_ref (use with kStored), so
  // a global illumination change is absorbed by every camera alike instead of being pushed into
  // the others' tau. VioModule resolves the mode; vioUpdate only reads gauge_camera.
  enum class Gauge { kFixedCamera, kFirstFrame };
  Gauge gauge = Gauge::kFixedCamera;
  int gauge_camera = 0;  // its tau is never estimated: it fixes the exposure gauge (-1: none)
  bool reference_jacobian = true;  // photometric_residual.h ResidualOptions::reference_jacobian
  // Eq. (9)'s tau_ref. kStored (the paper's letter): the observation's stored tau; intra rows
  // then follow exposure changes over time, but they also hold each camera's tau at the value it
  // had when its observations were made (initially the guess 1), which keeps the ratios between
  // cameras from converging (they stay near the guess; exposure_scale.h corrects that).
  // The presets (default.yaml, livo_sim.yaml) select kStored with kFirstFrame, kStored Cross-View
  // references, the map scale and max_intensity 190: with the outlier gate at 100 that model has
  // the lower ATE and follows the true tau ratios (tests/integration/vio_integration_test.cpp,
  // IlluminationTauRatios...); these struct defaults stay for the unit tests. kState: the camera's
  // exposure is taken as constant between its reference and now, as Eq. (10) already does for
  // the reference camera: r = tau_c (I_c - W) with no tau column, so intra rows constrain the
  // pose only and the Cross-View rows (Eq. 10b's d r / d tau_i, tau_j) fix the ratios.
  enum class IntraReferenceTau { kStored, kState };
  IntraReferenceTau intra_reference_tau = IntraReferenceTau::kState;
  // Eq. (10)'s tau_i of the reference image. kState (the paper's Eq. 10b, d r / d tau_i = W):
  // the state's tau_i now. kStored: the exposure the reference image was taken with (Eq. 18's
  // tau^(k), times the map scale of its camera, VioTrack::ref_tau_scale), no tau_i column; right
  // when camera i's exposure changed since (a step, auto-exposure, the lights).
  enum class CrossReferenceTau { kState, kStored };
  CrossReferenceTau cross_reference_tau = CrossReferenceTau::kState;
  // The per-camera map scale (exposure_scale.h), used by VioModule with kStored intra rows.
  ExposureScaleConfig exposure_scale;
  // Gain-compensated mean r^2 (intensity^2) above which a patch is dropped. The paper notes that
  // several cameras allow stricter photometric thresholds. 100 (10 intensity RMS): patches with a
  // larger error are mostly wrong content (depth edges, occlusions, stale references) and bias
  // the pose along the motion.
  double outlier_mean_sq = 100.0;
  double border_px = 1.0;       // level-L pixels the current patch keeps from the edge
  double max_warp_scale = 0.0;  // photometric_residual.h ResidualOptions (0: off)
  // The patch-wide shift error (patch_noise.h), level-0 pixels: each patch's rows get
  // R = sigma I + sigma_s^2 G G^T instead of sigma I (0: independent rows, the paper's R).
  double patch_shift_sigma_px = 0.0;
  // The patch-wide relative gain error (patch_noise.h): one more column tau_cur I'_cur of G with
  // this std (0: none). A patch then tells tau to within ~patch_gain_sigma, however many rows.
  double patch_gain_sigma = 0.0;
  // A patch with a current or reference sample I' at or above this gives no rows: a clipped
  // sample breaks Eq. (9-10)'s linear exposure model (tau I' = radiance) and biases tau.
  // I' = V I with V <= 1 off-centre, so a clipped 8-bit 255 is I' >= 255 V_min. Default: off.
  double max_intensity = std::numeric_limits<double>::infinity();

  static EsikfConfig defaultVioEsikf() {
    EsikfConfig c;
    c.max_iterations = 10;  // Alg. 1: l_max = 10
    c.rot_threshold_deg = 1e-3;
    c.pos_threshold_mm = 1e-2;
    c.stop_on_cost_rise = true;
    c.cost = EsikfConfig::Cost::kMeanSquared;  // Alg. 1: e = |r|^2 / n_meas
    return c;
  }
};

/// Names the first field out of range.
Status validate(const VioUpdateConfig& config);

/// One current camera of the frame.
struct VioCamera {
  int cam_id = 0;
  const CameraModel* camera = nullptr;
  const ImagePyramid* image = nullptr;                      // this frame's normalised pyramid
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();  // camera -> body
  double sigma = 100.0;  // variance of one residual row of this camera (Eq. 19-20's sigma~)
};

/// One visual point tracked in the frame: its current camera and reference observation, chosen
/// before the update (Eq. 4 / 4b). The kind follows from the cameras.
struct VioTrack {
  const VisualPoint* point = nullptr;
  int cam_cur = -1;    // index into the cameras vector's cam_id
  int ref_index = -1;  // index into point->observations()
  // Filled by vioUpdate: the final (level 0, posterior) mean squared residual and whether the
  // patch passed the outlier gate there.
  double mean_sq = 0.0;
  bool inlier = false;
  // The stored tau of the reference observation is multiplied by this (the map scale m of its
  // camera, exposure_scale.h): tau_ref = ref_tau_scale * tau_stored.
  double ref_tau_scale = 1.0;

  ResidualKind kind() const;
};

struct VioCameraStats {
  int points = 0;                 // tracks with rows at the finest level
  int cross_view = 0;             // ... of which Eq. (10) rows
  int outliers = 0;               // above the outlier gate at the posterior
  std::optional<double> mean_sq;  // posterior mean squared error over the inliers (Eq. 19's e)
};

struct VioUpdateResult {
  bool updated = false;
  EsikfReport esikf;                                 // the finest level's
  std::vector<EsikfReport> levels;                   // per level, coarse first
  int points = 0, cross_view = 0, rows = 0;          // posterior inliers, level 0
  int outliers = 0;                                  // left out by the finest level's gate
  double mean_sq_before = 0.0, mean_sq_after = 0.0;  // level 0, at x̂^- and at the posterior
  std::vector<VioCameraStats> cameras;               // indexed by cam_id (layout.numCameras())
};

/// Updates (x, P) in place. cameras[k].cam_id must be < layout.numCameras(); a track's cam_cur
/// names one of them and its reference observation must carry its image. Never throws.
VioUpdateResult vioUpdate(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                          const std::vector<VioCamera>& cameras, std::vector<VioTrack>& tracks,
                          const std::vector<const CameraModel*>& models_by_cam,
                          const VioUpdateConfig& config);

/// For every Cross-View track that passes the outlier gate at x (level 0): log of the best gain g
/// with g tau_j I'_j ~= tau_i W (ExposureScale's measurement; structureError's g).
std::vector<ScaleMeasurement> crossViewLogGains(
    const NavState& x, const StateLayout& layout, const std::vector<VioCamera>& cameras,
    const std::vector<VioTrack>& tracks, const std::vector<const CameraModel*>& models_by_cam,
    const VioUpdateConfig& config);

/// The error-state blocks of the VIO H: rot, pos, then tau(c) for every c != gauge (if tau is
/// estimated).
std::vector<StateBlock> vioBlocks(const StateLayout& layout, const VioUpdateConfig& config);

}  // namespace omnilivo
