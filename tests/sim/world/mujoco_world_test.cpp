#include "sim/world/mujoco_world.h"

#include <gtest/gtest.h>

#include "tests/sim/sensors/sensor_test_scenes.h"

namespace omnilivo {
namespace {

using sensor_test::makeTempDir;
using sensor_test::writeFile;

TEST(MujocoWorld, BrokenXmlGivesMujocoErrorNamingTheFile) {
  const std::string dir = makeTempDir();
  const std::string bad_attr =
      writeFile(dir, "bad_attr.xml",
                "<mujoco><worldbody><geom type=\"sphere\" size=\"abc\"/></worldbody></mujoco>");
  auto a = MujocoWorld::load(bad_attr);
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.error().find(bad_attr), std::string::npos) << a.error();
  EXPECT_NE(a.error().find("mj_loadXML failed"), std::string::npos) << a.error();
  // MuJoCo's own message is passed through (it names the element / line).
  EXPECT_NE(a.error().find("geom"), std::string::npos) << a.error();

  const std::string unclosed =
      writeFile(dir, "unclosed.xml", "<mujoco><worldbody><geom type=\"sphere\" size=\"1\">");
  auto b = MujocoWorld::load(unclosed);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().find(unclosed), std::string::npos) << b.error();
  EXPECT_NE(b.error().find("XML"), std::string::npos) << b.error();

  const std::string unknown =
      writeFile(dir, "unknown.xml", "<mujoco><worldbody><blob/></worldbody></mujoco>");
  auto c = MujocoWorld::load(unknown);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error().find("blob"), std::string::npos) << c.error();

  auto missing = MujocoWorld::load(dir + "/does_not_exist.xml");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("does_not_exist.xml"), std::string::npos);
}

TEST(MujocoWorld, MocapPoseMovesRigAfterForward) {
  auto world = sensor_test::loadRoom(false);
  ASSERT_NE(world, nullptr);
  ASSERT_TRUE(world->hasBody("rig"));
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
  T_w_b.translation() = Eigen::Vector3d(1.0, -2.0, 0.5);
  T_w_b.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  ASSERT_TRUE(world->setMocapPose("rig", T_w_b).ok());
  world->forward();
  const int g = mj_name2id(world->model(), mjOBJ_GEOM, "rig_box");
  ASSERT_GE(g, 0);
  const Eigen::Isometry3d T_w_g =
      isometryFromMjMat(world->data()->geom_xpos + 3 * g, world->data()->geom_xmat + 9 * g);
  EXPECT_LT((T_w_g.matrix() - T_w_b.matrix()).norm(), 1e-9);

  EXPECT_FALSE(world->setMocapPose("floor_body_that_does_not_exist", T_w_b).ok());
  Eigen::Isometry3d bad = T_w_b;
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(world->setMocapPose("rig", bad).ok());
}

TEST(MujocoWorld, NonMocapBodyIsRejected) {
  auto world = sensor_test::loadRoom(false, 320, 240, "<body name=\"plain\" pos=\"0 0 1\"/>\n");
  ASSERT_NE(world, nullptr);
  const Status s = world->setMocapPose("plain", Eigen::Isometry3d::Identity());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("not a mocap body"), std::string::npos);
}

TEST(MujocoWorld, LightControlByName) {
  auto world = sensor_test::loadRoom(false);
  ASSERT_NE(world, nullptr);
  ASSERT_EQ(world->lightNames(), std::vector<std::string>{"ceiling"});
  EXPECT_NEAR(world->lightDiffuse("ceiling")[0], 0.6f, 1e-6);
  ASSERT_TRUE(world->scaleLight("ceiling", 0.5).ok());
  EXPECT_NEAR(world->lightDiffuse("ceiling")[0], 0.3f, 1e-6);
  ASSERT_TRUE(world->scaleLight("ceiling", 0.25).ok());  // relative to the loaded value
  EXPECT_NEAR(world->lightDiffuse("ceiling")[1], 0.15f, 1e-6);
  EXPECT_NEAR(world->model()->light_ambient[0], 0.075f, 1e-6);
  ASSERT_TRUE(world->setLightDiffuse("ceiling", Eigen::Vector3f(0.1f, 0.2f, 0.3f)).ok());
  EXPECT_NEAR(world->lightDiffuse("ceiling")[2], 0.3f, 1e-6);
  ASSERT_TRUE(world->setLightActive("ceiling", false).ok());
  EXPECT_EQ(world->model()->light_active[0], 0);

  const Status unknown = world->scaleLight("sun", 1.0);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().find("sun"), std::string::npos);
  EXPECT_FALSE(world->scaleLight("ceiling", -1.0).ok());
  EXPECT_FALSE(world->setLightAmbient("ceiling", Eigen::Vector3f(-1, 0, 0)).ok());
}

}  // namespace
}  // namespace omnilivo
