// The shipped example rigs load and have the documented layout; Kalibr spellings are accepted
// with the documented conventions (T_cam_imu inverted, timeshift_cam_imu sign).

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "tests/io/text/text_test_util.h"

namespace omnilivo {
namespace {

std::string configPath(const std::string& name) {
  return std::string(OMNILIVO_SOURCE_DIR) + "/estimator/config/" + name;
}

// Optical axis (camera z) of a camera in the body frame.
Eigen::Vector3d opticalAxis(const CameraCalib& cam) { return cam.T_b_c.linear().col(2); }

void expectSimCamera(const CameraCalib& cam, const std::string& name, const Eigen::Vector3d& axis) {
  SCOPED_TRACE(name);
  EXPECT_EQ(cam.name, name);
  EXPECT_EQ(cam.width, 320);
  EXPECT_EQ(cam.height, 240);
  EXPECT_EQ(cam.fx, 160.0);
  EXPECT_EQ(cam.fy, 160.0);
  // 90 degree horizontal FoV.
  EXPECT_NEAR(2.0 * std::atan2(0.5 * cam.width, cam.fx), M_PI / 2.0, 1e-12);
  EXPECT_TRUE(opticalAxis(cam).isApprox(axis, 1e-12)) << opticalAxis(cam).transpose();
  // Image y (down) is body -z for every camera of these level rigs.
  EXPECT_TRUE(cam.T_b_c.linear().col(1).isApprox(Eigen::Vector3d(0, 0, -1), 1e-12));
  EXPECT_NEAR(cam.T_b_c.linear().determinant(), 1.0, 1e-12);
}

TEST(RigYamlExamples, Sim3CamLoads) {
  Result<RigCalib> rig = loadRigCalib(configPath("sim_3cam.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_EQ(rig->cameras.size(), 3u);
  // Left, front, right: yawed +90, 0, -90 degrees about body z.
  expectSimCamera(rig->cameras[0], "cam_left", Eigen::Vector3d(0, 1, 0));
  expectSimCamera(rig->cameras[1], "cam_front", Eigen::Vector3d(1, 0, 0));
  expectSimCamera(rig->cameras[2], "cam_right", Eigen::Vector3d(0, -1, 0));
  const Eigen::Matrix3d Rz90 = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).matrix();
  EXPECT_TRUE((Rz90 * rig->cameras[1].T_b_c.linear()).isApprox(rig->cameras[0].T_b_c.linear()));
  EXPECT_TRUE(
      (Rz90.transpose() * rig->cameras[1].T_b_c.linear()).isApprox(rig->cameras[2].T_b_c.linear()));
  EXPECT_TRUE(rig->lidar.T_b_l.matrix().isIdentity(0.0));
  EXPECT_EQ(rig->lidar.type, LidarType::kLivoxCustom);
  EXPECT_EQ(rig->imu.accel_scale, 1.0);
  EXPECT_TRUE(validateRigCalib(*rig).ok());
}

TEST(RigYamlExamples, Sim4CamCrossLoads) {
  Result<RigCalib> rig = loadRigCalib(configPath("sim_4cam_cross.yaml"));
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_EQ(rig->cameras.size(), 4u);
  expectSimCamera(rig->cameras[0], "cam_front", Eigen::Vector3d(1, 0, 0));
  expectSimCamera(rig->cameras[1], "cam_left", Eigen::Vector3d(0, 1, 0));
  expectSimCamera(rig->cameras[2], "cam_back", Eigen::Vector3d(-1, 0, 0));
  expectSimCamera(rig->cameras[3], "cam_right", Eigen::Vector3d(0, -1, 0));
  EXPECT_TRUE(rig->lidar.T_b_l.matrix().isIdentity(0.0));
}

TEST(RigYamlExamples, ExamplesSurviveWriteAndReload) {
  const std::string dir = test::makeTempDir();
  for (const char* name : {"sim_3cam.yaml", "sim_4cam_cross.yaml"}) {
    Result<RigCalib> rig = loadRigCalib(configPath(name));
    ASSERT_TRUE(rig.ok()) << rig.error();
    const std::string out = dir + name;
    ASSERT_TRUE(writeRigCalib(*rig, out).ok());
    Result<RigCalib> again = loadRigCalib(out);
    ASSERT_TRUE(again.ok()) << again.error();
    EXPECT_EQ(rigCalibToYaml(*again), rigCalibToYaml(*rig));
  }
}

// A Kalibr camchain-imucam style camera and imu.yaml-style noise block.
const char* const kKalibrRig = R"(
cameras:
  cam0:
    camera_model: pinhole
    distortion_model: equidistant
    intrinsics: [461.6, 460.3, 363.0, 248.1]
    distortion_coeffs: [-0.0028, 0.0195, -0.0214, 0.0087]
    resolution: [752, 480]
    rostopic: /cam0/image_raw
    timeshift_cam_imu: -0.0025
    cam_overlaps: [1]
    T_cam_imu:
    - [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975]
    - [0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768]
    - [-0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949]
    - [0.0, 0.0, 0.0, 1.0]
lidar:
  type: ouster
  rostopic: /os_cloud_node/points
  T_b_l: [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]]
imu:
  rostopic: /imu0
  update_rate: 200.0
  accelerometer_noise_density: 2.0000e-3
  accelerometer_random_walk: 3.0000e-3
  gyroscope_noise_density: 1.6968e-04
  gyroscope_random_walk: 1.9393e-05
  accel_scale: 9.81
)";

TEST(RigYamlKalibr, KalibrSpellingsAreAcceptedAndTCamImuIsInverted) {
  Result<RigCalib> rig = parseRigCalib(kKalibrRig, "kalibr.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_EQ(rig->cameras.size(), 1u);
  const CameraCalib& cam = rig->cameras[0];
  EXPECT_EQ(cam.name, "cam0");  // the mapping key names the camera
  EXPECT_EQ(cam.topic, "/cam0/image_raw");
  EXPECT_EQ(cam.model, CameraModelType::kPinholeEquidistant);
  EXPECT_EQ(cam.fx, 461.6);
  EXPECT_EQ(cam.cy, 248.1);
  EXPECT_EQ(cam.distortion[2], -0.0214);
  EXPECT_EQ(cam.time_offset_s, -0.0025);  // t_imu = t_cam + timeshift_cam_imu
  Eigen::Matrix4d T_cam_imu;
  T_cam_imu << 0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975, 0.999557249008,
      0.0149672133247, 0.025715529948, -0.064676986768, -0.0257744366974, 0.00375618835797,
      0.999660727178, 0.00981073058949, 0, 0, 0, 1;
  // T_b_c = T_cam_imu^-1 (up to the projection of the 12-digit rotation onto SO(3)).
  EXPECT_TRUE((cam.T_b_c.matrix() * T_cam_imu).isIdentity(1e-9)) << cam.T_b_c.matrix() * T_cam_imu;
  const Eigen::Matrix3d R = cam.T_b_c.linear();
  // Not orthonormal to 1e-12 in the file would have been projected; either way it is now.
  EXPECT_LE((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(rig->lidar.type, LidarType::kOuster);
  EXPECT_EQ(rig->lidar.topic, "/os_cloud_node/points");
  EXPECT_EQ(rig->lidar.T_b_l.translation(), Eigen::Vector3d(0.1, 0, 0.2));
  EXPECT_EQ(rig->imu.topic, "/imu0");
  EXPECT_EQ(rig->imu.gyroscope_random_walk, 1.9393e-05);
  EXPECT_EQ(rig->imu.accel_scale, 9.81);
}

TEST(RigYamlKalibr, HandRoundedRotationIsProjectedOntoSO3) {
  // FAST-LIVO2-style 6-digit extrinsic: |R^T R - I| ~ 1e-6, inside the 1e-4 tolerance.
  std::string text = kKalibrRig;
  const std::string from = "T_b_l: [[1, 0, 0, 0.1], [0, 1, 0, 0], [0, 0, 1, 0.2], [0, 0, 0, 1]]";
  text.replace(text.find(from), from.size(),
               "T_b_l: [0.00610193, -0.999863, -0.0154172, 0.0, -0.00615449, 0.0153796, "
               "-0.999863, 0.0, 0.999962, 0.00619598, -0.0060598, 0.0, 0, 0, 0, 1]");
  Result<RigCalib> rig = parseRigCalib(text, "rounded.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  const Eigen::Matrix3d R = rig->lidar.T_b_l.linear();
  EXPECT_TRUE((R.transpose() * R).isIdentity(1e-14));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_NEAR(R(0, 1), -0.999863, 1e-5);
}

TEST(RigYamlKalibr, AccelUnitG) {
  std::string text = kKalibrRig;
  text.replace(text.find("accel_scale: 9.81"), 17, "accel_unit: g");
  Result<RigCalib> rig = parseRigCalib(text, "g.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  EXPECT_EQ(rig->imu.accel_scale, 9.80665);
}

TEST(RigYamlKalibr, EmptyCameraListIsALidarInertialRig) {
  std::string text = kKalibrRig;
  text = "cameras: []\n" + text.substr(text.find("lidar:"));
  Result<RigCalib> rig = parseRigCalib(text, "lio.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  EXPECT_TRUE(rig->cameras.empty());
  Result<RigCalib> again = parseRigCalib(rigCalibToYaml(*rig), "lio_again.yaml");
  ASSERT_TRUE(again.ok()) << again.error();
  EXPECT_TRUE(again->cameras.empty());
}

}  // namespace
}  // namespace omnilivo
