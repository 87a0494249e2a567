#include "tests/pipeline/synthetic_lio.h"

#include <algorithm>
#include <cmath>
#include <memory>

namespace omnilivo::testing_lio {
namespace {

const Eigen::Vector3d kStart_w(0.0, 0.0, 1.2);  // body position while static

/// Quintic smoothstep from 0 (tau <= 0) to 1 (tau >= T) with its first two derivatives.
void envelope(double tau, double T, double* e, double* de, double* dde) {
  if (tau <= 0.0) {
    *e = *de = *dde = 0.0;
    return;
  }
  if (tau >= T) {
    *e = 1.0;
    *de = *dde = 0.0;
    return;
  }
  const double u = tau / T;
  *e = u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
  *de = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
  *dde = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
}

Eigen::Matrix3d rotZ(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }
Eigen::Matrix3d rotY(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).matrix(); }
Eigen::Matrix3d rotX(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).matrix(); }

}  // namespace

double SyntheticLio::castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w) {
  static const std::vector<SceneBox> kRoom = boxRoomScene();
  return castRayInBoxes(kRoom, o_w, d_w);
}

MotionSample SyntheticLio::motionAtSeconds(double t) const {
  const double tau = t - options_.static_s;
  double e, de, dde;
  envelope(tau, 1.5, &e, &de, &dde);
  // Translation: p = p0 + e(tau) q(tau).
  const Eigen::Vector3d A(1.5, 1.0, 0.2), w(0.8, 1.1, 1.7);
  const double tt = std::max(tau, 0.0);
  const Eigen::Vector3d q(A.x() * (1.0 - std::cos(w.x() * tt)), A.y() * std::sin(w.y() * tt),
                          A.z() * std::sin(w.z() * tt));
  const Eigen::Vector3d dq(A.x() * w.x() * std::sin(w.x() * tt),
                           A.y() * w.y() * std::cos(w.y() * tt),
                           A.z() * w.z() * std::cos(w.z() * tt));
  const Eigen::Vector3d ddq(A.x() * w.x() * w.x() * std::cos(w.x() * tt),
                            -A.y() * w.y() * w.y() * std::sin(w.y() * tt),
                            -A.z() * w.z() * w.z() * std::sin(w.z() * tt));
  MotionSample m;
  m.p_w = kStart_w + e * q;
  m.v_w = de * q + e * dq;
  m.a_w = dde * q + 2.0 * de * dq + e * ddq;
  // Rotation: R = Rz(yaw) Ry(pitch) Rx(roll), each angle e(tau) * amp * sin(freq tau).
  auto angle = [&](double amp, double freq, double* a, double* da) {
    *a = e * amp * std::sin(freq * tt);
    *da = de * amp * std::sin(freq * tt) + e * amp * freq * std::cos(freq * tt);
  };
  double yaw, dyaw, pitch, dpitch, roll, droll;
  angle(0.6, 0.9, &yaw, &dyaw);
  angle(0.15, 1.3, &pitch, &dpitch);
  angle(0.1, 1.6, &roll, &droll);
  m.R_w_b = rotZ(yaw) * rotY(pitch) * rotX(roll);
  // Body rate of ZYX Euler angles.
  m.omega_b = Eigen::Vector3d(droll - dyaw * std::sin(pitch),
                              dpitch * std::cos(roll) + dyaw * std::sin(roll) * std::cos(pitch),
                              -dpitch * std::sin(roll) + dyaw * std::cos(roll) * std::cos(pitch));
  return m;
}

MotionSample SyntheticLio::motionAt(int64_t t_ns) const {
  return motionAtSeconds(static_cast<double>(t_ns - options_.t0_ns) * 1e-9);
}

Eigen::Isometry3d SyntheticLio::poseAt(int64_t t_ns, bool relative_to_start) const {
  const MotionSample m = motionAt(t_ns);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = m.R_w_b;
  T.translation() = relative_to_start ? Eigen::Vector3d(m.p_w - kStart_w) : m.p_w;
  return T;
}

Trajectory SyntheticLio::truthAt(const Trajectory& est) const {
  Trajectory gt;
  for (const StampedPose& p : est) gt.push_back(StampedPose{p.t_ns, poseAt(p.t_ns)});
  return gt;
}

SyntheticLio::SyntheticLio(const SyntheticLioOptions& options)
    : options_(options), rig_(syntheticRig(options)) {
  const KinematicsAt kinematics_at = [this](int64_t t_ns) {
    const MotionSample m = motionAt(t_ns);
    return BodyKinematics{m.R_w_b, m.a_w, m.omega_b};
  };
  const RangeAt range_at = [this](int64_t t_ns, const Eigen::Vector3d& d_l) {
    const Eigen::Isometry3d T_w_b = poseAt(t_ns, /*relative_to_start=*/false);
    const Eigen::Isometry3d T_w_l = T_w_b * rig_.lidar.T_b_l;
    return castRay(T_w_l.translation(), T_w_l.linear() * d_l);
  };
  stream_ = syntheticStream(options, -50.0, 60.0, kinematics_at, range_at);
}

std::vector<LidarScan> SyntheticLio::scans() const {
  std::vector<LidarScan> out;
  for (const SensorMeasurement& m : stream_) {
    if (const auto* s = std::get_if<LidarScan>(&m)) out.push_back(*s);
  }
  return out;
}

std::vector<ImuSample> SyntheticLio::imu() const {
  std::vector<ImuSample> out;
  for (const SensorMeasurement& m : stream_) {
    if (const auto* s = std::get_if<ImuSample>(&m)) out.push_back(*s);
  }
  return out;
}

MeasurementSource sourceOf(const std::vector<SensorMeasurement>& stream) {
  auto next = std::make_shared<size_t>(0);
  return [&stream, next](SensorMeasurement& m) {
    if (*next >= stream.size()) return false;
    m = stream[(*next)++];
    return true;
  };
}

}  // namespace omnilivo::testing_lio
