#include "tests/drawn/drawn_view.h"

#include <algorithm>
#include <string>
#include <utility>

#include "sim/world/mujoco_world.h"
#include "sim/world/scene_mesh.h"

namespace omnilivo::drawn {

Result<std::unique_ptr<DrawnTruthScene>> DrawnTruthScene::create(const DrawnRun& run) {
  for (const CameraCalib& c : run.rig.cameras) {
    const bool distorted =
        std::any_of(c.distortion.begin(), c.distortion.end(), [](double k) { return k != 0.0; });
    if (c.model != CameraModelType::kPinholeRadtan || distorted) {
      return Error{"camera " + c.name + ": the truth view needs an undistorted pinhole camera"};
    }
  }
  Result<std::unique_ptr<MujocoWorld>> world = MujocoWorld::load(run.scenario.scene);
  if (!world.ok()) return Error{world.error()};
  Result<SceneMesh> mesh = buildSceneMesh((*world)->model(), (*world)->data());
  if (!mesh.ok()) return Error{mesh.error()};
  Result<std::unique_ptr<RayCaster>> caster = RayCaster::create(std::move(mesh).value());
  if (!caster.ok()) return Error{caster.error()};
  std::unique_ptr<DrawnTruthScene> scene(new DrawnTruthScene());
  scene->run_ = &run;
  scene->rig_ = run.rig;
  scene->caster_ = std::move(caster).value();
  return scene;
}

std::optional<Eigen::Vector3d> DrawnTruthScene::surfaceAt(int cam, int64_t t_ns,
                                                          const Eigen::Vector2d& uv) const {
  const CameraCalib& c = rig_.cameras[static_cast<size_t>(cam)];
  const Eigen::Isometry3d T_w_c = run_->truthAt(t_ns) * c.T_b_c;
  const Eigen::Vector3d ray_c((uv.x() - c.cx) / c.fx, (uv.y() - c.cy) / c.fy, 1.0);
  WorldRay ray;
  ray.origin_w = T_w_c.translation().cast<float>();
  ray.dir_w = (T_w_c.linear() * ray_c.normalized()).cast<float>();
  const RayHit hit = caster_->intersect(ray);
  if (!hit.hit) return std::nullopt;
  return T_w_c.translation() +
         static_cast<double>(hit.distance) * (T_w_c.linear() * ray_c.normalized());
}

TrueView DrawnTruthScene::view(int cam, const Eigen::Isometry3d& T_w_b, const Eigen::Vector3d& p_w,
                               double border_px, double occlusion_tol_m) const {
  TrueView v;
  const CameraCalib& c = rig_.cameras[static_cast<size_t>(cam)];
  const Eigen::Isometry3d T_w_c = T_w_b * c.T_b_c;
  const Eigen::Vector3d p_c = T_w_c.inverse() * p_w;
  v.in_front = p_c.z() > kMinDepthM;
  if (!v.in_front) return v;
  v.uv = Eigen::Vector2d(c.fx * p_c.x() / p_c.z() + c.cx, c.fy * p_c.y() / p_c.z() + c.cy);
  v.margin_px = std::min({v.uv.x() - border_px, (c.width - 1 - border_px) - v.uv.x(),
                          v.uv.y() - border_px, (c.height - 1 - border_px) - v.uv.y()});
  v.in_region = v.margin_px >= 0.0;
  const Eigen::Vector3d d_w = p_w - T_w_c.translation();
  const double dist = d_w.norm();
  WorldRay ray;
  ray.origin_w = T_w_c.translation().cast<float>();
  ray.dir_w = (d_w / dist).cast<float>();
  const RayHit hit = caster_->intersect(ray);
  if (hit.hit && hit.distance < dist - occlusion_tol_m) {
    v.occluded = true;
    v.occluder_m = dist - hit.distance;
  }
  return v;
}

}  // namespace omnilivo::drawn
