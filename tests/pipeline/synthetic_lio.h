#pragma once
// A synthetic LiDAR-inertial sequence for the pipeline tests, generated analytically (no
// simulator): a box room with two boxes inside, a smooth trajectory that stands still for
// `static_s` and then translates and rotates (all derivatives in closed form), an IMU sampled
// from it (gyro = omega_b, accel = R_w_b^T (a_w - g_w), optional seeded white noise), and a
// LiDAR in a non-repetitive pattern over elevations -50..60 deg whose every point is the
// intersection of a ray cast from the pose at the point's own time with the scene (the stream of
// synthetic_stream.h).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/pipeline/estimator_runner.h"
#include "estimator/types/rig.h"
#include "estimator/types/trajectory.h"
#include "tests/pipeline/synthetic_stream.h"

namespace omnilivo::testing_lio {

struct SyntheticLioOptions : SyntheticStreamOptions {
  double static_s = 1.0;  // the rig stands still first (IMU initialisation)
};

/// The analytic motion: T_w_b(t) with its body rate and world acceleration.
struct MotionSample {
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();
};

class SyntheticLio {
 public:
  explicit SyntheticLio(const SyntheticLioOptions& options = {});

  const SyntheticLioOptions& options() const { return options_; }
  const RigCalib& rig() const { return rig_; }
  /// Every measurement in arrival order (IMU at its stamp, a scan at its last point's stamp).
  const std::vector<SensorMeasurement>& stream() const { return stream_; }
  std::vector<LidarScan> scans() const;
  std::vector<ImuSample> imu() const;

  /// The true motion at absolute time t_ns (seconds from t0 inside).
  MotionSample motionAt(int64_t t_ns) const;
  /// T_w_b at t_ns; with `relative_to_start`, in the estimator's world (origin at the start
  /// position; the start attitude is level with yaw 0, so no rotation is needed).
  Eigen::Isometry3d poseAt(int64_t t_ns, bool relative_to_start = true) const;
  /// The true poses at the stamps of `est` (same order), in the estimator's world.
  Trajectory truthAt(const Trajectory& est) const;

  /// First hit of a world ray with the scene (room walls and the boxes); -1 if none.
  static double castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w);

 private:
  MotionSample motionAtSeconds(double t) const;

  SyntheticLioOptions options_;
  RigCalib rig_;
  std::vector<SensorMeasurement> stream_;
};

/// A source over a fixed list of measurements (copied out one by one).
MeasurementSource sourceOf(const std::vector<SensorMeasurement>& stream);

}  // namespace omnilivo::testing_lio
