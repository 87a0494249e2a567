#include "sim/sensors/camera_rig_sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

#include "estimator/core/wall_clock.h"

namespace omnilivo {
namespace {}  // namespace

Result<std::unique_ptr<CameraRigSimulator>> CameraRigSimulator::create(
    MujocoWorld* world, const Scenario& scenario, const RigCalib& rig,
    const CameraRigOptions& options) {
  if (world == nullptr) return Error{"camera rig: no world"};
  if (rig.cameras.size() != scenario.rig.cameras.size()) {
    return Error{"camera rig: calibration and scenario disagree on the number of cameras"};
  }
  if (!(options.nominal_exposure_us > 0.0) || !std::isfinite(options.nominal_exposure_us)) {
    return Error{"camera rig: nominal exposure must be > 0"};
  }
  std::unique_ptr<CameraRigSimulator> sim(new CameraRigSimulator());
  sim->world_ = world;
  sim->nominal_exposure_us_ = options.nominal_exposure_us;
  sim->lighting_ = scenario.lighting;
  for (const LightSchedule& l : scenario.lighting) {
    Status s = world->scaleLight(l.light, 1.0);
    if (!s.ok()) return Error{"scenario '" + scenario.name + "', lighting: " + s.error()};
    sim->light_names_.push_back(l.light);
  }

  int max_w = 0, max_h = 0;
  for (const CameraCalib& c : rig.cameras) {
    max_w = std::max(max_w, c.width);
    max_h = std::max(max_h, c.height);
  }
  CameraRendererConfig rc;
  rc.lp_num_threads = options.render_threads;
  rc.msaa_samples = options.msaa_samples;
  rc.min_offscreen_width = max_w;
  rc.min_offscreen_height = max_h;
  Result<std::unique_ptr<CameraRenderer>> renderer = CameraRenderer::create(world, rc);
  if (!renderer.ok()) return Error{renderer.error()};
  sim->renderer_ = std::move(renderer).value();

  for (size_t i = 0; i < rig.cameras.size(); ++i) {
    const CameraCalib& calib = rig.cameras[i];
    Camera cam;
    cam.scenario = scenario.rig.cameras[i];
    cam.K = pinholeFromCalib(calib);
    Status k_ok = sim->renderer_->checkIntrinsics(cam.K);
    if (!k_ok.ok()) return Error{"camera '" + calib.name + "': " + k_ok.error()};
    ImageFormationConfig fc;
    fc.noise_sigma_dn = options.noise_sigma_dn;
    fc.nominal_exposure_us = options.nominal_exposure_us;
    fc.produce_rgb = options.rgb;
    fc.seed = sensorSeed(scenario.seed, "camera/" + calib.name);
    Result<ImageFormation> formation = ImageFormation::create(calib, fc);
    if (!formation.ok()) return Error{formation.error()};
    cam.formation = std::move(formation).value();
    if (cam.scenario.auto_exposure) {
      AutoExposureConfig ac;
      ac.target_mean = 255.0 * cam.scenario.auto_exposure_target;
      const double us0 = cam.scenario.exposure_us_schedule.at(0.0, cam.scenario.exposure_us);
      cam.ae.emplace(ac, us0 / options.nominal_exposure_us);
    }
    sim->cameras_.push_back(std::move(cam));
  }
  return sim;
}

Status CameraRigSimulator::trigger(int64_t k, double t_s, int64_t t_ns,
                                   const Eigen::Isometry3d& T_w_b, std::vector<CameraFrame>* frames,
                                   std::vector<CameraTruth>* truths) {
  std::vector<double> factors;
  for (const LightSchedule& l : lighting_) {
    factors.push_back(std::max(0.0, l.factor.at(t_s, 1.0)));
    Status s = world_->scaleLight(l.light, factors.back());
    if (!s.ok()) return s;
  }
  for (size_t i = 0; i < cameras_.size(); ++i) {
    Camera& cam = cameras_[i];
    const auto t_render = std::chrono::steady_clock::now();
    Result<RenderedView> view =
        renderer_->render(cam.K, T_w_b * cam.scenario.T_b_c, /*with_depth=*/false);
    render_s_ += secondsSince(t_render);
    if (!view.ok()) return Error{"camera '" + cam.scenario.name + "': " + view.error()};

    const double ratio = cam.ae
                             ? cam.ae->ratio()
                             : cam.scenario.exposure_us_schedule.at(t_s, cam.scenario.exposure_us) /
                                   nominal_exposure_us_;
    const auto t_form = std::chrono::steady_clock::now();
    Result<CameraFrame> frame =
        cam.formation->makeFrame(static_cast<int>(i), t_ns, view->rgb, ratio, k);
    form_s_ += secondsSince(t_form);
    if (!frame.ok()) return Error{frame.error()};

    CameraTruth truth;
    truth.cam_id = static_cast<int>(i);
    truth.t_ns = t_ns;
    truth.exposure_ratio = ratio;
    truth.exposure_us = *frame->exposure_us;
    truth.auto_exposure = cam.ae.has_value();
    truth.mean_intensity = meanIntensity(frame->gray);
    truth.light_factors = factors;
    if (cam.ae) cam.ae->update(truth.mean_intensity);  // closed loop: sets frame k+1's ratio
    frames->push_back(std::move(frame).value());
    truths->push_back(std::move(truth));
  }
  return Status::success();
}

}  // namespace omnilivo
