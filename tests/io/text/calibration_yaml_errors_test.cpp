// One test per kind of bad value in a rig calibration YAML: the load fails and the message names
// the file, the key path and the bad value (calibration_yaml.h).

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/io/calibration_yaml.h"
#include "tests/io/text/text_test_util.h"

namespace omnilivo {
namespace {

// A valid two-camera rig; every line that a test edits is unique in the text.
const char* const kValidRig = R"(# test rig
cameras:
  - name: cam_a
    topic: /cam_a/image
    model: pinhole-radtan
    intrinsics: [160, 160, 160, 120]
    distortion_coeffs: [0, 0, 0, 0]
    resolution: [320, 240]
    T_b_c: [[0, 0, 1, 0.05], [-1, 0, 0, 0], [0, -1, 0, 0.05], [0, 0, 0, 1]]
    vignetting_beta: [0.2, 0.0, 0.0]
  - name: cam_b
    topic: /cam_b/image
    model: pinhole-equidistant
    intrinsics: [300, 301, 321, 241]
    distortion_coeffs: [0.01, -0.002, 0.0003, -0.00004]
    resolution: [640, 480]
    T_b_c:
      - [1, 0, 0, 0]
      - [0, 0, 1, 0.05]
      - [0, -1, 0, 0.05]
      - [0, 0, 0, 1]
    vignetting_beta: [0.1, 0.05, 0.01]
    vignetting_norm: half_diagonal
    time_offset_s: 0.001
lidar:
  type: livox_custom
  topic: /livox/lidar
  T_b_l: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]
  min_range_m: 0.5
  max_range_m: 50
imu:
  topic: /livox/imu
  update_rate: 200
  accelerometer_noise_density: 0.002
  accelerometer_random_walk: 0.003
  gyroscope_noise_density: 0.00017
  gyroscope_random_walk: 0.00002
  accel_unit: g
)";

// kValidRig with `from` (which must occur exactly once) replaced by `to`.
std::string edit(const std::string& from, const std::string& to, std::string text = kValidRig) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test bug: '" << from << "' not in the rig";
  EXPECT_EQ(text.find(from, at + 1), std::string::npos) << "test bug: '" << from << "' twice";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

class RigYamlErrors : public ::testing::Test {
 protected:
  // Writes `yaml` to <tmp>/<file>, loads it, expects failure and every piece in the message.
  void expectError(const std::string& yaml, const std::string& file,
                   const std::vector<std::string>& pieces) {
    const std::string path = test::writeFile(dir_, file, yaml);
    Result<RigCalib> rig = loadRigCalib(path);
    ASSERT_FALSE(rig.ok()) << "loaded a bad rig from " << path;
    const std::string& msg = rig.error();
    EXPECT_NE(msg.find(path), std::string::npos) << "no file name in: " << msg;
    for (const std::string& p : pieces) {
      EXPECT_NE(msg.find(p), std::string::npos) << "'" << p << "' missing from: " << msg;
    }
  }
  std::string dir_ = test::makeTempDir();
};

TEST_F(RigYamlErrors, ValidBaseRigLoads) {
  const std::string path = test::writeFile(dir_, "valid.yaml", kValidRig);
  Result<RigCalib> rig = loadRigCalib(path);
  ASSERT_TRUE(rig.ok()) << rig.error();
  ASSERT_EQ(rig->cameras.size(), 2u);
  EXPECT_EQ(rig->cameras[1].model, CameraModelType::kPinholeEquidistant);
  EXPECT_DOUBLE_EQ(rig->cameras[1].cy, 241.0);
  EXPECT_EQ(rig->cameras[1].width, 640);
  EXPECT_DOUBLE_EQ(rig->cameras[1].distortion[3], -0.00004);
  EXPECT_DOUBLE_EQ(rig->cameras[1].time_offset_s, 0.001);
  EXPECT_DOUBLE_EQ(rig->imu.accel_scale, 9.80665);
  EXPECT_DOUBLE_EQ(rig->lidar.min_range_m, 0.5);
  EXPECT_TRUE(validateRigCalib(*rig).ok());
}

TEST_F(RigYamlErrors, MissingKey) {
  expectError(edit("    intrinsics: [300, 301, 321, 241]\n", ""), "missing_key.yaml",
              {"cameras[1].intrinsics", "missing key"});
  expectError(edit("  gyroscope_random_walk: 0.00002\n", ""), "missing_imu_key.yaml",
              {"imu.gyroscope_random_walk", "missing key"});
}

TEST_F(RigYamlErrors, MissingSection) {
  const std::string text = kValidRig;
  expectError(text.substr(0, text.find("imu:")), "missing_section.yaml", {"imu", "missing key"});
}

TEST_F(RigYamlErrors, MissingTransform) {
  expectError(edit("  T_b_l: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n", ""),
              "missing_tf.yaml", {"lidar.T_b_l", "missing key"});
}

TEST_F(RigYamlErrors, WrongTypeTextForNumber) {
  expectError(edit("update_rate: 200", "update_rate: fast"), "wrong_type_number.yaml",
              {"imu.update_rate", "expected a number", "'fast'"});
}

TEST_F(RigYamlErrors, WrongTypeSequenceForString) {
  expectError(edit("name: cam_b", "name: [cam, b]"), "wrong_type_string.yaml",
              {"cameras[1].name", "expected a string", "[cam, b]"});
}

TEST_F(RigYamlErrors, WrongTypeFractionalResolution) {
  expectError(edit("resolution: [640, 480]", "resolution: [640.5, 480]"), "wrong_type_int.yaml",
              {"cameras[1].resolution[0]", "expected an integer", "640.5"});
}

TEST_F(RigYamlErrors, WrongTypeScalarForSection) {
  expectError(edit("lidar:\n  type: livox_custom\n", "lidar: 3\nlidar_x:\n  type: livox_custom\n"),
              "wrong_type_section.yaml", {"lidar", "expected a mapping", "3"});
}

TEST_F(RigYamlErrors, NaN) {
  expectError(edit("gyroscope_noise_density: 0.00017", "gyroscope_noise_density: .nan"), "nan.yaml",
              {"imu.gyroscope_noise_density", "finite", ".nan"});
  expectError(edit("[0.1, 0.05, 0.01]", "[0.1, nan, 0.01]"), "nan_plain.yaml",
              {"cameras[1].vignetting_beta[1]", "finite", "nan"});
}

TEST_F(RigYamlErrors, Inf) {
  expectError(edit("[300, 301, 321, 241]", "[.inf, 301, 321, 241]"), "inf.yaml",
              {"cameras[1].intrinsics[0]", "finite", ".inf"});
  expectError(edit("max_range_m: 50", "max_range_m: 1e999"), "inf_overflow.yaml",
              {"lidar.max_range_m", "finite", "1e999"});
  expectError(edit("[0, -1, 0, 0.05], [0, 0, 0, 1]]", "[0, -1, 0, -.inf], [0, 0, 0, 1]]"),
              "inf_matrix.yaml", {"cameras[0].T_b_c[2][3]", "finite", "-.inf"});
}

TEST_F(RigYamlErrors, NonPositiveFocalLength) {
  expectError(edit("[300, 301, 321, 241]", "[0, 301, 321, 241]"), "focal_zero.yaml",
              {"cameras[1].intrinsics", "focal", "[0, 301, 321, 241]"});
  expectError(edit("[300, 301, 321, 241]", "[300, -2.5, 321, 241]"), "focal_negative.yaml",
              {"cameras[1].intrinsics", "focal", "[300, -2.5, 321, 241]"});
}

TEST_F(RigYamlErrors, NonPositiveResolution) {
  expectError(edit("resolution: [640, 480]", "resolution: [0, 480]"), "res_zero.yaml",
              {"cameras[1].resolution", "> 0", "[0, 480]"});
  expectError(edit("resolution: [640, 480]", "resolution: [640, -480]"), "res_negative.yaml",
              {"cameras[1].resolution", "> 0", "[640, -480]"});
}

TEST_F(RigYamlErrors, PrincipalPointOutsideImage) {
  expectError(edit("[300, 301, 321, 241]", "[300, 301, 700.5, 241]"), "pp_outside.yaml",
              {"cameras[1].intrinsics", "principal point", "700.5"});
  expectError(edit("[300, 301, 321, 241]", "[300, 301, 321, -1]"), "pp_negative.yaml",
              {"cameras[1].intrinsics", "principal point", "-1"});
}

TEST_F(RigYamlErrors, RotationNotOrthonormal) {
  expectError(edit("      - [1, 0, 0, 0]\n", "      - [1.1, 0, 0, 0]\n"), "rot_scaled.yaml",
              {"cameras[1].T_b_c", "orthonormal", "1.1"});
  // A reflection (det -1) is orthonormal but not a rotation.
  expectError(edit("      - [1, 0, 0, 0]\n", "      - [-1, 0, 0, 0]\n"), "rot_reflection.yaml",
              {"cameras[1].T_b_c", "det +1", "[-1, 0, 0, 0]"});
  expectError(edit("[1, 0, 0, 0, 0, 1, 0, 0,", "[1, 0.01, 0, 0, 0, 1, 0, 0,"), "rot_shear.yaml",
              {"lidar.T_b_l", "orthonormal", "0.01"});
  expectError(edit("      - [0, 0, 0, 1]\n", "      - [0, 0, 0.5, 1]\n"), "bottom_row.yaml",
              {"cameras[1].T_b_c", "last row", "0.5"});
}

TEST_F(RigYamlErrors, UnknownModelName) {
  expectError(edit("model: pinhole-equidistant", "model: omni-radtan"), "model.yaml",
              {"cameras[1].model", "unknown camera model", "omni-radtan"});
  expectError(edit("    model: pinhole-equidistant\n",
                   "    camera_model: pinhole\n    distortion_model: fov\n"),
              "kalibr_distortion.yaml", {"cameras[1].distortion_model", "unknown", "fov"});
  expectError(edit("    model: pinhole-equidistant\n",
                   "    camera_model: eucm\n    distortion_model: none\n"),
              "kalibr_model.yaml", {"cameras[1].camera_model", "unknown", "eucm"});
}

TEST_F(RigYamlErrors, UnknownLidarType) {
  expectError(edit("type: livox_custom", "type: lidar9000"), "lidar_type.yaml",
              {"lidar.type", "unknown LiDAR type", "lidar9000"});
}

TEST_F(RigYamlErrors, UnknownVignettingNorm) {
  expectError(edit("vignetting_norm: half_diagonal", "vignetting_norm: diagonal"), "vig_norm.yaml",
              {"cameras[1].vignetting_norm", "unknown", "diagonal"});
}

TEST_F(RigYamlErrors, UnknownAccelUnit) {
  expectError(edit("accel_unit: g", "accel_unit: ft/s^2"), "accel_unit.yaml",
              {"imu.accel_unit", "unknown unit", "ft/s^2"});
}

TEST_F(RigYamlErrors, WrongVectorLength) {
  expectError(edit("[0.01, -0.002, 0.0003, -0.00004]", "[0.01, -0.002, 0.0003, -0.00004, 0.1]"),
              "len_distortion.yaml", {"cameras[1].distortion_coeffs", "4 numbers, got 5", "0.1]"});
  expectError(edit("intrinsics: [160, 160, 160, 120]", "intrinsics: [160, 160, 160]"),
              "len_intrinsics.yaml", {"cameras[0].intrinsics", "got 3", "[160, 160, 160]"});
  expectError(edit("[0.1, 0.05, 0.01]", "[0.1, 0.05]"), "len_vignetting.yaml",
              {"cameras[1].vignetting_beta", "got 2", "[0.1, 0.05]"});
  expectError(edit("resolution: [640, 480]", "resolution: [640]"), "len_resolution.yaml",
              {"cameras[1].resolution", "got 1", "[640]"});
  expectError(edit("0, 0, 0, 0, 1]", "0, 0, 0, 1]"), "len_matrix.yaml",
              {"lidar.T_b_l", "4x4", "[1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 1]"});
  expectError(edit("      - [0, 0, 1, 0.05]\n", "      - [0, 0, 1]\n"), "len_matrix_row.yaml",
              {"cameras[1].T_b_c", "4x4", "[0, 0, 1]"});
}

TEST_F(RigYamlErrors, VignettingNonPositiveAtImageEdge) {
  // 640x480 with a centred principal point: r^2 reaches ~1 in the corners, V(1) = -0.3.
  expectError(edit("[0.1, 0.05, 0.01]", "[-1.5, 0.2, 0.0]"), "vig_edge.yaml",
              {"cameras[1].vignetting_beta", "<= 0", "[-1.5, 0.2, 0]"});
}

TEST_F(RigYamlErrors, VignettingNonPositiveInsideTheImage) {
  // V(s) = 1 - 4.2 s + 4 s^2 is positive at s = 0 and at the corners but dips to -0.1 at 0.525.
  expectError(edit("[0.1, 0.05, 0.01]", "[-4.2, 4, 0]"), "vig_inside.yaml",
              {"cameras[1].vignetting_beta", "<= 0", "[-4.2, 4, 0]", "r^2 = 0.525"});
}

TEST_F(RigYamlErrors, VignettingRangeDependsOnTheNormalisation) {
  // cam_a: 320x240, f = 160. half_diagonal: r^2 <= 1, V >= 0.3. focal: corners at r^2 = 1.5625.
  const std::string beta =
      edit("vignetting_beta: [0.2, 0.0, 0.0]", "vignetting_beta: [-0.7, 0, 0]");
  const std::string path = test::writeFile(dir_, "vig_half_diag.yaml", beta);
  Result<RigCalib> ok = loadRigCalib(path);
  EXPECT_TRUE(ok.ok()) << ok.error();
  expectError(edit("vignetting_beta: [-0.7, 0, 0]",
                   "vignetting_beta: [-0.7, 0, 0]\n    vignetting_norm: focal", beta),
              "vig_focal.yaml", {"cameras[0].vignetting_beta", "[0, 1.5625]", "[-0.7, 0, 0]"});
}

TEST_F(RigYamlErrors, NonPositiveNoiseDensity) {
  expectError(edit("accelerometer_random_walk: 0.003", "accelerometer_random_walk: 0"),
              "noise_zero.yaml", {"imu.accelerometer_random_walk", "> 0", "0"});
  expectError(edit("gyroscope_noise_density: 0.00017", "gyroscope_noise_density: -1.7e-4"),
              "noise_negative.yaml", {"imu.gyroscope_noise_density", "> 0", "-0.00017"});
  expectError(edit("update_rate: 200", "update_rate: 0"), "rate_zero.yaml",
              {"imu.update_rate", "> 0", "0"});
}

TEST_F(RigYamlErrors, BadLidarRanges) {
  expectError(edit("max_range_m: 50", "max_range_m: 0.25"), "range_order.yaml",
              {"lidar.max_range_m", "min_range_m", "0.25"});
  expectError(edit("min_range_m: 0.5", "min_range_m: -1"), "range_negative.yaml",
              {"lidar.min_range_m", ">= 0", "-1"});
}

TEST_F(RigYamlErrors, DuplicateCameraName) {
  expectError(edit("name: cam_b", "name: cam_a"), "dup_name.yaml",
              {"cameras[1].name", "duplicate camera name", "cameras[0].name", "'cam_a'"});
}

TEST_F(RigYamlErrors, DuplicateTopic) {
  expectError(edit("topic: /cam_b/image", "topic: /cam_a/image"), "dup_topic.yaml",
              {"cameras[1].topic", "duplicate topic", "cameras[0].topic", "'/cam_a/image'"});
  expectError(edit("topic: /livox/imu", "topic: /livox/lidar"), "dup_topic_sensors.yaml",
              {"imu.topic", "duplicate topic", "lidar.topic", "'/livox/lidar'"});
}

TEST_F(RigYamlErrors, UnknownKeyInsideASensor) {
  expectError(edit("    time_offset_s: 0.001\n", "    time_offset_s: 0.001\n    vignetting: 1\n"),
              "unknown_key.yaml", {"cameras[1].vignetting", "unknown key", "1"});
}

TEST_F(RigYamlErrors, KeyGivenTwice) {
  expectError(edit("  min_range_m: 0.5\n", "  min_range_m: 0.5\n  min_range_m: 0.7\n"),
              "twice.yaml", {"lidar.min_range_m", "twice", "0.7"});
}

TEST_F(RigYamlErrors, ConflictingSpellings) {
  expectError(edit("    topic: /cam_b/image\n", "    topic: /cam_b/image\n    rostopic: /x\n"),
              "conflict_topic.yaml", {"cameras[1].rostopic", "conflicts", "/x"});
  expectError(edit("  accel_unit: g\n", "  accel_unit: g\n  accel_scale: 9.81\n"),
              "conflict_accel.yaml", {"imu.accel_scale", "conflicts", "9.81"});
  expectError(edit("    model: pinhole-equidistant\n",
                   "    model: pinhole-equidistant\n    distortion_model: radtan\n"),
              "conflict_model.yaml", {"cameras[1].distortion_model", "conflicts", "radtan"});
}

TEST_F(RigYamlErrors, SyntaxErrorNamesFileAndLine) {
  // Line 14 is cam_b's intrinsics: an unclosed flow sequence.
  expectError(edit("intrinsics: [300, 301, 321, 241]", "intrinsics: [300, 301, 321, 241"),
              "syntax.yaml", {"syntax error", "syntax.yaml:1"});
  // An unclosed flow mapping is reported where the text ends (line 3).
  expectError("cameras: []\nlidar: {type: livox_custom\n\tbad", "syntax_tab.yaml",
              {"syntax error", "syntax_tab.yaml:3:"});
}

TEST_F(RigYamlErrors, ValueErrorsNameTheLine) {
  // cam_b's intrinsics are on line 14 of kValidRig.
  expectError(edit("[300, 301, 321, 241]", "[300, 301, 321, 2410]"), "line.yaml",
              {"line.yaml:14: cameras[1].intrinsics", "2410"});
}

TEST_F(RigYamlErrors, NotAMapping) {
  expectError("- a\n- b\n", "sequence.yaml", {"expected a mapping", "[a, b]"});
  expectError("", "empty.yaml", {"expected a mapping"});
  expectError("cameras: 5\nlidar: {}\nimu: {}\n", "cameras_scalar.yaml",
              {"cameras", "expected a sequence", "5"});
}

TEST_F(RigYamlErrors, MissingFile) {
  Result<RigCalib> rig = loadRigCalib(dir_ + "does_not_exist.yaml");
  ASSERT_FALSE(rig.ok());
  EXPECT_NE(rig.error().find("does_not_exist.yaml"), std::string::npos) << rig.error();
  EXPECT_NE(rig.error().find("cannot open"), std::string::npos) << rig.error();
}

TEST_F(RigYamlErrors, ValidateNamesTheKeyPathForRigsBuiltInCode) {
  Result<RigCalib> rig = parseRigCalib(kValidRig, "inline");
  ASSERT_TRUE(rig.ok()) << rig.error();
  RigCalib bad = *rig;
  bad.cameras[1].fy = -3.0;
  Status s = validateRigCalib(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("cameras[1].intrinsics"), std::string::npos) << s.error();
  EXPECT_NE(s.error().find("-3"), std::string::npos) << s.error();

  bad = *rig;
  bad.imu.gyroscope_random_walk = std::numeric_limits<double>::quiet_NaN();
  s = validateRigCalib(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("imu.gyroscope_random_walk"), std::string::npos) << s.error();

  bad = *rig;
  bad.cameras[0].name = "cam_b";
  s = validateRigCalib(bad);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("cameras[1].name"), std::string::npos) << s.error();

  // The writer refuses what the loader would refuse.
  const std::string out = dir_ + "refused.yaml";
  Status w = writeRigCalib(bad, out);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.error().find(out), std::string::npos) << w.error();
}

}  // namespace
}  // namespace omnilivo
