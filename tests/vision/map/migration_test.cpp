// Cross-View temporal migration (Eq. 4): the indicator is 1 exactly when its five conditions
// hold, over every combination of inputs and over random geometry with real camera models on a
// left/front/right rig; a rotating rig migrates points exactly when geometry says.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cmath>

#include "estimator/vision/map/migration.h"
#include "tests/vision/photometric_test_util.h"

namespace omnilivo {
namespace {

using photometric_test::deg;
using photometric_test::genUniform;

// The five conditions, written from the paper's definitions independently of migration.cpp.
struct Conditions {
  bool ref_is_i, cur_is_j, distinct, exclusive, temporal;
  bool all() const { return ref_is_i && cur_is_j && distinct && exclusive && temporal; }
};

Conditions conditions(const MigrationQuery& q, int i, int j, int max_gap) {
  Conditions c;
  c.ref_is_i = q.cam_ref == i && i >= 0;
  c.cur_is_j = q.cam_cur == j && j >= 0;
  c.distinct = i != j;
  const int n = static_cast<int>(q.visible_now.size());
  int seen = 0;
  for (int k = 0; k < n; ++k) seen += q.visible_now[k] ? 1 : 0;
  const bool j_sees = j >= 0 && j < n && q.visible_now[j];
  c.exclusive = j_sees && seen == 1;
  const int64_t gap = q.frame - q.history.last_frame;
  c.temporal = q.history.last_cam == i && i >= 0 && q.history.last_frame >= 0 && gap >= 1 &&
               gap <= max_gap && j_sees;
  return c;
}

// The reason names the first failing condition.
MigrationReason expectedReason(const Conditions& c, const MigrationQuery& q, int j) {
  if (!c.ref_is_i) return MigrationReason::kReferenceNotI;
  if (!c.cur_is_j) return MigrationReason::kCurrentNotJ;
  if (!c.distinct) return MigrationReason::kSameCamera;
  if (!c.exclusive) {
    const bool j_sees = j >= 0 && j < static_cast<int>(q.visible_now.size()) && q.visible_now[j];
    return j_sees ? MigrationReason::kVisibleInOtherCamera : MigrationReason::kNotVisibleInJ;
  }
  if (!c.temporal) return MigrationReason::kNotTemporallyMigrated;
  return MigrationReason::kMigrated;
}

// Every combination for 3 cameras: cam_ref, cam_cur, last_cam in {-1, 0, 1, 2}, visibility in
// {0,1}^3, frame gaps -1..3 (and never tracked), i, j in {-1, 0, 1, 2}, two gap limits.
TEST(Migration, IndicatorIsTheConjunctionOfItsFiveConditions) {
  int combinations = 0, migrated = 0;
  for (int max_gap : {1, 2}) {
    MigrationConfig config;
    config.max_frame_gap = max_gap;
    for (int cam_ref = -1; cam_ref < 3; ++cam_ref) {
      for (int cam_cur = -1; cam_cur < 3; ++cam_cur) {
        for (int vis = 0; vis < 8; ++vis) {
          for (int last_cam = -1; last_cam < 3; ++last_cam) {
            for (int gap = -1; gap <= 4; ++gap) {
              MigrationQuery q;
              q.cam_ref = cam_ref;
              q.cam_cur = cam_cur;
              q.visible_now = {(vis & 1) != 0, (vis & 2) != 0, (vis & 4) != 0};
              q.frame = 10;
              q.history.last_cam = last_cam;
              q.history.last_frame = gap == 4 ? -1 : q.frame - gap;  // 4: never tracked
              for (int i = -1; i < 3; ++i) {
                for (int j = -1; j < 3; ++j) {
                  const Conditions c = conditions(q, i, j, max_gap);
                  const MigrationDecision d = migrationIndicator(q, i, j, config);
                  ASSERT_EQ(d.migrated, c.all());
                  ASSERT_EQ(d.reason, expectedReason(c, q, j)) << toString(d.reason);
                  ASSERT_EQ(d.from_cam, i);
                  ASSERT_EQ(d.to_cam, j);
                  ASSERT_EQ(exclusiveVisible(q.visible_now, j), c.exclusive);
                  ASSERT_EQ(temporalMigrated(q.history, q.frame, q.visible_now, i, j, config),
                            c.temporal);
                  ++combinations;
                  migrated += d.migrated ? 1 : 0;
                }
              }
              // detectMigration evaluates the only pair that can be 1.
              const MigrationDecision d = detectMigration(q, config);
              ASSERT_EQ(d.migrated, conditions(q, cam_ref, cam_cur, max_gap).all());
            }
          }
        }
      }
    }
  }
  EXPECT_EQ(combinations, 2 * 4 * 4 * 8 * 4 * 6 * 16);
  EXPECT_GT(migrated, 0);
  // Disabled: never 1, whatever the inputs.
  MigrationQuery q;
  q.cam_ref = 1;
  q.cam_cur = 0;
  q.visible_now = {true, false, false};
  q.frame = 5;
  q.history = {1, 4};
  EXPECT_TRUE(detectMigration(q, MigrationConfig{}).migrated);
  MigrationConfig off;
  off.enabled = false;
  EXPECT_FALSE(detectMigration(q, off).migrated);
  EXPECT_EQ(detectMigration(q, off).reason, MigrationReason::kDisabled);
  // Short or empty visibility vectors are "not visible", never a crash.
  q.visible_now.clear();
  EXPECT_EQ(detectMigration(q, MigrationConfig{}).reason, MigrationReason::kNotVisibleInJ);
}

struct RigCase {
  std::vector<CameraCalib> calibs;
  std::vector<Eigen::Isometry3d> T_b_c = photometric_test::leftFrontRightRig();
  Eigen::Isometry3d T_w_b_prev, T_w_b_now;
  Eigen::Vector3d p_w;
};

// Random distorted cameras on the rig, a random body motion between two frames (yaw up to 40
// deg) and a random point around the rig.
rc::Gen<RigCase> genRigCase() {
  return rc::gen::exec([] {
    RigCase c;
    for (int k = 0; k < 3; ++k) c.calibs.push_back(*photometric_test::genSmallCalib());
    c.T_w_b_prev = *vision_test::genPose(5.0);
    c.T_w_b_now =
        c.T_w_b_prev * photometric_test::smallMotion(
                           Eigen::AngleAxisd(deg(*genUniform(-40, 40)), Eigen::Vector3d::UnitZ())
                                   .toRotationMatrix() *
                               *vision_test::genRotation(0, deg(5)),
                           *vision_test::genVector(-0.3, 0.3));
    const double azimuth = deg(*genUniform(-180, 180)), elevation = deg(*genUniform(-30, 30));
    const double range = *genUniform(1, 10);
    c.p_w = c.T_w_b_prev *
            (range * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                     std::cos(elevation) * std::sin(azimuth), std::sin(elevation)));
    return c;
  });
}

// With visibility from the real camera models, M(p, i -> j) over all pairs is 1 exactly when
// (recomputed here by projecting directly) p is in i's reference, was in camera i alone in the
// previous frame (and tracked there), and is in camera j alone now; at most one pair migrates.
RC_GTEST_PROP(Migration, GeometryDecidesExactly, ()) {
  const RigCase c = *genRigCase();
  std::vector<std::unique_ptr<CameraModel>> owned;
  std::vector<const CameraModel*> cams;
  for (const auto& calib : c.calibs) {
    owned.push_back(makeCameraModel(calib));
    cams.push_back(owned.back().get());
  }
  const double border = *rc::gen::element(0.0, 8.0);
  auto sees = [&](const Eigen::Isometry3d& T_w_b, int k) {
    Eigen::Vector2d uv;
    const Eigen::Vector3d p_c = (T_w_b * c.T_b_c[k]).inverse() * c.p_w;
    return owned[k]->project(p_c, &uv, nullptr, border) == ProjectionStatus::kOk;
  };
  const auto poses_prev = cameraPosesFromBody(c.T_w_b_prev, c.T_b_c);
  const auto poses_now = cameraPosesFromBody(c.T_w_b_now, c.T_b_c);
  const std::vector<bool> vis_prev = visibleCameras(cams, poses_prev, c.p_w, border);
  const std::vector<bool> vis_now = visibleCameras(cams, poses_now, c.p_w, border);
  for (int k = 0; k < 3; ++k) {
    RC_ASSERT(vis_prev[k] == sees(c.T_w_b_prev, k));
    RC_ASSERT(vis_now[k] == sees(c.T_w_b_now, k));
  }
  // Previous frame: the point is tracked by its current camera then, which is its reference.
  const int cam_prev = selectCurrentCamera(cams, poses_prev, c.p_w, vis_prev, -1);
  RC_ASSERT((cam_prev >= 0) == (vis_prev[0] || vis_prev[1] || vis_prev[2]));
  MigrationQuery q;
  q.cam_ref = cam_prev;
  q.visible_now = vis_now;
  q.frame = 1;
  q.history = {cam_prev, cam_prev >= 0 ? 0 : -1};
  q.cam_cur = selectCurrentCamera(cams, poses_now, c.p_w, vis_now, q.cam_ref);
  int migrations = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      int seen_now = 0;
      for (int k = 0; k < 3; ++k) seen_now += sees(c.T_w_b_now, k) ? 1 : 0;
      const bool expected =
          i != j && cam_prev == i && sees(c.T_w_b_prev, i) && sees(c.T_w_b_now, j) && seen_now == 1;
      const MigrationDecision d = migrationIndicator(q, i, j, MigrationConfig{});
      RC_ASSERT(d.migrated == expected);
      migrations += d.migrated ? 1 : 0;
    }
  }
  RC_ASSERT(migrations <= 1);
  RC_ASSERT(detectMigration(q, MigrationConfig{}).migrated == (migrations == 1));
  RC_CLASSIFY(migrations == 1, "migrated");
}

// A rig yawing at 5 deg per frame past points at fixed bearings: each point migrates front ->
// right (the rig turns left, points drift right) exactly once, in the first frame it lies
// inside the right camera alone, as the pinhole geometry predicts (u = cx + fx tan(angle)).
TEST(Migration, RotatingRigMigratesWhenGeometrySays) {
  std::vector<std::unique_ptr<CameraModel>> owned;
  std::vector<const CameraModel*> cams;
  for (int k = 0; k < 3; ++k) {
    // 100 deg cameras 90 deg apart: 10 deg overlaps, where the point stays with its reference.
    owned.push_back(
        makeCameraModel(photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 100)));
    cams.push_back(owned.back().get());
  }
  const auto rig = photometric_test::leftFrontRightRig();
  const double fx = owned[0]->calib().fx, cx = owned[0]->calib().cx;
  const double border = 4.0;
  MigrationConfig config;
  ReferenceSelectionConfig select;
  for (double bearing_deg : {-20.0, 0.0, 12.5, 33.0}) {
    // Far point (100 m) so the cameras' offsets barely matter, at z = body height.
    const Eigen::Vector3d p_w =
        100.0 * Eigen::Vector3d(std::cos(deg(bearing_deg)), std::sin(deg(bearing_deg)), 0.0);
    VisualPoint point(p_w, -p_w);
    int migrations = 0;
    int64_t migration_frame = -1;
    for (int64_t frame = 0; frame < 30; ++frame) {
      const double yaw = deg(5.0 * frame);
      const Eigen::Isometry3d T_w_b = photometric_test::smallMotion(
          Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(),
          Eigen::Vector3d::Zero());
      const auto poses = cameraPosesFromBody(T_w_b, rig);
      const std::vector<bool> visible = visibleCameras(cams, poses, p_w, border);
      const int cam_cur = selectCurrentCamera(cams, poses, p_w, visible, point.referenceCamera());
      if (cam_cur < 0) break;
      MigrationQuery q;
      q.cam_ref = point.referenceCamera();
      q.cam_cur = cam_cur;
      q.visible_now = visible;
      q.frame = frame;
      q.history = {point.lastCamera(), point.lastFrame()};
      const MigrationDecision d = detectMigration(q, config);
      if (d.migrated) {
        ++migrations;
        migration_frame = frame;
        EXPECT_EQ(d.from_cam, 1);
        EXPECT_EQ(d.to_cam, 2);
        // The camera j has no observation yet: Eq. (4b) keeps the front one, the only one.
        const ReferenceChoice choice = updateReferenceOnMigration(point, d, select);
        EXPECT_EQ(choice.rule, ReferenceChoice::Rule::kMinError);
      }
      if (point.numObservations() == 0 || d.migrated) {
        VisualObservation obs;
        obs.cam_id = cam_cur;
        obs.t_ns = frame;
        obs.T_c_w = poses[cam_cur];
        obs.patch.levels = {std::vector<float>(64, 100.0f)};
        const int idx = point.addObservation(obs, VisualPointConfig{});
        if (d.migrated) point.setReference(idx);  // the pipeline re-selects once it has one
      }
      point.markTracked(frame, cam_cur);
    }
    // Geometry: the body bearing of p is bearing - yaw; it lies in the right camera's region
    // when its angle from the right axis (-90 deg) has |u - cx| <= cx - border.
    int64_t expected = -1;
    for (int64_t frame = 0; frame < 30 && expected < 0; ++frame) {
      const double rel = deg(bearing_deg - 5.0 * frame);  // body azimuth of p
      const double off_right = rel + deg(90);             // angle from the right camera's axis
      const double u_right = cx - fx * std::tan(off_right);
      const double u_front = cx - fx * std::tan(rel);
      const bool in_right =
          std::abs(off_right) < deg(89) && u_right >= border && u_right <= 159 - border;
      const bool in_front = std::abs(rel) < deg(89) && u_front >= border && u_front <= 159 - border;
      if (in_right && !in_front) expected = frame;
    }
    EXPECT_EQ(migrations, 1) << "bearing " << bearing_deg;
    EXPECT_EQ(migration_frame, expected) << "bearing " << bearing_deg;
  }
}

}  // namespace
}  // namespace omnilivo
