#include "estimator/vision/map/visual_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "estimator/core/math_constants.h"
#include "estimator/core/so3.h"

namespace omnilivo {
namespace {}  // namespace

Status validate(const VisualPointConfig& c) {
  if (c.patch_size < 2)
    return configFieldError("visual point config", "patch_size", ">= 2", c.patch_size);
  if (c.pyramid_levels < 1 || c.pyramid_levels > 8) {
    return configFieldError("visual point config", "pyramid_levels", "in [1, 8]", c.pyramid_levels);
  }
  if (c.max_observations < 2)
    return configFieldError("visual point config", "max_observations", ">= 2", c.max_observations);
  if (c.warp_margin_px < 0 || c.warp_margin_px > 64) {
    return configFieldError("visual point config", "warp_margin_px", "in [0, 64]",
                            c.warp_margin_px);
  }
  if (!(c.min_translation_m >= 0.0) || !std::isfinite(c.min_translation_m)) {
    return configFieldError("visual point config", "min_translation_m", "finite and >= 0",
                            c.min_translation_m);
  }
  if (!(c.min_rotation_deg >= 0.0) || !std::isfinite(c.min_rotation_deg)) {
    return configFieldError("visual point config", "min_rotation_deg", "finite and >= 0",
                            c.min_rotation_deg);
  }
  if (!(c.min_view_angle_deg >= 0.0) || !std::isfinite(c.min_view_angle_deg)) {
    return configFieldError("visual point config", "min_view_angle_deg", "finite and >= 0",
                            c.min_view_angle_deg);
  }
  return Status::success();
}

double viewAngle(const Eigen::Vector3d& p_w, const Eigen::Vector3d& centre_a_w,
                 const Eigen::Vector3d& centre_b_w) {
  const Eigen::Vector3d a = centre_a_w - p_w, b = centre_b_w - p_w;
  if (!(a.norm() > 0.0) || !(b.norm() > 0.0)) return 0.0;
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

VisualPoint::VisualPoint(const Eigen::Vector3d& p_w, const Eigen::Vector3d& n_w) : p_w_(p_w) {
  const double norm = n_w.norm();
  n_w_ = norm > 0.0 && std::isfinite(norm) ? Eigen::Vector3d(n_w / norm) : Eigen::Vector3d::Zero();
}

const VisualObservation* VisualPoint::reference() const {
  return ref_index_ >= 0 ? &observations_[ref_index_] : nullptr;
}

int VisualPoint::referenceCamera() const {
  return ref_index_ >= 0 ? observations_[ref_index_].cam_id : -1;
}

bool VisualPoint::setReference(int index) {
  if (index < 0 || index >= numObservations()) return false;
  ref_index_ = index;
  return true;
}

int VisualPoint::latestIndex() const {
  int best = -1;
  for (int k = 0; k < numObservations(); ++k) {
    if (best < 0 || observations_[k].t_ns >= observations_[best].t_ns) best = k;
  }
  return best;
}

size_t observationBytes(const VisualObservation& obs) {
  constexpr size_t kMatHeaderBytes = sizeof(cv::Mat) + 64;  // header + shared buffer bookkeeping
  size_t bytes = sizeof(VisualObservation);
  for (const std::vector<float>& level : obs.patch.levels)
    bytes += sizeof(level) + level.capacity() * sizeof(float);
  bytes += obs.image_origin.capacity() * sizeof(Eigen::Vector2i);
  if (obs.image && !obs.image_origin.empty()) {
    bytes += sizeof(ImagePyramid);
    for (const cv::Mat& level : obs.image->levels)
      bytes += kMatHeaderBytes + level.total() * level.elemSize();
  }
  return bytes;
}

int VisualPoint::addObservation(VisualObservation obs, const VisualPointConfig& config) {
  observation_bytes_ += observationBytes(obs);
  observations_.push_back(std::move(obs));
  int new_index = numObservations() - 1;
  if (ref_index_ < 0) ref_index_ = new_index;
  const int max_obs = std::max(2, config.max_observations);
  while (numObservations() > max_obs) {
    const int drop =
        observationToDrop(observations_, p_w_, ref_index_, new_index, config.drop_rule);
    if (drop < 0) break;
    observation_bytes_ -= observationBytes(observations_[static_cast<size_t>(drop)]);
    observations_.erase(observations_.begin() + drop);
    if (ref_index_ > drop) --ref_index_;
    if (new_index > drop) --new_index;
  }
  return new_index;
}

int observationToDrop(const std::vector<VisualObservation>& observations,
                      const Eigen::Vector3d& p_w, int keep_a, int keep_b,
                      VisualPointConfig::DropRule rule) {
  const int n = static_cast<int>(observations.size());
  int best = -1;
  double best_key = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    if (k == keep_a || k == keep_b) continue;
    double key;
    if (rule == VisualPointConfig::DropRule::kOldest) {
      key = static_cast<double>(observations[k].t_ns);
    } else {
      // Angle to the nearest other observation's viewing ray: the smallest is the most redundant.
      key = std::numeric_limits<double>::infinity();
      const Eigen::Vector3d c_k = observations[k].cameraCentre_w();
      for (int m = 0; m < n; ++m) {
        if (m != k) key = std::min(key, viewAngle(p_w, c_k, observations[m].cameraCentre_w()));
      }
    }
    // Ties (equal angles, equal times): the oldest, then the lowest index.
    if (best < 0 || key < best_key ||
        (key == best_key && observations[k].t_ns < observations[best].t_ns)) {
      best = k;
      best_key = key;
    }
  }
  return best;
}

ObservationNeed shouldAddObservation(const VisualPoint& point, int cam_id,
                                     const Eigen::Isometry3d& T_c_w,
                                     const VisualPointConfig& config) {
  if (!T_c_w.matrix().allFinite()) return ObservationNeed::kInvalid;
  const int last = point.latestIndex();
  if (last < 0) return ObservationNeed::kFirst;
  const VisualObservation& prev = point.observations()[last];
  if (prev.cam_id != cam_id) return ObservationNeed::kNewCamera;
  const Eigen::Vector3d c_now = T_c_w.inverse().translation();
  const Eigen::Vector3d c_prev = prev.cameraCentre_w();
  if ((c_now - c_prev).norm() > config.min_translation_m) return ObservationNeed::kTranslation;
  const Eigen::Matrix3d R_prev_now = prev.T_c_w.linear() * T_c_w.linear().transpose();
  if (so3::log(R_prev_now).norm() > config.min_rotation_deg * kDegToRad) {
    return ObservationNeed::kRotation;
  }
  if (viewAngle(point.position_w(), c_prev, c_now) > config.min_view_angle_deg * kDegToRad) {
    return ObservationNeed::kViewAngle;
  }
  return ObservationNeed::kNotNeeded;
}

std::optional<VisualObservation> makeObservation(const Eigen::Vector3d& p_w,
                                                 const CameraModel& camera, int cam_id,
                                                 int64_t t_ns, const Eigen::Isometry3d& T_c_w,
                                                 double tau,
                                                 std::shared_ptr<const ImagePyramid> image,
                                                 const VisualPointConfig& config, double border) {
  if (image == nullptr || !p_w.allFinite() || !T_c_w.matrix().allFinite()) return std::nullopt;
  VisualObservation obs;
  if (camera.project(T_c_w * p_w, &obs.uv) != ProjectionStatus::kOk) return std::nullopt;
  if (!extractPatchPyramid(*image, obs.uv, config.patch_size, config.pyramid_levels, &obs.patch,
                           border)) {
    return std::nullopt;
  }
  auto window = std::make_shared<ImagePyramid>();
  if (!cropPyramid(*image, obs.uv, config.patch_size, std::max(0, config.warp_margin_px),
                   config.pyramid_levels, window.get(), &obs.image_origin)) {
    return std::nullopt;
  }
  // Stored in half precision (relative step 2^-11: 0.12 at 255, far below image noise): the
  // windows are most of a long run's memory (visual_point.h).
  for (cv::Mat& level : window->levels) {
    cv::Mat half;
    level.convertTo(half, CV_16F);
    level = half;
  }
  obs.cam_id = cam_id;
  obs.t_ns = t_ns;
  obs.T_c_w = T_c_w;
  obs.tau = tau;
  obs.image = std::move(window);
  return obs;
}

bool cropPyramid(const ImagePyramid& frame, const Eigen::Vector2d& uv, int patch_size, int margin,
                 int num_levels, ImagePyramid* window, std::vector<Eigen::Vector2i>* origin) {
  window->levels.clear();
  origin->clear();
  if (num_levels < 1 || num_levels > frame.numLevels() || !uv.allFinite() || patch_size < 1 ||
      margin < 0) {
    return false;
  }
  window->levels.reserve(static_cast<size_t>(num_levels));
  origin->reserve(static_cast<size_t>(num_levels));
  const int half = patch_size / 2;
  for (int l = 0; l < num_levels; ++l) {
    const cv::Mat& img = frame.levels[static_cast<size_t>(l)];
    const Eigen::Vector2d c = uv * std::ldexp(1.0, -l);
    if (!(std::abs(c.x()) < 1e9 && std::abs(c.y()) < 1e9)) return false;
    // Samples c + o (o in [-half, patch_size - 1 - half]) read pixels floor(c) + o .. + 1.
    const int u_lo = static_cast<int>(std::floor(c.x())) - half - margin;
    const int v_lo = static_cast<int>(std::floor(c.y())) - half - margin;
    const int side = patch_size + 1 + 2 * margin;
    const int u0 = std::max(0, u_lo), v0 = std::max(0, v_lo);
    const int u1 = std::min(img.cols, u_lo + side), v1 = std::min(img.rows, v_lo + side);
    if (u1 - u0 < 2 || v1 - v0 < 2) {
      window->levels.clear();
      origin->clear();
      return false;
    }
    window->levels.push_back(img(cv::Range(v0, v1), cv::Range(u0, u1)).clone());
    origin->emplace_back(u0, v0);
  }
  return true;
}

}  // namespace omnilivo
