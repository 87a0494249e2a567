#pragma once
// CameraRigSimulator: every camera of a scenario triggered at the same instant (paper Eq. 3).
// For trigger k at scenario time t_s it (1) scales each scheduled light by its factor at t_s
// (MujocoWorld::scaleLight), (2) renders each camera from T_w_c = T_w_b(t_s) * T_b_c, (3) forms
// the image with the camera's exposure ratio t_c = exposure_us / nominal_exposure_us
// (image_formation.h, Eq. 5-6 forwards). exposure_us is the camera's exposure_us_schedule at t_s
// (or its fixed exposure_us); a camera with auto_exposure instead runs AutoExposure as a closed
// loop: the ratio of frame k+1 comes from the mean gray level of frame k (the schedule is then
// only its starting value). Deterministic: image noise is seeded per camera and frame index.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/measurement.h"
#include "estimator/types/rig.h"
#include "sim/scenario/scenario.h"
#include "sim/sensors/camera_render.h"
#include "sim/sensors/image_formation.h"
#include "sim/sensors/sensor_truth.h"
#include "sim/world/mujoco_world.h"

namespace omnilivo {

struct CameraRigOptions {
  double nominal_exposure_us = 4000.0;  // > 0
  double noise_sigma_dn = 1.0;
  bool rgb = true;
  int render_threads = 2;
  int msaa_samples = -1;  // CameraRendererConfig::msaa_samples
};

class CameraRigSimulator {
 public:
  /// `world` must outlive the simulator; `rig.cameras[i]` is `scenario.rig.cameras[i]` (same
  /// order and sizes). Fails on unknown scheduled lights or intrinsics the renderer rejects.
  static Result<std::unique_ptr<CameraRigSimulator>> create(MujocoWorld* world,
                                                            const Scenario& scenario,
                                                            const RigCalib& rig,
                                                            const CameraRigOptions& options);

  /// Trigger `k` at scenario time t_s (stamp t_ns) with the body at T_w_b: one frame per camera
  /// in cam_id order, and their truths.
  Status trigger(int64_t k, double t_s, int64_t t_ns, const Eigen::Isometry3d& T_w_b,
                 std::vector<CameraFrame>* frames, std::vector<CameraTruth>* truths);

  const std::vector<std::string>& light_names() const { return light_names_; }
  double render_seconds() const { return render_s_; }  // wall time in Render, cumulative
  double formation_seconds() const { return form_s_; }

 private:
  struct Camera {
    ScenarioCamera scenario;
    PinholeIntrinsics K;
    std::optional<ImageFormation> formation;
    std::optional<AutoExposure> ae;
  };
  CameraRigSimulator() = default;

  MujocoWorld* world_ = nullptr;
  std::unique_ptr<CameraRenderer> renderer_;
  std::vector<Camera> cameras_;
  std::vector<LightSchedule> lighting_;
  std::vector<std::string> light_names_;
  double nominal_exposure_us_ = 4000.0;
  double render_s_ = 0.0, form_s_ = 0.0;
};

}  // namespace omnilivo
