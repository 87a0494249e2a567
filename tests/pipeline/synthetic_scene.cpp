#include "tests/pipeline/synthetic_scene.h"

#include <cmath>
#include <utility>

#include "estimator/core/so3.h"

namespace omnilivo::testing_lio {
namespace {

BodyKinematics kinematicsAt(const PoseFunction& f, double t) {
  constexpr double h = 1e-4;
  const Eigen::Isometry3d a = f(t - h), m = f(t), b = f(t + h);
  BodyKinematics k;
  k.R_w_b = m.linear();
  k.a_w = (b.translation() - 2.0 * m.translation() + a.translation()) / (h * h);
  k.omega_b = so3::log(a.linear().transpose() * b.linear()) / (2.0 * h);
  return k;
}

}  // namespace

double smoothstep(double tau, double T) {
  if (tau <= 0.0) return 0.0;
  if (tau >= T) return 1.0;
  const double u = tau / T;
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}

double smoothstepIntegral(double tau, double T) {
  if (tau <= 0.0) return 0.0;
  if (tau >= T) return 0.5 * T + (tau - T);
  const double u = tau / T;
  return T * u * u * u * u * (2.5 + u * (-3.0 + u));
}

std::vector<SceneBox> corridorScene(double length_m, double width_m, double height_m,
                                    double pillar_spacing_m) {
  const double w = 0.5 * width_m;
  std::vector<SceneBox> boxes;
  boxes.push_back({{-5.0, -w, 0.0}, {length_m, w, height_m}, true});
  int k = 0;
  for (double x = 0.0; x < length_m - 1.0; x += pillar_spacing_m, ++k) {
    const double side = (k % 2 == 0) ? 1.0 : -1.0;
    const double depth = 0.3 + 0.1 * (k % 3);  // a little variety
    if (side > 0) {
      boxes.push_back({{x, w - depth, 0.0}, {x + 0.4, w, height_m}, false});
    } else {
      boxes.push_back({{x, -w, 0.0}, {x + 0.4, -w + depth, height_m}, false});
    }
    // A low box on the floor every third pillar, in the middle of the corridor's other half.
    if (k % 3 == 0)
      boxes.push_back(
          {{x + 1.0, -0.3 * side - 0.3, 0.0}, {x + 1.6, -0.3 * side + 0.3, 0.6}, false});
  }
  return boxes;
}

double SyntheticScene::castRay(const Eigen::Vector3d& o_w, const Eigen::Vector3d& d_w) const {
  return castRayInBoxes(boxes_, o_w, d_w);
}

SyntheticScene::SyntheticScene(std::vector<SceneBox> boxes, PoseFunction T_w_b_at,
                               const SyntheticSceneOptions& options)
    : boxes_(std::move(boxes)),
      T_w_b_at_(std::move(T_w_b_at)),
      options_(options),
      start_w_(T_w_b_at_(0.0).translation()),
      rig_(syntheticRig(options)) {
  const KinematicsAt kinematics_at = [this](int64_t t_ns) {
    return kinematicsAt(T_w_b_at_, secondsOf(t_ns));
  };
  const RangeAt range_at = [this](int64_t t_ns, const Eigen::Vector3d& d_l) {
    const SyntheticSceneOptions& o = options_;
    const double t_s = secondsOf(t_ns);
    if (t_s >= o.blank_from_s && t_s < o.blank_to_s) return -1.0;
    const Eigen::Isometry3d T_w_l = T_w_b_at_(t_s) * rig_.lidar.T_b_l;
    Eigen::Vector3d o_w = T_w_l.translation();
    if (o.shift_at_s >= 0.0 && t_s >= o.shift_at_s) o_w -= o.shift_w;
    const double range = castRay(o_w, T_w_l.linear() * d_l);
    return range > o.max_range_m ? -1.0 : range;
  };
  stream_ = syntheticStream(options, -7.0, 52.0, kinematics_at, range_at);
}

Eigen::Isometry3d SyntheticScene::poseAt(int64_t t_ns) const {
  Eigen::Isometry3d T = T_w_b_at_(secondsOf(t_ns));
  T.translation() -= start_w_;
  return T;
}

Trajectory SyntheticScene::truthAt(const Trajectory& est) const {
  Trajectory gt;
  gt.reserve(est.size());
  for (const StampedPose& p : est) gt.push_back(StampedPose{p.t_ns, poseAt(p.t_ns)});
  return gt;
}

}  // namespace omnilivo::testing_lio
