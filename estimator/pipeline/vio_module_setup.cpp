// VioModule's construction: settings checked (defaults for invalid ones), the cameras in use, their
// models and vignetting maps, the gauge camera and the map scales.
#include "estimator/pipeline/vio_module.h"

#include <algorithm>
#include <memory>
#include <string>
#include <utility>

namespace omnilivo {

VioModule::VioModule(const VisionConfig& config, const RigCalib& rig)
    : config_(config), rig_(rig), points_(config.max_visual_points), colored_() {
  const int n = static_cast<int>(rig.cameras.size());
  validateConfig(n);
  previous_error_.assign(static_cast<size_t>(n), std::nullopt);
  colored_ = std::make_shared<ColoredMap>(config_.colored_map);
  chooseCameras(rig);
  loadCameraModels(rig);
  setGauge(n);
}

void VioModule::warn(const std::string& warning) {
  warning_ += (warning_.empty() ? "" : "; ") + warning;
}

// Invalid settings are replaced by defaults (with a warning); the update's patches are the
// points' patches, on at most their levels.
void VioModule::validateConfig(int n_cams) {
  if (const Status s = validate(config_.point); !s.ok()) {
    warn("vision: " + s.error() + " (defaults used)");
    config_.point = VisualPointConfig{};
  }
  if (const Status s = validate(config_.update); !s.ok()) {
    warn("vision: " + s.error() + " (defaults used)");
    config_.update = VioUpdateConfig{};
  }
  config_.update.patch_size = config_.point.patch_size;
  config_.update.levels = std::min(config_.update.levels, config_.point.pyramid_levels);
  auto cov = AdaptiveCovariance::create(n_cams, config_.covariance);
  if (cov.ok()) {
    covariance_ = std::move(*cov);
  } else {
    warn("vision.covariance: " + cov.error() + " (defaults used)");
    covariance_ = AdaptiveCovariance(n_cams);
  }
}

// in_use_: every rig camera when the config names none, else those named by index or by name.
void VioModule::chooseCameras(const RigCalib& rig) {
  const int n = static_cast<int>(rig.cameras.size());
  in_use_.assign(static_cast<size_t>(n), config_.cameras.empty() && config_.camera_names.empty());
  for (int c : config_.cameras) {
    if (c >= 0 && c < n) {
      in_use_[static_cast<size_t>(c)] = 1;
    } else {
      warn("vision.cameras: no camera " + std::to_string(c) + " in the rig (" + std::to_string(n) +
           " cameras)");
    }
  }
  for (const std::string& name : config_.camera_names) {
    bool found = false;
    for (int c = 0; c < n; ++c) {
      if (rig.cameras[static_cast<size_t>(c)].name == name) {
        in_use_[static_cast<size_t>(c)] = 1;
        found = true;
      }
    }
    if (!found) warn("vision.cameras: no camera named '" + name + "' in the rig");
  }
}

// Camera models and vignetting maps; a camera whose calibration gives neither is not used.
void VioModule::loadCameraModels(const RigCalib& rig) {
  const size_t n = rig.cameras.size();
  models_.resize(n);
  vignetting_.resize(n);
  vignetting_maps_.resize(n);
  pyramid_pool_.resize(n);
  for (size_t c = 0; c < n; ++c) {
    std::string error;
    models_[c] = makeCameraModel(rig.cameras[c], &error);
    auto vig = VignettingModel::create(rig.cameras[c]);
    if (!models_[c] || !vig.ok()) {
      if (in_use_[c]) {
        warn("vision: camera " + std::to_string(c) +
             " unusable: " + (error.empty() ? vig.error() : error));
      }
      models_[c].reset();
      in_use_[c] = 0;
      continue;
    }
    vignetting_maps_[c] = vig->map();
    vignetting_[c] = std::move(*vig);
  }
  for (size_t c = 0; c < n; ++c) {
    model_ptrs_.push_back(models_[c].get());
    if (in_use_[c]) used_.push_back(static_cast<int>(c));
  }
}

// The gauge camera (the first in use) and whether the map scales are estimated.
void VioModule::setGauge(int n_cams) {
  gauge_ = used_.empty() ? 0 : used_.front();
  config_.update.gauge_camera =
      config_.update.gauge == VioUpdateConfig::Gauge::kFixedCamera ? gauge_ : -1;
  use_scale_ = config_.update.intra_reference_tau == VioUpdateConfig::IntraReferenceTau::kStored &&
               config_.update.estimate_tau && config_.update.exposure_scale.enabled;
  ExposureScaleConfig scale_config = config_.update.exposure_scale;
  scale_config.enabled = use_scale_;
  scale_ = ExposureScale(n_cams, gauge_, scale_config);
}

}  // namespace omnilivo
