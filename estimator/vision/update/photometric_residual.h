#pragma once
// Photometric residual rows of one visual point in one current camera, with Jacobians over the
// error-state blocks rot (right perturbation of R_w_b), pos and one tau column per involved
// camera, so that the VIO update stacks them into H of width 6 + N_c (paper Sec. ESIKF).
//
//   Eq. (9)  intra-camera (reference camera == current camera c):
//            r_k = tau_c I'_c(c_k) - tau_ref W_k
//   Eq. (10) Cross-View migration (reference camera i != current camera j):
//            r_k = tau_i W_k - tau_j I'_j(c_k)
// for every patch sample k (patch_warp.h layout) at pyramid level L:
//   c_k = pi_j(T_cj_w p) / 2^L + o_k        the current sample (level-L pixels),
//   W_k = I'_i(q_k), q_k = pi_i(T_ci_w p) / 2^L + A^-1 o_k 2^L   the reference patch warped by
//         W_H (Eq. 7-8): A = affineWarp(cam_i, cam_j, H_j_i, uv_i, L) from the reference pose
//         T_ci_w (its time, fixed in the map) to the current camera pose T_cj_w (the state, now),
//         plane = (n_w, n_w^T p_w), sampled on level L of the reference pyramid (or of the
//         observation's stored window of it, ReferenceView::origin).
// I' are the vignetting-normalised pyramids (Eq. 5); samples and gradients are bilinear
// (interpolation.h), so the Jacobians are exact derivatives of the residual as computed. They are
// analytic: image gradient times d pixel / d pose, through the projection for c_k and through the
// warp's derivative d A^-1 / d x (photometric_residual_warp.h, projection Hessians of
// camera_model_hessian.h) for q_k. No heap allocation: the rows live inline in PhotometricRows
// (patch_size <= kMaxPatchSize), which the caller reuses from point to point. The VIO update
// takes the same patch in compact form (PatchSamples: 9 features per sample and the linear maps
// to the rows; photometricResidual is photometricSamples expanded through those maps).
//
// What is differentiated: the current body pose x = (R_w_b, p_w) through T_cj_w = (T_w_b T_b_cj)^-1
// moves both c_k (the current projection) and A (the warp depends on T_cj_w through Eq. 7), so
//   d r / d x = tau_cur dI'_cur/dx  and  tau_ref dW/dx,  W's derivative through A only: the
// reference pose, image and p are past, fixed in the map. With J^k = tau_k d I_k / d x (Eq. 10b):
//   Eq. (10): d r/dx = J^i - J^j (J_coupled exactly as Eq. 10b, signs from r = tau_i W - tau_j
//   I_j); Eq. (9):  d r/dx = J^c - J^ref.
// ResidualOptions::reference_jacobian = false drops J^i / J^ref (the reference patch treated as
// a constant, as FAST-LIVO2 does; then the Jacobian is not the exact derivative any more).
// Exposure: d r/d tau_j = -I'_j, d r/d tau_i = W (Eq. 10b); d r/d tau_c = I'_c (Eq. 9). The
// reference tau is the state's tau_i for Eq. (10) (Eq. 10b differentiates it) and the stored
// observation tau for Eq. (9) (tau_ref of the reference frame, a constant); ReferenceTau
// overrides either. The sign convention is the filter's: r(x [+] dx) ~= r(x) + J dx.
//
// All or nothing per point: a point behind or outside the current camera, whose reference
// sample leaves the reference image, or whose warp is degenerate gives no rows and a status.

#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/core/state.h"
#include "estimator/vision/camera/camera_model.h"
#include "estimator/vision/image/patch_warp.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/visual_point.h"

namespace omnilivo {

enum class ResidualKind {
  kIntraCamera,  // Eq. (9)
  kCrossView,    // Eq. (10)
};

enum class ResidualStatus {
  kOk,
  kInvalidInput,      // null camera/image, level beyond a pyramid, tau index outside the state,
                      // non-finite input, or the kind does not match the camera ids
  kBehindCurrent,     // p is behind the current camera
  kOutsideCurrent,    // p (or its patch at this level, with the border) is outside the image
  kReferenceInvalid,  // p does not project into the reference camera
  kDegenerateWarp,    // no plane homography (plane through a camera centre, grazing view)
  kReferenceOutside,  // a warped reference sample falls outside the reference image
  kWarpScale,         // the warp stretches or shrinks the patch beyond max_warp_scale
};
const char* toString(ResidualStatus status);

/// The reference observation's side: camera i at its time t_i (fixed, not in the state).
struct ReferenceView {
  int cam_id = 0;
  const CameraModel* camera = nullptr;
  const ImagePyramid* image = nullptr;                      // normalised pyramid at t_i
  Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();  // world -> camera i at t_i
  double tau = 1.0;                                         // stored tau at t_i
  // null: image->levels are whole frames. Else origin[l] (l < image->numLevels()) is the frame
  // pixel (level-l pixels) of image->levels[l]'s top-left pixel: the levels are windows of the
  // frame (VisualObservation::image_origin), and a sample outside the window is kReferenceOutside.
  const Eigen::Vector2i* origin = nullptr;
};

/// ReferenceView of a visual-point observation (its image may be null: then kInvalidInput; so is
/// an image_origin that is neither empty nor one entry per level).
ReferenceView makeReferenceView(const VisualObservation& obs, const CameraModel& camera);

/// The current camera j: its model, this frame's normalised pyramid and its extrinsic.
struct CurrentView {
  int cam_id = 0;
  const CameraModel* camera = nullptr;
  const ImagePyramid* image = nullptr;
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();  // camera -> body
};

struct ResidualOptions {
  int level = 0;  // pyramid level L (coarse-to-fine: pixel coordinates scaled by 2^-L)
  int patch_size = kDefaultPatchSize;
  bool reference_jacobian = true;  // include J^i / J^ref (see the header comment)
  enum class ReferenceTau {
    kByKind,  // Eq. (9): stored; Eq. (10): state
    kStored,  // ReferenceView::tau, no column
    kState,   // x.tau[ref cam], with a column (merged with the current one when equal)
  };
  ReferenceTau reference_tau = ReferenceTau::kByKind;
  double border = 0.0;  // level-L pixels the current patch keeps from the image edge
  // > 1: no rows when a singular value of the warp B (current -> reference offsets, the same
  // level) is outside [1 / max_warp_scale, max_warp_scale]: the reference then holds the patch
  // at a very different resolution (a wall seen at a grazing angle by another camera), and its
  // warped samples are a blurred or aliased copy of what the current camera sees. 0: off.
  double max_warp_scale = 0.0;
  // false: the values only (r, current, reference, the uv and tau fields); the Jacobian blocks
  // J_rot, J_pos, J_tau and J_shift are left with zero rows and no gradient is formed (the
  // update's error evaluations). Implies no reference Jacobian.
  bool jacobian = true;
};

/// The one rule for max_warp_scale (vio_update.cpp's validate, the YAML reader): 0 (off) or a
/// finite value > 1.
inline bool validMaxWarpScale(double s) { return s == 0.0 || (s > 1.0 && std::isfinite(s)); }

/// The singular values (largest first) of a 2x2 matrix, in closed form.
Eigen::Vector2d singularValues2x2(const Eigen::Matrix2d& M);

/// Largest patch side photometricResidual takes (larger: kInvalidInput); vio_update.h allows 32.
constexpr int kMaxPatchSize = 32;
constexpr int kMaxPatchRows = kMaxPatchSize * kMaxPatchSize;

/// The features of one patch sample k, the columns of PatchSamples::F. Every row of a patch is a
/// fixed linear map of them: with o_k = (o_u, o_v) the sample's offset and g_cur, g_ref the
/// current and reference image gradients at c_k and q_k (level-L pixels),
///   r_k                     = a_cur I'_cur(c_k) + a_ref W_k             (the residual feature)
///   d r_k / d [dθ, dp]      = [g_cur, g_ref o_u, g_ref o_v] K_pose      (Eq. 10b, K_pose 6 x 6:
///                             rows a_cur 2^-L d c / d x, then a_ref dB/dx's columns u and v)
///   d r_k / d tau           = s_cur I'_cur(c_k), s_ref W_k              (Eq. 9, 10b)
///   d r_k / d s (shift)     = a_cur 2^-L g_cur                          (patch_noise.h)
/// so a patch's normal equations need only the Gram matrix of these 9 features
/// (patch_gram.h), not its n rows of width 6 + N_c.
enum PatchFeature : int {
  kFeatGcu,        // g_cur u
  kFeatGcv,        // g_cur v
  kFeatGruOu,      // g_ref u * o_u
  kFeatGrvOu,      // g_ref v * o_u
  kFeatGruOv,      // g_ref u * o_v
  kFeatGrvOv,      // g_ref v * o_v
  kFeatCurrent,    // I'_cur(c_k)
  kFeatReference,  // W_k
  kFeatResidual,   // r_k
  kNumPatchFeatures
};
static_assert(kFeatGrvOv == 5, "the pose map's rows are the first six features");

/// One point's patch in that compact form (what the VIO update uses). Storage is inline
/// (kMaxPatchRows x 9, ~74 kB): keep one and reuse it for every point.
struct PatchSamples {
  using Features = Eigen::Matrix<double, Eigen::Dynamic, kNumPatchFeatures, Eigen::ColMajor,
                                 kMaxPatchRows, kNumPatchFeatures>;

  ResidualKind kind = ResidualKind::kIntraCamera;
  int cam_cur = -1, cam_ref = -1;
  int level = 0;
  int patch_size = 0;
  bool jacobian = false;                // the gradient features are filled (else left unset)
  bool reference_jacobian = false;      // ... and g_ref's (zero when jacobian but not this)
  double tau_cur = 0.0, tau_ref = 0.0;  // the exposures used
  double a_cur = 0.0, a_ref = 0.0;      // r = a_cur I_cur + a_ref W
  double s_cur = 0.0, s_ref = 0.0;      // d r / d tau_cur = s_cur I_cur, d r / d tau_ref = s_ref W
  double scale = 1.0;                   // 2^-L
  std::vector<int> tau_cams;            // camera of each tau column (as PhotometricRows)
  int ref_col = -1;                     // the tau column s_ref W goes to (-1: none)
  Eigen::Matrix<double, 6, 6> K_pose = Eigen::Matrix<double, 6, 6>::Zero();
  // Where sample k was taken (level-L pixels): c0 + o_k and q0 + B o_k (minus origin_i in
  // the reference's stored window).
  Eigen::Vector2d c0 = Eigen::Vector2d::Zero(), q0 = Eigen::Vector2d::Zero();
  Eigen::Matrix2d B = Eigen::Matrix2d::Identity();
  Features F;

  int rows() const { return static_cast<int>(F.rows()); }
  Eigen::Vector2d offset(int k) const;
  Eigen::Vector2d currentUv(int k) const { return c0 + offset(k); }
  Eigen::Vector2d referenceUv(int k) const { return q0 + B * offset(k); }
};

/// The same point's samples, with the same status rules as photometricResidual (which expands
/// them into rows). samples is cleared (rows() == 0) on failure.
ResidualStatus photometricSamples(ResidualKind kind, const Eigen::Vector3d& p_w,
                                  const Eigen::Vector3d& n_w, const ReferenceView& ref,
                                  const CurrentView& cur, const NavState& x,
                                  const ResidualOptions& options, PatchSamples* samples);

/// The maps from the features to the rows' columns (the table above), kNumPatchFeatures rows
/// each: the pose (6 columns), tau column `col` of samples.tau_cams, the shift (2), the relative
/// gain tau_cur I_cur (patch_noise.h) and the residual.
Eigen::Matrix<double, kNumPatchFeatures, 6> poseMap(const PatchSamples& samples);
Eigen::Matrix<double, kNumPatchFeatures, 1> tauMap(const PatchSamples& samples, int col);
Eigen::Matrix<double, kNumPatchFeatures, 2> shiftMap(const PatchSamples& samples);
Eigen::Matrix<double, kNumPatchFeatures, 1> gainMap(const PatchSamples& samples);
Eigen::Matrix<double, kNumPatchFeatures, 1> residualMap();

/// The rows of one point: n = patch_size^2 rows, Jacobian columns rot (3), pos (3) and one per
/// entry of tau_cams. Storage is inline (capacity kMaxPatchRows rows, ~90 kB), so filling it never
/// allocates: keep one and reuse it for every point.
struct PhotometricRows {
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxPatchRows, 1>;
  using Columns3 = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxPatchRows, 3>;
  using TauColumns = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxPatchRows, 2>;
  using Columns2 = Eigen::Matrix<double, Eigen::Dynamic, 2, 0, kMaxPatchRows, 2>;

  ResidualKind kind = ResidualKind::kIntraCamera;
  int cam_cur = -1, cam_ref = -1;
  int level = 0;
  Column r;
  Columns3 J_rot;             // d r / d dθ
  Columns3 J_pos;             // d r / d dp_w
  std::vector<int> tau_cams;  // camera of each J_tau column (at most 2)
  TauColumns J_tau;           // n x tau_cams.size()
  // d r / d s: the rows' derivative w.r.t. a shift s of the whole current patch by s level-0
  // pixels (a_cur 2^-L g_cur per sample): the direction of a patch-wide misalignment error
  // (vio_update.h, VioUpdateConfig::patch_shift_sigma_px).
  Columns2 J_shift;
  // Diagnostics: the samples (without tau) and where they were taken (level-L pixels).
  Column current, reference;  // I'_cur(c_k) and W_k
  std::vector<Eigen::Vector2d> current_uv, reference_uv;
  double tau_cur = 0.0, tau_ref = 0.0;  // the exposures used
  PatchSamples samples;                 // what the rows were expanded from

  int rows() const { return static_cast<int>(r.size()); }
};

/// Eq. (9): requires ref.cam_id == cur.cam_id. p_w is the map point, n_w its plane normal (any
/// non-zero length). Fills rows (cleared on failure).
ResidualStatus intraCameraResidual(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                   const ReferenceView& ref, const CurrentView& cur,
                                   const NavState& x, const ResidualOptions& options,
                                   PhotometricRows* rows);

/// Eq. (10): requires ref.cam_id != cur.cam_id. Fills rows (cleared on failure).
ResidualStatus crossViewResidual(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                 const ReferenceView& ref, const CurrentView& cur,
                                 const NavState& x, const ResidualOptions& options,
                                 PhotometricRows* rows);

/// Either of the above by kind.
ResidualStatus photometricResidual(ResidualKind kind, const Eigen::Vector3d& p_w,
                                   const Eigen::Vector3d& n_w, const ReferenceView& ref,
                                   const CurrentView& cur, const NavState& x,
                                   const ResidualOptions& options, PhotometricRows* rows);

/// The blocks of the photometric H in column order: rot, pos, tau(0) .. tau(N_c - 1)
/// (for LinearizedMeasurement, esikf_measurement.h).
std::vector<StateBlock> photometricBlocks(const StateLayout& layout);

/// Row k of rows as a dense row over photometricBlocks' columns (width 6 + num_cameras);
/// tau columns of cameras >= num_cameras are dropped.
Eigen::RowVectorXd photometricRow(const PhotometricRows& rows, int k, int num_cameras);

}  // namespace omnilivo
