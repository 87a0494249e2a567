#include "tests/drawn/drawn_frames.h"

#include <algorithm>
#include <chrono>
#include <utility>
#include <variant>

#include "sim/sequence/sequence_simulator.h"
#include "sim/world/mujoco_world.h"
#include "sim/world/scene_mesh.h"
#include "tests/drawn/drawn_run.h"

namespace omnilivo::drawn {
namespace {

/// A second caster over the scene (the simulator keeps its own inside the LiDAR simulator).
Result<std::shared_ptr<const RayCaster>> sceneCaster(const Scenario& scenario) {
  Result<std::unique_ptr<MujocoWorld>> world = MujocoWorld::load(scenario.scene);
  if (!world.ok()) return Error{world.error()};
  Result<SceneMesh> mesh = buildSceneMesh((*world)->model(), (*world)->data());
  if (!mesh.ok()) return Error{mesh.error()};
  Result<std::unique_ptr<RayCaster>> caster = RayCaster::create(std::move(mesh).value());
  if (!caster.ok()) return Error{caster.error()};
  return std::shared_ptr<const RayCaster>(std::move(caster).value());
}

}  // namespace

Eigen::Isometry3d DrawnFrames::truthAt(int64_t t_ns) const {
  const PoseDerivatives s = trajectory->State(seconds(t_ns));
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = s.R_w_b;
  T.translation() = s.p_w;
  return T;
}

Eigen::Vector3d DrawnFrames::velocityAt(int64_t t_ns) const {
  return trajectory->State(seconds(t_ns)).v_w;
}

int DrawnFrames::imageAt(int cam, int64_t t_ns) const {
  for (size_t i = 0; i < images.size(); ++i) {
    if (images[i].cam_id == cam && images[i].t_ns == t_ns) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int64_t> DrawnFrames::triggers() const {
  std::vector<int64_t> out;
  for (const CameraFrame& f : images) {
    if (out.empty() || out.back() != f.t_ns) out.push_back(f.t_ns);
  }
  return out;
}

std::optional<SurfaceHit> DrawnFrames::surfaceAt(int cam, int64_t t_ns,
                                                 const Eigen::Vector2d& uv) const {
  const CameraCalib& c = rig.cameras[static_cast<size_t>(cam)];
  const Eigen::Isometry3d T_w_c = truthAt(t_ns) * c.T_b_c;
  const Eigen::Vector3d dir_w =
      T_w_c.linear() *
      Eigen::Vector3d((uv.x() - c.cx) / c.fx, (uv.y() - c.cy) / c.fy, 1.0).normalized();
  WorldRay ray;
  ray.origin_w = T_w_c.translation().cast<float>();
  ray.dir_w = dir_w.cast<float>();
  const RayHit hit = caster->intersect(ray);
  if (!hit.hit) return std::nullopt;
  SurfaceHit out;
  out.distance_m = hit.distance;
  out.p_w = T_w_c.translation() + out.distance_m * dir_w;
  out.n_w = hit.normal_w.cast<double>().normalized();
  if (out.n_w.dot(dir_w) > 0.0) out.n_w = -out.n_w;
  return out;
}

DrawnFrames simulateFrames(const Scenario& scenario, const DrawnRunOptions& options, double until_s,
                           bool render) {
  const auto t_start = std::chrono::steady_clock::now();
  DrawnFrames out;
  SequenceOptions o;
  o.cameras = render;
  o.rgb = false;
  o.image_noise_sigma_dn = options.image_noise_sigma_dn;
  o.render_threads = 1;
  Result<std::unique_ptr<SequenceSimulator>> created = SequenceSimulator::create(scenario, o);
  if (!created.ok()) {
    out.error = created.error();
    return out;
  }
  SequenceSimulator& sim = **created;
  out.scenario = sim.scenario();
  out.rig = sim.rig();
  out.t0_ns = sim.t_begin_ns();
  out.walk_start_s = out.scenario.trajectory.walk.static_start_s;
  out.trajectory = std::make_shared<SplineTrajectory>(sim.trajectory());
  Result<std::shared_ptr<const RayCaster>> caster = sceneCaster(out.scenario);
  if (!caster.ok()) {
    out.error = caster.error();
    return out;
  }
  out.caster = std::move(caster).value();
  const int64_t t_end_ns = out.t0_ns + static_cast<int64_t>(until_s * 1e9);
  SimStep step;
  while (sim.next(step)) {
    if (auto* imu = std::get_if<ImuSample>(&step.measurement)) {
      if (imu->t_ns > t_end_ns) break;
      out.imu.push_back(*imu);
      out.imu_truth.push_back(step.imu.value_or(ImuTruth{}));
    } else if (auto* scan = std::get_if<LidarScan>(&step.measurement)) {
      if (scan->t_ns > t_end_ns) break;
      out.scans.push_back(std::move(*scan));
    } else if (auto* frame = std::get_if<CameraFrame>(&step.measurement)) {
      if (frame->t_ns > t_end_ns) break;
      out.images.push_back(std::move(*frame));
      out.camera_truth.push_back(step.camera.value_or(CameraTruth{}));
    }
  }
  if (!sim.error().empty()) out.error = "simulation: " + sim.error();
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  countDrawnRun(out.wall_s);
  return out;
}

}  // namespace omnilivo::drawn
