#pragma once
// Value checks of a rig calibration (ranges, rigid transforms, vignetting), shared by the YAML
// loader and validateRigCalib() for rigs built in code. Each check names the offending key
// relative to its sensor ("intrinsics", "T_b_c") so the caller can prefix file and key path.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "estimator/types/rig.h"

namespace omnilivo {
namespace yaml_io {

/// Largest |R^T R - I| entry and |det R - 1| accepted for a rotation block. Blocks that pass but
/// are not orthonormal to 1e-12 (hand-rounded calibrations) are projected onto SO(3).
constexpr double kRotationTolerance = 1e-4;

/// Standard gravity, the factor of `accel_unit: g`.
constexpr double kStandardGravity = 9.80665;

struct CheckFailure {
  std::string key;      // relative to the sensor, e.g. "intrinsics"
  std::string problem;  // e.g. "focal length fu must be > 0"
  std::string value;    // the bad value as text
};

/// A 4x4 rigid transform: finite, bottom row [0 0 0 1], rotation within kRotationTolerance.
std::optional<CheckFailure> checkRigidTransform(const Eigen::Matrix4d& T, const std::string& key);

/// The transform of a matrix that passed checkRigidTransform, rotation projected onto SO(3) when
/// it is not orthonormal to 1e-12 (an orthonormal input is kept bit for bit).
Eigen::Isometry3d toIsometry(const Eigen::Matrix4d& T);

/// Largest r^2 over the image for the camera's `vignetting_norm` (rig.h), i.e. the r^2 range
/// [0, r_max^2] on which Eq. (6) must stay positive. nullopt when it is unbounded (a fisheye
/// whose corners are at or beyond 90 degrees with `focal` normalisation) or the distortion
/// cannot be inverted at the corners.
std::optional<double> vignettingMaxR2(const CameraCalib& cam);

/// Minimum of Eq. (6) V(s) = 1 + b1 s + b2 s^2 + b3 s^3 over s = r^2 in [0, s_max] (exact: the
/// endpoints and the stationary points inside), and where it is reached.
double vignettingMin(const std::array<double, 3>& beta, double s_max, double* s_at_min);

std::optional<CheckFailure> checkCamera(const CameraCalib& cam);
std::optional<CheckFailure> checkLidar(const LidarCalib& lidar);
std::optional<CheckFailure> checkImu(const ImuCalib& imu);

}  // namespace yaml_io
}  // namespace omnilivo
