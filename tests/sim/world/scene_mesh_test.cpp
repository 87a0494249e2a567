#include "sim/world/scene_mesh.h"

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "sim/world/scene_mesh_primitives.h"
#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

double meshVolume(const LocalMesh& m) {  // divergence theorem; needs outward winding
  double v = 0;
  for (const auto& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]])) / 6.0;
  }
  return v;
}

TEST(ScenePrimitives, ClosedShapesHaveOutwardWindingAndRightVolume) {
  EXPECT_NEAR(meshVolume(tessellateBox({1, 2, 3})), 48.0, 1e-12);
  const double r = 0.5, h = 0.7;
  EXPECT_NEAR(meshVolume(tessellateEllipsoid({r, r, r}, 256, 128)), 4.0 / 3 * M_PI * r * r * r,
              2e-3 * r * r * r);
  EXPECT_NEAR(meshVolume(tessellateCylinder(r, h, 512)), M_PI * r * r * 2 * h, 1e-3);
  EXPECT_NEAR(meshVolume(tessellateCapsule(r, h, 256, 128)),
              M_PI * r * r * 2 * h + 4.0 / 3 * M_PI * r * r * r, 3e-3);
}

RC_GTEST_PROP(ScenePrimitives, EllipsoidVerticesLieOnTheSurface, ()) {
  const Eigen::Vector3d radii(*rc::gen::inRange(1, 300), *rc::gen::inRange(1, 300),
                              *rc::gen::inRange(1, 300));
  const LocalMesh m =
      tessellateEllipsoid(radii / 100.0, *rc::gen::inRange(3, 40), *rc::gen::inRange(2, 20));
  for (const auto& v : m.vertices) {
    RC_ASSERT(std::abs(v.cwiseQuotient(radii / 100.0).norm() - 1.0) < 1e-12);
  }
}

TEST(SceneMesh, RoomGeomsAndMaterials) {
  auto world = sensor_test::loadRoom(true);
  ASSERT_NE(world, nullptr);
  auto mesh = buildSceneMesh(world->model(), world->data());
  ASSERT_TRUE(mesh.ok()) << mesh.error();
  // 6 boxes + marker sphere; the rig box (group 3) is skipped.
  ASSERT_EQ(mesh->materials.size(), 7u);
  ASSERT_EQ(mesh->skipped_geoms.size(), 1u);
  EXPECT_EQ(mesh->triangle_material.size(), mesh->triangles.size());
  const int wall_xp = mj_name2id(world->model(), mjOBJ_GEOM, "wall_xp");
  bool found = false;
  for (const auto& m : mesh->materials) {
    if (m.geom_id == wall_xp) {
      found = true;
      EXPECT_NEAR(m.reflectivity, 0.9f, 1e-6);
    }
  }
  EXPECT_TRUE(found);
  // Every marker vertex is at the marker radius from its centre (world frame).
  int marker_vertices = 0;
  for (const auto& v : mesh->vertices_w) {
    const double d = (v.cast<double>() - sensor_test::kMarkerCentre).norm();
    if (d < 0.5) {
      ++marker_vertices;
      EXPECT_NEAR(d, sensor_test::kMarkerRadius, 1e-6);
    }
  }
  EXPECT_GT(marker_vertices, 100);
}

TEST(SceneMesh, MeshGeomUsesWorldPoseAndTextureMean) {
  const std::string extra = R"(
    <body name="holder" pos="1 0.5 0.2" euler="0 0 90">
      <geom name="tet" type="mesh" mesh="tet" pos="0.1 0 0" rgba="0.5 0.5 0.5 1"/>
    </body>
    <geom name="panel" type="plane" size="0.5 0.5 0.01" pos="0 0 2" material="checker_mat"/>
  )";
  std::string xml = sensor_test::roomXml(false, 320, 240, extra);
  xml.replace(xml.find("<asset>"), 7,
              "<asset>\n    <mesh name=\"tet\" vertex=\"0 0 0  1 0 0  0 1 0  0 0 1\"/>");
  auto world = MujocoWorld::load(sensor_test::writeFile(sensor_test::makeTempDir(), "m.xml", xml));
  ASSERT_TRUE(world.ok()) << world.error();
  auto mesh = buildSceneMesh((*world)->model(), (*world)->data());
  ASSERT_TRUE(mesh.ok()) << mesh.error();

  // Expected world vertices of the tetrahedron: body pose * geom offset * v.
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_body(1, 0.5, 0.2);
  const Eigen::Vector3d tet[4] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (const auto& v : tet) {
    const Eigen::Vector3d expected = p_body + R * (Eigen::Vector3d(0.1, 0, 0) + v);
    double best = 1e9;
    for (const auto& w : mesh->vertices_w)
      best = std::min(best, (w.cast<double>() - expected).norm());
    EXPECT_LT(best, 1e-5) << expected.transpose();
  }
  const int panel = mj_name2id((*world)->model(), mjOBJ_GEOM, "panel");
  int seen = 0;
  for (const auto& m : mesh->materials) {
    if (m.geom_id == panel) {  // checker: half white
      EXPECT_NEAR(m.reflectivity, 0.5f, 0.01f);
      ++seen;
    }
  }
  EXPECT_EQ(seen, 1);
}

}  // namespace
}  // namespace omnilivo
