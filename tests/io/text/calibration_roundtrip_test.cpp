// Property: rigCalibToYaml then parseRigCalib reproduces any valid rig bit for bit.

#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <rapidcheck.h>
#include <rapidcheck/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "estimator/io/yaml_rig_checks.h"
#include "tests/io/text/text_test_util.h"

namespace omnilivo {
namespace {

// Uniform in [lo, hi) with all 53 mantissa bits random (so printing needs ~17 digits).
rc::Gen<double> inRange(double lo, double hi) {
  return rc::gen::map(rc::gen::arbitrary<uint64_t>(), [lo, hi](uint64_t u) {
    return lo + (hi - lo) * (static_cast<double>(u >> 11) * 0x1.0p-53);
  });
}

// m * 10^e with m uniform in (-1, 1) and e in [e_lo, e_hi]: exercises exponent formatting.
rc::Gen<double> scaled(int e_lo, int e_hi) {
  return rc::gen::apply([](double m, int e) { return m * std::pow(10.0, e); }, inRange(-1.0, 1.0),
                        rc::gen::inRange(e_lo, e_hi + 1));
}

rc::Gen<double> positive(int e_lo, int e_hi) {
  return rc::gen::apply([](double m, int e) { return m * std::pow(10.0, e); }, inRange(0.01, 1.0),
                        rc::gen::inRange(e_lo, e_hi + 1));
}

// Text with YAML's special characters, so the emitter's quoting is exercised.
rc::Gen<std::string> suffix() {
  return rc::gen::container<std::string>(
      rc::gen::elementOf(std::string("abzAZ09_-/ :#,[]{}'\"&*!|>%@`?.~")));
}

rc::Gen<Eigen::Isometry3d> transform() {
  return rc::gen::apply(
      [](double w, double x, double y, double z, double tx, double ty, double tz) {
        Eigen::Quaterniond q(w, x, y, z);
        if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.linear() = q.normalized().toRotationMatrix();
        T.translation() << tx, ty, tz;
        return T;
      },
      inRange(-1, 1), inRange(-1, 1), inRange(-1, 1), inRange(-1, 1), scaled(-6, 1), scaled(-6, 1),
      scaled(-6, 1));
}

CameraCalib randomCamera(int index) {
  CameraCalib cam;
  cam.name = "c" + std::to_string(index) + "_" + *suffix();
  cam.topic = "/t" + std::to_string(index) + "_" + *suffix();
  cam.model =
      *rc::gen::element(CameraModelType::kPinholeRadtan, CameraModelType::kPinholeEquidistant);
  cam.width = *rc::gen::inRange(1, 4097);
  cam.height = *rc::gen::inRange(1, 4097);
  cam.fx = cam.width * *inRange(0.5, 3.0);
  cam.fy = cam.height * *inRange(0.5, 3.0);
  cam.cx = *inRange(0.0, cam.width);
  cam.cy = *inRange(0.0, cam.height);
  for (double& d : cam.distortion) d = *scaled(-8, -1);
  cam.T_b_c = *transform();
  for (double& b : cam.vignetting_beta) b = *scaled(-6, -1);
  cam.vignetting_norm = *rc::gen::element<std::string>("half_diagonal", "focal");
  cam.time_offset_s = *scaled(-9, -1);
  return cam;
}

RigCalib randomRig() {
  RigCalib rig;
  const int n = *rc::gen::inRange(0, 6);
  for (int i = 0; i < n; ++i) {
    // The camera's own checks (vignetting over the image, undistortion) reject a few draws.
    rig.cameras.push_back(*rc::gen::suchThat(
        rc::gen::exec([i] { return randomCamera(i); }),
        [](const CameraCalib& cam) { return !yaml_io::checkCamera(cam).has_value(); }));
  }
  rig.lidar.type =
      *rc::gen::element(LidarType::kLivoxCustom, LidarType::kLivoxPointCloud2, LidarType::kOuster,
                        LidarType::kVelodyne, LidarType::kHesai, LidarType::kGeneric);
  rig.lidar.topic = "/lidar_" + *suffix();
  rig.lidar.T_b_l = *transform();
  rig.lidar.min_range_m = *inRange(0.0, 5.0);
  rig.lidar.max_range_m = rig.lidar.min_range_m + *positive(-3, 2);
  rig.lidar.time_offset_s = *scaled(-9, -1);
  rig.imu.topic = "/imu_" + *suffix();
  rig.imu.rate_hz = *positive(1, 3);
  rig.imu.accelerometer_noise_density = *positive(-8, 0);
  rig.imu.accelerometer_random_walk = *positive(-8, 0);
  rig.imu.gyroscope_noise_density = *positive(-8, 0);
  rig.imu.gyroscope_random_walk = *positive(-8, 0);
  rig.imu.accel_scale =
      *rc::gen::oneOf(rc::gen::just(1.0), rc::gen::just(9.80665), positive(-1, 1));
  return rig;
}

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

// First difference between two rigs, "" when they are identical bit for bit.
std::string firstDifference(const RigCalib& a, const RigCalib& b) {
  std::ostringstream d;
  d.precision(17);
  auto num = [&](const std::string& what, double x, double y) {
    if (!sameBits(x, y) && d.tellp() == 0) d << what << ": " << x << " vs " << y;
  };
  auto mat = [&](const std::string& what, const Eigen::Matrix4d& x, const Eigen::Matrix4d& y) {
    for (int i = 0; i < 16; ++i) num(what + "[" + std::to_string(i) + "]", x(i), y(i));
  };
  auto str = [&](const std::string& what, const std::string& x, const std::string& y) {
    if (x != y && d.tellp() == 0) d << what << ": '" << x << "' vs '" << y << "'";
  };
  if (a.cameras.size() != b.cameras.size()) return "camera count differs";
  for (size_t i = 0; i < a.cameras.size(); ++i) {
    const CameraCalib &x = a.cameras[i], &y = b.cameras[i];
    const std::string p = "cameras[" + std::to_string(i) + "].";
    str(p + "name", x.name, y.name);
    str(p + "topic", x.topic, y.topic);
    if (x.model != y.model && d.tellp() == 0) d << p << "model differs";
    num(p + "width", x.width, y.width);
    num(p + "height", x.height, y.height);
    num(p + "fx", x.fx, y.fx);
    num(p + "fy", x.fy, y.fy);
    num(p + "cx", x.cx, y.cx);
    num(p + "cy", x.cy, y.cy);
    for (int k = 0; k < 4; ++k) num(p + "distortion", x.distortion[k], y.distortion[k]);
    mat(p + "T_b_c", x.T_b_c.matrix(), y.T_b_c.matrix());
    for (int k = 0; k < 3; ++k) num(p + "vignetting", x.vignetting_beta[k], y.vignetting_beta[k]);
    str(p + "vignetting_norm", x.vignetting_norm, y.vignetting_norm);
    num(p + "time_offset_s", x.time_offset_s, y.time_offset_s);
  }
  if (a.lidar.type != b.lidar.type && d.tellp() == 0) d << "lidar.type differs";
  str("lidar.topic", a.lidar.topic, b.lidar.topic);
  mat("lidar.T_b_l", a.lidar.T_b_l.matrix(), b.lidar.T_b_l.matrix());
  num("lidar.min_range_m", a.lidar.min_range_m, b.lidar.min_range_m);
  num("lidar.max_range_m", a.lidar.max_range_m, b.lidar.max_range_m);
  num("lidar.time_offset_s", a.lidar.time_offset_s, b.lidar.time_offset_s);
  str("imu.topic", a.imu.topic, b.imu.topic);
  num("imu.rate_hz", a.imu.rate_hz, b.imu.rate_hz);
  num("imu.and", a.imu.accelerometer_noise_density, b.imu.accelerometer_noise_density);
  num("imu.arw", a.imu.accelerometer_random_walk, b.imu.accelerometer_random_walk);
  num("imu.gnd", a.imu.gyroscope_noise_density, b.imu.gyroscope_noise_density);
  num("imu.grw", a.imu.gyroscope_random_walk, b.imu.gyroscope_random_walk);
  num("imu.accel_scale", a.imu.accel_scale, b.imu.accel_scale);
  return d.str();
}

RC_GTEST_PROP(RigYamlRoundTrip, WriteThenReadIsExact, ()) {
  const RigCalib rig = randomRig();
  RC_ASSERT(validateRigCalib(rig).ok());
  const std::string yaml = rigCalibToYaml(rig);
  Result<RigCalib> back = parseRigCalib(yaml, "roundtrip.yaml");
  RC_ASSERT(back.ok());
  const std::string diff = firstDifference(rig, *back);
  if (!diff.empty()) RC_FAIL(diff + "\n" + yaml);
  // Writing the read-back rig gives the same text.
  RC_ASSERT(rigCalibToYaml(*back) == yaml);
}

RC_GTEST_PROP(RigYamlRoundTrip, ThroughAFile, ()) {
  const RigCalib rig = randomRig();
  static const std::string dir = test::makeTempDir();
  const std::string path = dir + "rig.yaml";
  const Status written = writeRigCalib(rig, path);
  if (!written.ok()) RC_FAIL(written.error());
  Result<RigCalib> back = loadRigCalib(path);
  if (!back.ok()) RC_FAIL(back.error());
  RC_ASSERT(firstDifference(rig, *back).empty());
}

TEST(RigYamlRoundTrip, DiffSeesALastBitChange) {
  // The comparison used by the properties is strict: one ulp in one entry is a difference.
  Result<RigCalib> rig = parseRigCalib(
      "cameras: []\nlidar: {type: generic, topic: /l, T_b_l: [1,0,0,0, 0,1,0,0, 0,0,1,0, "
      "0,0,0,1]}\nimu: {topic: /i, update_rate: 100, accelerometer_noise_density: 1, "
      "accelerometer_random_walk: 1, gyroscope_noise_density: 1, gyroscope_random_walk: 1}\n",
      "tiny.yaml");
  ASSERT_TRUE(rig.ok()) << rig.error();
  RigCalib other = *rig;
  other.lidar.T_b_l.translation().x() = std::nextafter(0.0, 1.0);
  EXPECT_FALSE(firstDifference(*rig, other).empty());
  EXPECT_TRUE(firstDifference(*rig, *rig).empty());
}

}  // namespace
}  // namespace omnilivo
