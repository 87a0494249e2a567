#include "estimator/vision/update/photometric_residual.h"

#include <algorithm>
#include <cmath>

#include "estimator/vision/image/interpolation.h"
#include "estimator/vision/update/photometric_residual_warp.h"

namespace omnilivo {

const char* toString(ResidualStatus status) {
  switch (status) {
    case ResidualStatus::kOk:
      return "ok";
    case ResidualStatus::kInvalidInput:
      return "invalid input";
    case ResidualStatus::kBehindCurrent:
      return "behind the current camera";
    case ResidualStatus::kOutsideCurrent:
      return "outside the current image";
    case ResidualStatus::kReferenceInvalid:
      return "not visible in the reference camera";
    case ResidualStatus::kDegenerateWarp:
      return "degenerate warp";
    case ResidualStatus::kReferenceOutside:
      return "warped patch outside the reference image";
    case ResidualStatus::kWarpScale:
      return "warp scale beyond max_warp_scale";
  }
  return "?";
}

Eigen::Vector2d singularValues2x2(const Eigen::Matrix2d& M) {
  // sigma^2 are the eigenvalues of M^T M: (f +- sqrt(f^2 - 4 det^2)) / 2, f = |M|_F^2.
  const double f = M.squaredNorm(), det = M.determinant();
  const double root = std::sqrt(std::max(0.0, f * f - 4.0 * det * det));
  return Eigen::Vector2d(std::sqrt(0.5 * (f + root)), std::sqrt(std::max(0.0, 0.5 * (f - root))));
}

ReferenceView makeReferenceView(const VisualObservation& obs, const CameraModel& camera) {
  ReferenceView ref;
  ref.cam_id = obs.cam_id;
  ref.camera = &camera;
  ref.image = obs.image.get();
  ref.T_c_w = obs.T_c_w;
  ref.tau = obs.tau;
  if (!obs.image_origin.empty()) {
    if (obs.image == nullptr ||
        static_cast<int>(obs.image_origin.size()) != obs.image->numLevels()) {
      ref.image = nullptr;  // inconsistent window: kInvalidInput
    } else {
      ref.origin = obs.image_origin.data();
    }
  }
  return ref;
}

namespace {

bool validInputs(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w, const ReferenceView& ref,
                 const CurrentView& cur, const NavState& x, const ResidualOptions& o) {
  const int L = o.level;
  return ref.camera != nullptr && cur.camera != nullptr && ref.image != nullptr &&
         cur.image != nullptr && L >= 0 && L < ref.image->numLevels() &&
         L < cur.image->numLevels() && o.patch_size >= 1 && o.patch_size <= kMaxPatchSize &&
         p_w.allFinite() && n_w.allFinite() && n_w.norm() > 1e-9 &&
         ref.T_c_w.matrix().allFinite() && cur.T_b_c.matrix().allFinite() && x.R_w_b.allFinite() &&
         x.p_w.allFinite() && std::isfinite(ref.tau) && cur.cam_id >= 0 &&
         cur.cam_id < static_cast<int>(x.tau.size()) && std::isfinite(x.tau[cur.cam_id]) &&
         std::isfinite(o.border);
}

bool referenceTauFromState(ResidualKind kind, ResidualOptions::ReferenceTau rule) {
  switch (rule) {
    case ResidualOptions::ReferenceTau::kStored:
      return false;
    case ResidualOptions::ReferenceTau::kState:
      return true;
    case ResidualOptions::ReferenceTau::kByKind:
      break;
  }
  return kind == ResidualKind::kCrossView;
}

// Inline storage and vectors that keep their capacity: no allocation once the vectors have
// held one patch.
void resizeRows(int n, int tau_cols, PhotometricRows* rows, bool jacobian) {
  const int n_jacobian = jacobian ? n : 0;
  rows->r.resize(n);
  rows->J_rot.resize(n_jacobian, 3);
  rows->J_pos.resize(n_jacobian, 3);
  rows->J_tau.setZero(n_jacobian, tau_cols);
  rows->J_shift.resize(n_jacobian, 2);
  rows->current.resize(n);
  rows->reference.resize(n);
  rows->current_uv.resize(static_cast<size_t>(n));
  rows->reference_uv.resize(static_cast<size_t>(n));
}

// A CV_32FC1 sample (interpolateBilinear32f) or the generic one for other types.
inline bool sample(const cv::Mat& image, bool is_float, const Eigen::Vector2d& uv, double* value,
                   Eigen::RowVector2d* grad) {
  return is_float ? interpolateBilinear32f(image, uv, value, grad)
                  : interpolateBilinear(image, uv, value, grad);
}

/// The reference side: a stored window (CV_16FC1, visual_point.h) or a whole frame.
inline bool sampleReference(const cv::Mat& image, bool is_half, bool is_float,
                            const Eigen::Vector2d& uv, double* value, Eigen::RowVector2d* grad) {
  return is_half ? interpolateBilinear16f(image, uv, value, grad)
                 : sample(image, is_float, uv, value, grad);
}

void clearSamples(PatchSamples* s) {
  s->F.resize(0, kNumPatchFeatures);
  s->tau_cams.clear();
  s->ref_col = -1;
  s->jacobian = s->reference_jacobian = false;
}

}  // namespace

Eigen::Vector2d PatchSamples::offset(int k) const {
  const int n_side = std::max(1, patch_size), half = n_side / 2;
  return Eigen::Vector2d(k % n_side - half, k / n_side - half);
}

ResidualStatus photometricSamples(ResidualKind kind, const Eigen::Vector3d& p_w,
                                  const Eigen::Vector3d& n_w, const ReferenceView& ref,
                                  const CurrentView& cur, const NavState& x,
                                  const ResidualOptions& options, PatchSamples* s) {
  clearSamples(s);
  s->kind = kind;
  s->cam_cur = cur.cam_id;
  s->cam_ref = ref.cam_id;
  s->level = options.level;
  s->patch_size = options.patch_size;
  if (!validInputs(p_w, n_w, ref, cur, x, options)) return ResidualStatus::kInvalidInput;
  if ((kind == ResidualKind::kIntraCamera) != (ref.cam_id == cur.cam_id)) {
    return ResidualStatus::kInvalidInput;
  }
  const bool ref_tau_in_state = referenceTauFromState(kind, options.reference_tau);
  if (ref_tau_in_state && (ref.cam_id < 0 || ref.cam_id >= static_cast<int>(x.tau.size()) ||
                           !std::isfinite(x.tau[ref.cam_id]))) {
    return ResidualStatus::kInvalidInput;
  }
  const int L = options.level;
  const double scale = std::ldexp(1.0, -L);  // level-0 -> level-L pixels

  // Current side: c_k = pi_j(T_cj_w p) / 2^L + o_k.
  const CurrentCameraPose pose = currentCameraPose(x, cur.T_b_c, p_w);
  Eigen::Vector2d uv_j;
  Eigen::Matrix<double, 2, 3> J_uv_pc;
  const ProjectionStatus status_j = cur.camera->project(pose.p_c, &uv_j, &J_uv_pc);
  if (status_j == ProjectionStatus::kBehind) return ResidualStatus::kBehindCurrent;
  if (status_j != ProjectionStatus::kOk) return ResidualStatus::kOutsideCurrent;
  const cv::Mat& img_j = cur.image->levels[L];
  const int n_side = options.patch_size, half = n_side / 2;
  const Eigen::Vector2d c0 = uv_j * scale;
  {
    const double lo = -half, hi = n_side - 1 - half;
    if (!(c0.x() + lo >= options.border && c0.y() + lo >= options.border &&
          c0.x() + hi <= img_j.cols - 1 - options.border &&
          c0.y() + hi <= img_j.rows - 1 - options.border)) {
      return ResidualStatus::kOutsideCurrent;
    }
  }

  // Reference side: W_k = I'_i(q_k), q_k = uv_i / 2^L + B o_k (frame pixels; minus the window
  // origin when the reference holds windows).
  // B first, its Jacobian (projection Hessian, dB_dx) only for a patch the gate keeps.
  ReferenceWarp warp;
  const ResidualStatus warp_status = computeReferenceWarp(p_w, n_w.normalized(), ref, *cur.camera,
                                                          pose, uv_j, J_uv_pc, L, false, &warp);
  if (warp_status != ResidualStatus::kOk) return warp_status;
  if (options.max_warp_scale > 1.0) {
    const Eigen::Vector2d sv = singularValues2x2(warp.B);
    if (!(sv(0) <= options.max_warp_scale) || !(sv(1) >= 1.0 / options.max_warp_scale)) {
      return ResidualStatus::kWarpScale;
    }
  }
  const bool with_jacobian = options.jacobian;
  const bool with_ref_jacobian = options.reference_jacobian && with_jacobian;
  if (with_ref_jacobian) {
    const ResidualStatus jac_status = addReferenceWarpJacobian(*cur.camera, pose, J_uv_pc, &warp);
    if (jac_status != ResidualStatus::kOk) return jac_status;
  }
  const cv::Mat& img_i = ref.image->levels[L];
  const Eigen::Vector2d origin_i = ref.origin != nullptr
                                       ? Eigen::Vector2d(ref.origin[L].cast<double>())
                                       : Eigen::Vector2d::Zero().eval();

  const double tau_cur = x.tau[cur.cam_id];
  const double tau_ref = ref_tau_in_state ? x.tau[ref.cam_id] : ref.tau;
  s->tau_cur = tau_cur;
  s->tau_ref = tau_ref;
  s->tau_cams.push_back(cur.cam_id);
  const bool separate_ref_column = ref_tau_in_state && ref.cam_id != cur.cam_id;
  if (separate_ref_column) s->tau_cams.push_back(ref.cam_id);
  s->ref_col = ref_tau_in_state ? (separate_ref_column ? 1 : 0) : -1;

  // Signs: Eq. (9) r = tau_c I_c - tau_ref W; Eq. (10) r = tau_i W - tau_j I_j.
  s->s_cur = kind == ResidualKind::kIntraCamera ? 1.0 : -1.0;
  s->s_ref = -s->s_cur;
  s->a_cur = s->s_cur * tau_cur;
  s->a_ref = s->s_ref * tau_ref;
  s->scale = scale;
  // Eq. (10b) per sample: J = a_cur g_cur d c_k / dx + a_ref g_ref d q_k / dx, with
  // d c_k / dx = J_uv_x (level-L pixels) and d q_k / dx = [dB_m o]_m = M_u o_u + M_v o_v:
  // the rows of K_pose.
  s->K_pose.setZero();
  s->K_pose.topRows<2>() = (s->a_cur * scale) * J_uv_pc * pose.J_pc_x;
  if (with_ref_jacobian) {
    for (int m = 0; m < 6; ++m) {
      s->K_pose.block<2, 1>(2, m) = s->a_ref * warp.dB_dx[m].col(0);
      s->K_pose.block<2, 1>(4, m) = s->a_ref * warp.dB_dx[m].col(1);
    }
  }
  s->c0 = c0;
  s->q0 = warp.uv_i * scale;
  s->B = warp.B;
  const int n = n_side * n_side;
  s->F.resize(n, kNumPatchFeatures);
  if (with_jacobian && !with_ref_jacobian) s->F.middleCols<4>(kFeatGruOu).setZero();

  // The current patch has integer offsets: one bilinear cell fraction for all of its samples
  // when the float image holds every cell (the border check above leaves the patch inside).
  const bool float_j = img_j.type() == CV_32FC1, float_i = img_i.type() == CV_32FC1;
  const bool half_i = img_i.type() == CV_16FC1;
  const double cu_first = c0.x() - half, cv_first = c0.y() - half;
  const int iu = static_cast<int>(cu_first), iv = static_cast<int>(cv_first);  // >= 0: floor
  const double fu = cu_first - iu, fv = cv_first - iv;
  const bool one_cell = float_j && iu >= 0 && iv >= 0 && iu + n_side <= img_j.cols - 1 &&
                        iv + n_side <= img_j.rows - 1;
  const Eigen::Vector2d q0 = s->q0;
  const double a_cur = s->a_cur, a_ref = s->a_ref;
  Eigen::RowVector2d g_cur = Eigen::RowVector2d::Zero(), g_ref = Eigen::RowVector2d::Zero();
  for (int y = 0; y < n_side; ++y) {
    const double o_v = y - half;
    const float* row0 = one_cell ? img_j.ptr<float>(iv + y) + iu : nullptr;
    const float* row1 = one_cell ? img_j.ptr<float>(iv + y + 1) + iu : nullptr;
    for (int xk = 0; xk < n_side; ++xk) {
      const int k = y * n_side + xk;
      const double o_u = xk - half;
      double I_cur, I_ref;
      if (one_cell) {
        I_cur = bilinearBlend(row0[xk], row0[xk + 1], row1[xk], row1[xk + 1], fu, fv,
                              with_jacobian ? &g_cur : nullptr);
      } else if (!sample(img_j, float_j, Eigen::Vector2d(c0.x() + o_u, c0.y() + o_v), &I_cur,
                         with_jacobian ? &g_cur : nullptr)) {
        clearSamples(s);
        return ResidualStatus::kOutsideCurrent;
      }
      const Eigen::Vector2d q_k = q0 + warp.B.col(0) * o_u + warp.B.col(1) * o_v;
      if (!sampleReference(img_i, half_i, float_i, q_k - origin_i, &I_ref,
                           with_ref_jacobian ? &g_ref : nullptr)) {
        clearSamples(s);
        return ResidualStatus::kReferenceOutside;
      }
      s->F(k, kFeatCurrent) = I_cur;
      s->F(k, kFeatReference) = I_ref;
      s->F(k, kFeatResidual) = a_cur * I_cur + a_ref * I_ref;
      if (!with_jacobian) continue;
      s->F(k, kFeatGcu) = g_cur(0);
      s->F(k, kFeatGcv) = g_cur(1);
      if (!with_ref_jacobian) continue;
      s->F(k, kFeatGruOu) = g_ref(0) * o_u;
      s->F(k, kFeatGrvOu) = g_ref(1) * o_u;
      s->F(k, kFeatGruOv) = g_ref(0) * o_v;
      s->F(k, kFeatGrvOv) = g_ref(1) * o_v;
    }
  }
  s->jacobian = with_jacobian;
  s->reference_jacobian = with_ref_jacobian;
  return ResidualStatus::kOk;
}

Eigen::Matrix<double, kNumPatchFeatures, 6> poseMap(const PatchSamples& s) {
  Eigen::Matrix<double, kNumPatchFeatures, 6> K =
      Eigen::Matrix<double, kNumPatchFeatures, 6>::Zero();
  K.topRows<6>() = s.K_pose;
  return K;
}

Eigen::Matrix<double, kNumPatchFeatures, 1> tauMap(const PatchSamples& s, int col) {
  Eigen::Matrix<double, kNumPatchFeatures, 1> k =
      Eigen::Matrix<double, kNumPatchFeatures, 1>::Zero();
  if (col == 0) k(kFeatCurrent) = s.s_cur;
  if (col == s.ref_col) k(kFeatReference) += s.s_ref;
  return k;
}

Eigen::Matrix<double, kNumPatchFeatures, 2> shiftMap(const PatchSamples& s) {
  Eigen::Matrix<double, kNumPatchFeatures, 2> K =
      Eigen::Matrix<double, kNumPatchFeatures, 2>::Zero();
  K(kFeatGcu, 0) = K(kFeatGcv, 1) = s.a_cur * s.scale;
  return K;
}

Eigen::Matrix<double, kNumPatchFeatures, 1> gainMap(const PatchSamples& s) {
  Eigen::Matrix<double, kNumPatchFeatures, 1> k =
      Eigen::Matrix<double, kNumPatchFeatures, 1>::Zero();
  k(kFeatCurrent) = s.tau_cur;
  return k;
}

Eigen::Matrix<double, kNumPatchFeatures, 1> residualMap() {
  Eigen::Matrix<double, kNumPatchFeatures, 1> k =
      Eigen::Matrix<double, kNumPatchFeatures, 1>::Zero();
  k(kFeatResidual) = 1.0;
  return k;
}

ResidualStatus photometricResidual(ResidualKind kind, const Eigen::Vector3d& p_w,
                                   const Eigen::Vector3d& n_w, const ReferenceView& ref,
                                   const CurrentView& cur, const NavState& x,
                                   const ResidualOptions& options, PhotometricRows* rows) {
  PatchSamples& s = rows->samples;
  const ResidualStatus status = photometricSamples(kind, p_w, n_w, ref, cur, x, options, &s);
  rows->kind = kind;
  rows->cam_cur = cur.cam_id;
  rows->cam_ref = ref.cam_id;
  rows->level = options.level;
  rows->tau_cams = s.tau_cams;
  rows->tau_cur = s.tau_cur;
  rows->tau_ref = s.tau_ref;
  const int n = status == ResidualStatus::kOk ? s.rows() : 0;
  resizeRows(n, static_cast<int>(s.tau_cams.size()), rows, s.jacobian);
  if (n == 0) {
    rows->tau_cams.clear();
    return status;
  }
  rows->r = s.F.col(kFeatResidual);
  rows->current = s.F.col(kFeatCurrent);
  rows->reference = s.F.col(kFeatReference);
  for (int k = 0; k < n; ++k) {
    rows->current_uv[static_cast<size_t>(k)] = s.currentUv(k);
    rows->reference_uv[static_cast<size_t>(k)] = s.referenceUv(k);
  }
  if (!s.jacobian) return status;
  const Eigen::Matrix<double, Eigen::Dynamic, 6, 0, kMaxPatchRows, 6> J = s.F * poseMap(s);
  rows->J_rot = J.leftCols<3>();
  rows->J_pos = J.rightCols<3>();
  rows->J_shift = s.F * shiftMap(s);
  for (int col = 0; col < static_cast<int>(s.tau_cams.size()); ++col) {
    // s_cur I_cur (+ s_ref W): the same products as the map, without zero terms.
    rows->J_tau.col(col) = s.F * tauMap(s, col);
  }
  return status;
}

ResidualStatus intraCameraResidual(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                   const ReferenceView& ref, const CurrentView& cur,
                                   const NavState& x, const ResidualOptions& options,
                                   PhotometricRows* rows) {
  return photometricResidual(ResidualKind::kIntraCamera, p_w, n_w, ref, cur, x, options, rows);
}

ResidualStatus crossViewResidual(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w,
                                 const ReferenceView& ref, const CurrentView& cur,
                                 const NavState& x, const ResidualOptions& options,
                                 PhotometricRows* rows) {
  return photometricResidual(ResidualKind::kCrossView, p_w, n_w, ref, cur, x, options, rows);
}

std::vector<StateBlock> photometricBlocks(const StateLayout& layout) {
  std::vector<StateBlock> blocks{layout.rot(), layout.pos()};
  for (int c = 0; c < layout.numCameras(); ++c) blocks.push_back(layout.tau(c));
  return blocks;
}

Eigen::RowVectorXd photometricRow(const PhotometricRows& rows, int k, int num_cameras) {
  Eigen::RowVectorXd h = Eigen::RowVectorXd::Zero(6 + std::max(0, num_cameras));
  if (k < 0 || k >= rows.rows()) return h;
  h.segment<3>(0) = rows.J_rot.row(k);
  h.segment<3>(3) = rows.J_pos.row(k);
  for (size_t col = 0; col < rows.tau_cams.size(); ++col) {
    const int cam = rows.tau_cams[col];
    if (cam >= 0 && cam < num_cameras) h(6 + cam) += rows.J_tau(k, static_cast<int>(col));
  }
  return h;
}

}  // namespace omnilivo
