// The multi-camera VIO update (vio_update.h) on the analytic textured room (vio_test_world.h):
// it pulls a perturbed pose toward the truth, estimates the inverse-exposure ratio of two cameras
// through Cross-View rows, drops large-residual patches, and never increases the covariance.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <memory>
#include <vector>

#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"
#include "estimator/vision/map/migration.h"
#include "estimator/vision/update/track_selection.h"
#include "estimator/vision/update/vio_update.h"
#include "tests/vision/update/vio_test_world.h"

namespace omnilivo {
namespace {

using vio_test::pose;
using vio_test::Room;
using vio_test::rotZ;
using vio_test::stateAt;
using vio_test::TestRig;

constexpr double kDeg = kPi / 180.0;

Eigen::MatrixXd priorCovariance(const StateLayout& L, double rot_std, double pos_std,
                                double tau_std) {
  Eigen::VectorXd d = Eigen::VectorXd::Constant(L.dim(), 1e-2);
  d.segment(L.rot().offset, 3).setConstant(rot_std * rot_std);
  d.segment(L.pos().offset, 3).setConstant(pos_std * pos_std);
  for (int c = 0; c < L.numCameras(); ++c) d(L.tau(c).offset) = tau_std * tau_std;
  return d.asDiagonal();
}

/// Points of every camera seen from T_ref, tracked now by the same camera (intra-camera).
struct IntraSetup {
  Room room;
  TestRig rig;
  std::vector<VisualPoint> points;
  std::vector<int> point_cam;
  std::vector<std::shared_ptr<const ImagePyramid>> current;
  std::vector<VioCamera> cams;
  IntraSetup(int n_cams, const Eigen::Isometry3d& T_ref, const Eigen::Isometry3d& T_true, int step)
      : rig(n_cams) {
    for (int c = 0; c < n_cams; ++c) {
      const Eigen::Isometry3d Twc = rig.T_w_c(T_ref, c);
      auto ref = vio_test::renderPyramid(room, *rig.ptrs[c], Twc, 1.0);
      for (VisualPoint& p : vio_test::makePoints(room, *rig.ptrs[c], c, Twc, 1.0, ref, step)) {
        points.push_back(std::move(p));
        point_cam.push_back(c);
      }
      current.push_back(vio_test::renderPyramid(room, *rig.ptrs[c], rig.T_w_c(T_true, c), 1.0));
      VioCamera vc;
      vc.cam_id = c;
      vc.camera = rig.ptrs[c];
      vc.image = current.back().get();
      vc.T_b_c = rig.T_b_c[c];
      vc.sigma = 100.0;
      cams.push_back(vc);
    }
  }
  std::vector<VioTrack> tracks() const { return vio_test::intraTracks(points, point_cam); }
};

double minEigenvalue(const Eigen::MatrixXd& M) {
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (M + M.transpose()))
      .eigenvalues()
      .minCoeff();
}

TEST(VioUpdate, PerturbedPoseMovesTowardTheTruth) {
  const Eigen::Isometry3d T_true = pose(rotZ(0.1), Eigen::Vector3d(0.2, -0.1, 0.05));
  const Eigen::Isometry3d T_ref = T_true * pose(rotZ(0.04), Eigen::Vector3d(0.08, 0.05, 0.02));
  IntraSetup s(3, T_ref, T_true, 14);
  ASSERT_GT(s.points.size(), 60u);
  const StateLayout L(3);
  NavState x = stateAt(T_true, 3);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(L.dim());
  L.rot().of(dx) = Eigen::Vector3d(0.6, -0.5, 0.6).normalized() * (1.0 * kDeg);
  L.pos().of(dx) = Eigen::Vector3d(0.03, -0.02, 0.015);
  x = boxplus(x, dx, L);
  Eigen::MatrixXd P = priorCovariance(L, 2.0 * kDeg, 0.05, 0.1);
  const Eigen::MatrixXd P_prior = P;
  std::vector<VioTrack> tracks = s.tracks();
  const VioUpdateResult r = vioUpdate(x, P, L, s.cams, tracks, s.rig.ptrs, VioUpdateConfig{});
  ASSERT_TRUE(r.updated) << r.esikf.message;
  const double rot_err = so3::boxminus(x.R_w_b, T_true.linear()).norm();
  const double pos_err = (x.p_w - T_true.translation()).norm();
  std::printf(
      "[ vio ] points %d, rot err %.4f deg (from 1), pos err %.2f mm (from %.1f), "
      "mse %.1f -> %.1f, levels %zu, iterations %d (%s)\n",
      r.points, rot_err / kDeg, pos_err * 1e3, L.pos().of(dx).norm() * 1e3, r.mean_sq_before,
      r.mean_sq_after, r.levels.size(), r.esikf.iterations, toString(r.esikf.outcome));
  EXPECT_LT(rot_err, 0.1 * kDeg);
  EXPECT_LT(pos_err, 0.2 * L.pos().of(dx).norm());
  EXPECT_LT(r.mean_sq_after, 0.2 * r.mean_sq_before);
  EXPECT_GE(minEigenvalue(P_prior - P), -1e-12);
  EXPECT_LT(P(L.rot().offset, L.rot().offset), P_prior(L.rot().offset, L.rot().offset));
  EXPECT_EQ(x.tau[0], 1.0);  // gauge camera: not estimated
}

TEST(VioUpdate, LargeResidualPatchesAreDropped) {
  const Eigen::Isometry3d T_true = pose(rotZ(-0.2), Eigen::Vector3d(-0.3, 0.2, 0.0));
  const Eigen::Isometry3d T_ref = T_true * pose(rotZ(0.03), Eigen::Vector3d(0.05, 0.0, 0.0));
  IntraSetup s(2, T_ref, T_true, 14);
  // Corrupt every fifth point: its reference image is one taken from elsewhere (20 deg away),
  // so its patch does not show the point (like an occluder or a wrong association).
  auto wrong = vio_test::renderPyramid(
      s.room, *s.rig.ptrs[0], s.rig.T_w_c(T_ref * pose(rotZ(0.35), Eigen::Vector3d::Zero()), 0),
      1.0);
  int corrupted = 0;
  for (size_t i = 0; i < s.points.size(); i += 5, ++corrupted) {
    VisualPoint& p = s.points[i];
    VisualPoint bad(p.position_w(), p.normal_w());
    VisualObservation o = p.observations()[0];
    o.image = wrong;  // a whole frame: no window origins
    o.image_origin.clear();
    bad.addObservation(o, {});
    p = std::move(bad);
  }
  const StateLayout L(2);
  NavState x = stateAt(T_true, 2);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(L.dim());
  L.pos().of(dx) = Eigen::Vector3d(0.02, 0.01, -0.01);
  x = boxplus(x, dx, L);
  Eigen::MatrixXd P = priorCovariance(L, 2.0 * kDeg, 0.05, 0.1);
  std::vector<VioTrack> tracks = s.tracks();
  VioUpdateConfig config;
  config.outlier_mean_sq = 300.0;  // ~17 intensity RMS after the gain: wrong content, not noise
  const VioUpdateResult r = vioUpdate(x, P, L, s.cams, tracks, s.rig.ptrs, config);
  ASSERT_TRUE(r.updated);
  std::printf("[ vio ] corrupted %d, dropped at level 0 %d, points %d, pos err %.2f mm\n",
              corrupted, r.outliers, r.points, (x.p_w - T_true.translation()).norm() * 1e3);
  int flagged = 0;
  for (size_t i = 0; i < tracks.size(); i += 5) flagged += tracks[i].inlier ? 0 : 1;
  EXPECT_GE(r.outliers, corrupted / 2);
  EXPECT_GE(flagged, corrupted * 3 / 4);
  EXPECT_LT((x.p_w - T_true.translation()).norm(), 0.3 * L.pos().of(dx).norm());
}

/// Camera 0 (front, exposure 1) observed the points at yaw 0; the body then yawed -90 deg, so
/// camera 1 (left, exposure 2) sees them now: Cross-View rows fix tau_1 / tau_0 = 1 / 2.
TEST(VioUpdate, CrossViewRowsEstimateTheExposureRatio) {
  Room room;
  TestRig rig(2);
  const double t_exp[2] = {1.0, 2.0};
  const Eigen::Isometry3d T_ref = pose(rotZ(0.0), Eigen::Vector3d(0.1, 0.0, 0.0));
  const Eigen::Isometry3d T_now = pose(rotZ(-kPi / 2), Eigen::Vector3d(0.15, 0.05, 0.0));
  auto ref0 = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T_ref, 0), t_exp[0]);
  std::vector<VisualPoint> points =
      vio_test::makePoints(room, *rig.ptrs[0], 0, rig.T_w_c(T_ref, 0), 1.0, ref0, 14, 0);
  // Camera 0 also has intra-camera points now (its own earlier view of the wall it faces).
  const Eigen::Isometry3d T_ref0b = T_now * pose(rotZ(0.03), Eigen::Vector3d(0.05, 0, 0));
  auto ref0b = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T_ref0b, 0), t_exp[0]);
  for (VisualPoint& p :
       vio_test::makePoints(room, *rig.ptrs[0], 0, rig.T_w_c(T_ref0b, 0), 1.0, ref0b, 14, 1)) {
    points.push_back(std::move(p));
  }
  for (VisualPoint& p : points) p.markTracked(4, p.referenceCamera());

  std::vector<std::shared_ptr<const ImagePyramid>> cur(2);
  std::vector<VioCamera> cams(2);
  std::vector<Eigen::Isometry3d> T_c_w(2);
  for (int c = 0; c < 2; ++c) {
    cur[c] = vio_test::renderPyramid(room, *rig.ptrs[c], rig.T_w_c(T_now, c), t_exp[c]);
    cams[c] = VioCamera{c, rig.ptrs[c], cur[c].get(), rig.T_b_c[c], 100.0};
    T_c_w[c] = rig.T_w_c(T_now, c).inverse();
  }
  // Eq. (4) + track selection, as the pipeline does it.
  std::vector<VioTrack> tracks;
  int migrated = 0, cross = 0;
  MigrationConfig mig;
  for (VisualPoint& p : points) {
    const std::vector<bool> vis = visibleCameras(rig.ptrs, T_c_w, p.position_w(), 20.0);
    const int cam = selectCurrentCamera(rig.ptrs, T_c_w, p.position_w(), vis, p.referenceCamera());
    if (cam < 0) continue;
    const TrackChoice ch = chooseReference(p, cam, vis, 5, T_c_w[cam].inverse().translation(), mig,
                                           ReferenceSelectionConfig{});
    migrated += ch.decision.migrated ? 1 : 0;
    if (!ch.use) continue;
    cross += ch.kind == ResidualKind::kCrossView ? 1 : 0;
    tracks.push_back(VioTrack{&p, cam, ch.ref_index});
  }
  ASSERT_GT(cross, 20);
  EXPECT_EQ(migrated, cross);  // every Cross-View point here left camera 0 for camera 1
  const StateLayout L(2);
  NavState x = stateAt(T_now, 2);
  Eigen::MatrixXd P = priorCovariance(L, 0.5 * kDeg, 0.01, 0.1);
  const VioUpdateResult r = vioUpdate(x, P, L, cams, tracks, rig.ptrs, VioUpdateConfig{});
  ASSERT_TRUE(r.updated);
  EXPECT_GT(r.cross_view, 20);
  const double ratio = x.tau[1] / x.tau[0];
  std::printf("[ vio ] cross-view %d of %d points, tau = [%.4f, %.4f], ratio %.4f (true 0.5)\n",
              r.cross_view, r.points, x.tau[0], x.tau[1], ratio);
  EXPECT_NEAR(ratio, 0.5, 0.025);  // within 5 %
  EXPECT_EQ(x.tau[0], 1.0);

  // Without Cross-View migration the same points give no rows in camera 1 (no own reference).
  MigrationConfig off;
  off.enabled = false;
  VisualPoint& p = points.front();
  const std::vector<bool> vis = visibleCameras(rig.ptrs, T_c_w, p.position_w(), 20.0);
  const TrackChoice ch = chooseReference(p, 1, vis, 5, T_c_w[1].inverse().translation(), off,
                                         ReferenceSelectionConfig{});
  EXPECT_FALSE(ch.use);
  EXPECT_EQ(ch.decision.reason, MigrationReason::kDisabled);
}

/// Visual points made by camera 0 of a two-camera rig at the origin (their reference images
/// are shared, so the points outlive the rig).
std::vector<VisualPoint> camera0RoomPoints() {
  Room room;
  TestRig rig(2);
  const Eigen::Isometry3d T0 = pose(rotZ(0.0), Eigen::Vector3d::Zero());
  auto ref = vio_test::renderPyramid(room, *rig.ptrs[0], rig.T_w_c(T0, 0), 1.0);
  return vio_test::makePoints(room, *rig.ptrs[0], 0, rig.T_w_c(T0, 0), 1.0, ref, 40, 0);
}

TEST(TrackSelection, MigrationGivesCrossViewThenIntraOnceObserved) {
  std::vector<VisualPoint> pts = camera0RoomPoints();
  ASSERT_FALSE(pts.empty());
  VisualPoint& p = pts.front();
  p.markTracked(7, 0);
  const std::vector<bool> only_cam1 = {false, true};
  const Eigen::Vector3d centre(0.0, 0.0, 0.0);
  TrackChoice ch = chooseReference(p, 1, only_cam1, 8, centre, {}, {});
  EXPECT_TRUE(ch.decision.migrated);
  EXPECT_TRUE(ch.use);
  EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
  // A gap of two frames: no migration (condition 5), still a Cross-View reference.
  ch = chooseReference(p, 1, only_cam1, 9, centre, {}, {});
  EXPECT_FALSE(ch.decision.migrated);
  EXPECT_EQ(ch.decision.reason, MigrationReason::kNotTemporallyMigrated);
  EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
  // Once camera 1 observed the point, its own observation is the reference (Eq. 9).
  VisualObservation obs = p.observations()[0];
  obs.cam_id = 1;
  obs.t_ns = 100;
  p.addObservation(obs, {});
  ch = chooseReference(p, 1, only_cam1, 10, centre, {}, {});
  EXPECT_TRUE(ch.use);
  EXPECT_EQ(ch.kind, ResidualKind::kIntraCamera);
  EXPECT_EQ(p.referenceCamera(), 1);
}

// MigrationConfig::max_view_angle_deg: a Cross-View reference seen from too far off the
// current view is replaced by the closest view of any camera, or the point is not used.
TEST(TrackSelection, CrossViewReferenceMustBeNearTheCurrentView) {
  std::vector<VisualPoint> pts = camera0RoomPoints();
  ASSERT_FALSE(pts.empty());
  VisualPoint& p = pts.front();
  const Eigen::Vector3d ref_centre = p.observations()[0].cameraCentre_w();
  const Eigen::Vector3d ray = (ref_centre - p.position_w()).normalized();
  const Eigen::Vector3d side = ray.unitOrthogonal();
  const double d = (ref_centre - p.position_w()).norm();
  // The current camera 1 sees the point along a ray 40 deg from the reference's.
  const double a = 40.0 * 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d centre = p.position_w() + d * (std::cos(a) * ray + std::sin(a) * side);
  const std::vector<bool> only_cam1 = {false, true};
  MigrationConfig wide, narrow;
  wide.max_view_angle_deg = 45.0;
  narrow.max_view_angle_deg = 30.0;
  TrackChoice ch = chooseReference(p, 1, only_cam1, 8, centre, wide, {});
  EXPECT_TRUE(ch.use);
  EXPECT_FALSE(ch.too_oblique);
  EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
  ch = chooseReference(p, 1, only_cam1, 8, centre, narrow, {});
  EXPECT_FALSE(ch.use);
  EXPECT_TRUE(ch.too_oblique);
  // A second camera-0 observation from 10 deg off the current view becomes the reference.
  VisualObservation near = p.observations()[0];
  const double b = 30.0 * 3.14159265358979323846 / 180.0;
  Eigen::Isometry3d T_w_c = near.T_c_w.inverse();
  T_w_c.translation() = p.position_w() + d * (std::cos(b) * ray + std::sin(b) * side);
  near.T_c_w = T_w_c.inverse();
  near.t_ns += 1000;
  ASSERT_GE(p.addObservation(near, {}), 0);
  ASSERT_TRUE(p.setReference(0));
  ch = chooseReference(p, 1, only_cam1, 9, centre, narrow, {});
  EXPECT_TRUE(ch.use);
  EXPECT_FALSE(ch.too_oblique);
  EXPECT_EQ(ch.kind, ResidualKind::kCrossView);
  EXPECT_LT(viewAngle(p.position_w(), p.reference()->cameraCentre_w(), centre),
            11.0 * 3.14159265358979323846 / 180.0);
}

/// A fixed scene for the property: three cameras, references at T_ref, images at T_true.
const IntraSetup& propertyScene() {
  static const IntraSetup* s =
      new IntraSetup(3, pose(rotZ(0.35), Eigen::Vector3d(0.1, 0.2, 0.0)),
                     pose(rotZ(0.3), Eigen::Vector3d(0.15, 0.2, 0.05)), 20);
  return *s;
}

RC_GTEST_PROP(VioUpdateProperty, NeverIncreasesTheCovariance, ()) {
  const IntraSetup& s = propertyScene();
  const StateLayout L(3);
  const Eigen::Isometry3d T_true = pose(rotZ(0.3), Eigen::Vector3d(0.15, 0.2, 0.05));
  NavState x = stateAt(T_true, 3);
  Eigen::VectorXd dx = Eigen::VectorXd::Zero(L.dim());
  for (int i = 0; i < 3; ++i) {
    L.rot().of(dx)(i) = *rc::gen::inRange(-300, 301) * 1e-3 * kDeg;  // +-0.3 deg
    L.pos().of(dx)(i) = *rc::gen::inRange(-100, 101) * 1e-4;         // +-1 cm
  }
  for (int c = 1; c < 3; ++c) x.tau[c] = 1.0 + *rc::gen::inRange(-50, 51) * 1e-3;
  x = boxplus(x, dx, L);
  // A random SPD prior: B B^T + diag, scaled per block.
  const int n = L.dim();
  Eigen::MatrixXd B(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) B(i, j) = *rc::gen::inRange(-100, 101) * 1e-2;
  Eigen::VectorXd scale = Eigen::VectorXd::Constant(n, 0.05);
  scale.segment(L.rot().offset, 3).setConstant(0.02);
  scale.segment(L.pos().offset, 3).setConstant(0.03);
  Eigen::MatrixXd P = scale.asDiagonal() *
                      (B * B.transpose() / n + 0.1 * Eigen::MatrixXd::Identity(n, n)) *
                      scale.asDiagonal();
  const Eigen::MatrixXd P_prior = P;
  std::vector<VioCamera> cams = s.cams;
  for (VioCamera& c : cams) c.sigma = *rc::gen::inRange(100, 1001);
  std::vector<VioTrack> all = s.tracks(), tracks;
  const int keep_every = *rc::gen::inRange(1, 4);
  for (size_t i = 0; i < all.size(); i += static_cast<size_t>(keep_every)) tracks.push_back(all[i]);
  VioUpdateConfig config;
  config.levels = *rc::gen::inRange(1, 4);
  const VioUpdateResult r = vioUpdate(x, P, L, cams, tracks, s.rig.ptrs, config);
  RC_ASSERT(r.updated);
  const double lambda_max =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(P_prior).eigenvalues().maxCoeff();
  RC_ASSERT(minEigenvalue(P_prior - P) >= -1e-7 * lambda_max);
  RC_ASSERT(P.diagonal().segment(L.pos().offset, 3).sum() <
            P_prior.diagonal().segment(L.pos().offset, 3).sum());
}

}  // namespace
}  // namespace omnilivo
