#include "estimator/pipeline/vio_module.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_set>

#include <opencv2/core.hpp>

#include "estimator/vision/map/migration.h"
#include "estimator/vision/map/new_point_selection.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/update/track_selection.h"
#include "estimator/vision/update/vio_update.h"
#include "estimator/core/wall_clock.h"

namespace omnilivo {
namespace {

using Clock = WallClock;

Eigen::Isometry3d bodyPose(const NavState& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = x.R_w_b;
  T.translation() = x.p_w;
  return T;
}

}  // namespace

/// One camera of the current frame.
struct VioModule::FrameCamera {
  int cam_id = 0;
  const CameraFrame* frame = nullptr;
  std::shared_ptr<const ImagePyramid> pyramid;
  Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();  // at the prior
};

VioModule::VioModule(const VisionConfig& config, const RigCalib& rig)
    : config_(config), rig_(rig), points_(config.max_visual_points), colored_() {
  const int n = static_cast<int>(rig.cameras.size());
  auto warn = [this](const std::string& w) { warning_ += (warning_.empty() ? "" : "; ") + w; };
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
  auto cov = AdaptiveCovariance::create(n, config_.covariance);
  if (cov.ok()) {
    covariance_ = std::move(*cov);
  } else {
    warn("vision.covariance: " + cov.error() + " (defaults used)");
    covariance_ = AdaptiveCovariance(n);
  }
  previous_error_.assign(static_cast<size_t>(n), std::nullopt);
  colored_ = std::make_shared<ColoredMap>(config_.colored_map);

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
  models_.resize(static_cast<size_t>(n));
  vignetting_.resize(static_cast<size_t>(n));
  vignetting_maps_.resize(static_cast<size_t>(n));
  pyramid_pool_.resize(static_cast<size_t>(n));
  for (int c = 0; c < n; ++c) {
    const CameraCalib& calib = rig.cameras[static_cast<size_t>(c)];
    std::string error;
    models_[static_cast<size_t>(c)] = makeCameraModel(calib, &error);
    auto vig = VignettingModel::create(calib);
    if (!models_[static_cast<size_t>(c)] || !vig.ok()) {
      if (in_use_[static_cast<size_t>(c)]) {
        warn("vision: camera " + std::to_string(c) +
             " unusable: " + (error.empty() ? vig.error() : error));
      }
      models_[static_cast<size_t>(c)].reset();
      in_use_[static_cast<size_t>(c)] = 0;
      continue;
    }
    vignetting_maps_[static_cast<size_t>(c)] = vig->map();
    vignetting_[static_cast<size_t>(c)] = std::move(*vig);
  }
  for (int c = 0; c < n; ++c) {
    model_ptrs_.push_back(models_[static_cast<size_t>(c)].get());
    if (in_use_[static_cast<size_t>(c)]) used_.push_back(c);
  }
  gauge_ = used_.empty() ? 0 : used_.front();
  config_.update.gauge_camera =
      config_.update.gauge == VioUpdateConfig::Gauge::kFixedCamera ? gauge_ : -1;
  use_scale_ = config_.update.intra_reference_tau == VioUpdateConfig::IntraReferenceTau::kStored &&
               config_.update.estimate_tau && config_.update.exposure_scale.enabled;
  ExposureScaleConfig scale_config = config_.update.exposure_scale;
  scale_config.enabled = use_scale_;
  scale_ = ExposureScale(n, gauge_, scale_config);
}

double VioModule::storedTau(const NavState& x, int cam) const {
  return x.tau[static_cast<size_t>(cam)] / scale_.scale(cam);
}

void VioModule::dropPoints(const std::vector<int>& ids) {
  for (int id : ids) points_.remove(id);
}

std::vector<VioModule::FrameCamera> VioModule::prepareCameras(const MeasurementPacket& packet,
                                                              const NavState& x,
                                                              FrameStats& stats) {
  std::vector<FrameCamera> cams;
  const Eigen::Isometry3d T_w_b = bodyPose(x);
  const int levels = std::max(config_.point.pyramid_levels, config_.update.levels);
  for (const CameraFrame& image : packet.images) {
    const int c = image.cam_id;
    if (c < 0 || c >= static_cast<int>(in_use_.size()) || !in_use_[static_cast<size_t>(c)]) {
      continue;
    }
    const CameraModel& model = *models_[static_cast<size_t>(c)];
    if (image.gray.type() != CV_8UC1 || image.gray.cols != model.width() ||
        image.gray.rows != model.height()) {
      ++stats.vision.images_rejected;
      continue;
    }
    const double mean = cv::mean(image.gray)[0];
    if (mean < 2.0 || mean > 253.0) {  // black or saturated: no photometric information
      ++stats.vision.images_rejected;
      continue;
    }
    std::shared_ptr<ImagePyramid>& pyramid = pyramid_pool_[static_cast<size_t>(c)];
    if (pyramid == nullptr || pyramid.use_count() > 1) pyramid = std::make_shared<ImagePyramid>();
    if (!buildNormalisedPyramid(image.gray, vignetting_maps_[static_cast<size_t>(c)], levels,
                                pyramid.get())
             .ok()) {
      ++stats.vision.images_rejected;
      continue;
    }
    FrameCamera fc;
    fc.cam_id = c;
    fc.frame = &image;
    fc.pyramid = pyramid;
    fc.T_c_w = (T_w_b * rig_.cameras[static_cast<size_t>(c)].T_b_c).inverse();
    cams.push_back(std::move(fc));
  }
  stats.vision.images = static_cast<int>(cams.size());
  return cams;
}

void VioModule::processFrame(const MeasurementPacket& packet, const std::vector<ScanPoint>& scan,
                             const Eigen::Isometry3d& T_b_l, int64_t frame_index, bool update,
                             NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                             VoxelMap& map, FrameStats& stats) {
  const Clock::time_point t_start = Clock::now();
  VisionFrameStats& vs = stats.vision;
  const int n_cams = layout.numCameras();
  vs.points_per_cam.assign(static_cast<size_t>(n_cams), 0);
  vs.sigma_per_cam.assign(static_cast<size_t>(n_cams), 0.0);
  std::vector<FrameCamera> cams = prepareCameras(packet, x, stats);
  stats.timings.vis_images_ms = msSince(t_start);
  const Clock::time_point t_tracks = Clock::now();
  if (cams.empty() || static_cast<int>(rig_.cameras.size()) != n_cams) {
    vs.tau_per_cam = x.tau;
    vs.tau_ratio_log_std_per_cam = tauRatioLogStd(x.tau, P, layout, scale_, gauge_);
    vs.visual_map_points = points_.size();
    vs.colored_points = static_cast<int64_t>(colored_->size());
    stats.timings.vision_ms = msSince(t_start);
    return;
  }
  vs.ran = true;
  const int patch = config_.point.patch_size;
  // Omega_c: the level-0 patch fits (coarser levels leave out the points whose patch does not
  // fit there, vio_update.h), so points near the image edges are tracked and can migrate.
  const double border0 = patch / 2 + 1.0 + config_.update.border_px;

  // The scan in W at the (LiDAR-updated) prior, and its depth grid in every camera.
  const Eigen::Isometry3d T_w_l = bodyPose(x) * T_b_l;
  std::vector<Eigen::Vector3d> scan_w;
  scan_w.reserve(scan.size());
  for (const ScanPoint& s : scan) scan_w.push_back(T_w_l * s.p_l);
  std::vector<DepthGrid> depth;
  std::vector<ImageGrid> grids;
  for (const FrameCamera& fc : cams) {
    const CameraModel& m = *models_[static_cast<size_t>(fc.cam_id)];
    depth.emplace_back(m.width(), m.height(), config_.depth_cell_px);
    grids.emplace_back(m.width(), m.height(), config_.grid_cell_px);
    for (const Eigen::Vector3d& p : scan_w) {
      const Eigen::Vector3d p_c = fc.T_c_w * p;
      Eigen::Vector2d uv;
      if (m.project(p_c, &uv) == ProjectionStatus::kOk) depth.back().add(uv, p_c.z());
    }
  }

  // Candidates: the visual points of the root voxels the scan hits (Eq. 17), in scan order.
  std::vector<int> candidates;
  {
    std::unordered_set<const RootVoxel*> seen_voxels;
    std::unordered_set<int> seen_ids;
    for (const Eigen::Vector3d& p : scan_w) {
      const RootVoxel* v = map.find(p);
      if (v == nullptr || v->visual_point_ids.empty() || !seen_voxels.insert(v).second) continue;
      for (int id : v->visual_point_ids) {
        if (points_.contains(id) && seen_ids.insert(id).second) candidates.push_back(id);
      }
    }
  }
  vs.candidates = static_cast<int>(candidates.size());

  // Visibility, occlusion, current camera; one point per grid cell and camera (the nearest).
  std::vector<const CameraModel*> frame_models(static_cast<size_t>(n_cams), nullptr);
  std::vector<Eigen::Isometry3d> T_c_w(static_cast<size_t>(n_cams), Eigen::Isometry3d::Identity());
  std::vector<int> slot_of(static_cast<size_t>(n_cams), -1);
  for (size_t k = 0; k < cams.size(); ++k) {
    frame_models[static_cast<size_t>(cams[k].cam_id)] =
        models_[static_cast<size_t>(cams[k].cam_id)].get();
    T_c_w[static_cast<size_t>(cams[k].cam_id)] = cams[k].T_c_w;
    slot_of[static_cast<size_t>(cams[k].cam_id)] = static_cast<int>(k);
  }
  struct Pick {
    int id = -1;
    double depth = 0.0;
  };
  std::vector<std::pair<int, int>> seen;  // (id, cam_cur) of every visible, unoccluded point
  std::vector<std::vector<Pick>> cell_pick(cams.size());
  std::vector<std::vector<char>> occupied(cams.size());
  for (size_t k = 0; k < cams.size(); ++k) {
    cell_pick[k].assign(static_cast<size_t>(grids[k].numCells()), Pick{});
    occupied[k].assign(static_cast<size_t>(grids[k].numCells()), 0);
  }
  for (int id : candidates) {
    const VisualPoint& pt = *points_.get(id);
    const std::vector<bool> visible = visibleCameras(frame_models, T_c_w, pt.position_w(), border0);
    const int cam_cur =
        selectCurrentCamera(frame_models, T_c_w, pt.position_w(), visible, pt.referenceCamera());
    if (cam_cur < 0) continue;
    const int k = slot_of[static_cast<size_t>(cam_cur)];
    const Eigen::Vector3d p_c = cams[static_cast<size_t>(k)].T_c_w * pt.position_w();
    Eigen::Vector2d uv;
    frame_models[static_cast<size_t>(cam_cur)]->project(p_c, &uv);
    const int cell = grids[static_cast<size_t>(k)].cellOf(uv);
    if (cell < 0) continue;
    occupied[static_cast<size_t>(k)][static_cast<size_t>(cell)] = 1;
    if (depth[static_cast<size_t>(k)].occluded(uv, p_c.z(), config_.occlusion_tol_abs_m,
                                               config_.occlusion_tol_rel)) {
      ++vs.occluded;
      continue;
    }
    Pick& pick = cell_pick[static_cast<size_t>(k)][static_cast<size_t>(cell)];
    if (pick.id < 0 || p_c.z() < pick.depth) pick = Pick{id, p_c.z()};
    seen.emplace_back(id, cam_cur);
  }

  // References: intra-camera when the current camera has an observation (the closest view),
  // else Eq. (4) migration -> Eq. (4b), else a Cross-View reference (when migration is on).
  std::vector<VioTrack> tracks;
  std::vector<int> track_ids;
  for (size_t k = 0; k < cams.size(); ++k) {
    const int cam = cams[k].cam_id;
    const Eigen::Vector3d centre_w = cams[k].T_c_w.inverse().translation();
    for (const Pick& pick : cell_pick[k]) {
      if (pick.id < 0) continue;
      VisualPoint& pt = *points_.get(pick.id);
      const TrackChoice choice =
          chooseReference(pt, cam, visibleCameras(frame_models, T_c_w, pt.position_w(), border0),
                          frame_index, centre_w, config_.migration, config_.reference);
      if (choice.decision.migrated) ++vs.migrations;
      if (!choice.use) continue;
      VioTrack t;
      t.point = &pt;
      t.cam_cur = cam;
      t.ref_index = pt.referenceIndex();
      t.ref_tau_scale = scale_.scale(pt.referenceCamera());
      tracks.push_back(t);
      track_ids.push_back(pick.id);
    }
  }
  vs.tracked = static_cast<int>(tracks.size());
  // Eq. (4)'s temporal_migrated looks at the last frame the point was seen by its reference
  // camera i: a point that is now only in j and was in i at most migration.max_frame_gap frames
  // ago migrated i -> j. (Marking every camera would make the frames a point spends in j as a
  // Cross-View track without a j observation, or the frames it needs to cross the band between
  // two abutting FoVs where no patch fits, hide that it came from i.)
  for (const auto& [id, cam] : seen) {
    VisualPoint& pt = *points_.get(id);
    if (cam == pt.referenceCamera()) pt.markTracked(frame_index, cam);
  }

  // Eq. (19-20): sigma~ per camera from the previous frame's error.
  std::vector<VioCamera> vio_cams;
  for (const FrameCamera& fc : cams) {
    VioCamera vc;
    vc.cam_id = fc.cam_id;
    vc.camera = models_[static_cast<size_t>(fc.cam_id)].get();
    vc.image = fc.pyramid.get();
    vc.T_b_c = rig_.cameras[static_cast<size_t>(fc.cam_id)].T_b_c;
    vc.sigma = covariance_.update(fc.cam_id, previous_error_[static_cast<size_t>(fc.cam_id)]);
    previous_error_[static_cast<size_t>(fc.cam_id)].reset();
    vs.sigma_per_cam[static_cast<size_t>(fc.cam_id)] = vc.sigma;
    vio_cams.push_back(vc);
  }

  // The map scales' random walk up to this frame (exposure_scale.h); they are corrected after
  // the update below.
  if (use_scale_) {
    if (scale_t_ns_ >= 0 && packet.t_sync_ns > scale_t_ns_) {
      scale_.propagate(1e-9 * static_cast<double>(packet.t_sync_ns - scale_t_ns_));
    }
    scale_t_ns_ = std::max(scale_t_ns_, packet.t_sync_ns);
  }

  stats.timings.vis_tracks_ms = msSince(t_tracks);

  // Alg. 1 lines 4-16.
  if (update && !tracks.empty()) {
    const Clock::time_point t0 = Clock::now();
    const VioUpdateResult r =
        vioUpdate(x, P, layout, vio_cams, tracks, model_ptrs_, config_.update);
    stats.timings.vio_update_ms = msSince(t0);
    vs.points = r.points;
    vs.cross_view = r.cross_view;
    vs.outliers = r.outliers;
    vs.iterations = r.esikf.iterations;
    vs.outcome = r.esikf.outcome;
    vs.mean_sq_before = r.mean_sq_before;
    vs.mean_sq_after = r.mean_sq_after;
    for (int c = 0; c < n_cams; ++c) {
      vs.points_per_cam[static_cast<size_t>(c)] = r.cameras[static_cast<size_t>(c)].points;
      previous_error_[static_cast<size_t>(c)] = r.cameras[static_cast<size_t>(c)].mean_sq;
    }
    // The map scales (exposure_scale.h) from the Cross-View gains at the posterior: camera c's
    // tau and its map's stored references are rescaled together (the intra rows do not change),
    // so the next frame's Cross-View rows see the corrected scale. At the posterior, not at the
    // prior: the prior's tau_j lags camera j's exposure change since the last frame (auto
    // exposure, a dimming), and gains taken there read that lag as a map scale error, which the
    // filter (its scale constant, or nearly) keeps: camera 2's auto-exposure ratio in
    // `illumination` was 5.0% off on average at the prior, 1.9% at the posterior.
    if (use_scale_) {
      const std::vector<ScaleMeasurement> gains =
          crossViewLogGains(x, layout, vio_cams, tracks, model_ptrs_, config_.update);
      const std::vector<double> factor = scale_.update(gains);
      for (int c = 0; c < n_cams && c < scale_.numCameras(); ++c) {
        const double f = factor[static_cast<size_t>(c)];
        if (f == 1.0) continue;
        x.tau[static_cast<size_t>(c)] *= f;  // the same tau, expressed in the corrected scale
        const int k = layout.tau(c).offset;
        P.row(k) *= f;
        P.col(k) *= f;
      }
    }
  }

  // Reference-patch maintenance at the posterior: tracking history and new observations.
  const Clock::time_point t_points = Clock::now();
  const Eigen::Isometry3d T_w_b_post = bodyPose(x);
  for (FrameCamera& fc : cams) {
    fc.T_c_w = (T_w_b_post * rig_.cameras[static_cast<size_t>(fc.cam_id)].T_b_c).inverse();
  }
  for (size_t i = 0; i < tracks.size(); ++i) {
    if (update && !tracks[i].inlier) continue;
    VisualPoint& pt = *points_.get(track_ids[i]);
    const int cam = tracks[i].cam_cur;
    const FrameCamera& fc = cams[static_cast<size_t>(slot_of[static_cast<size_t>(cam)])];
    if (!isNeeded(shouldAddObservation(pt, cam, fc.T_c_w, config_.point))) continue;
    auto obs =
        makeObservation(pt.position_w(), *models_[static_cast<size_t>(cam)], cam, packet.t_sync_ns,
                        fc.T_c_w, storedTau(x, cam), fc.pyramid, config_.point, 1.0);
    if (obs) {
      pt.addObservation(std::move(*obs), config_.point);
      ++vs.observations_added;
    }
  }

  // New points: scan points on map planes, best Shi-Tomasi score per free cell.
  // The scan is in L: W <- L at the posterior is T_w_b_post * T_b_l (not T_w_b_post alone).
  const Eigen::Isometry3d T_w_l_post = T_w_b_post * T_b_l;
  std::vector<PlanePointCandidate> plane_points;
  plane_points.reserve(scan.size());
  for (const ScanPoint& s : scan)
    plane_points.push_back({T_w_l_post * s.p_l, Eigen::Vector3d::Zero()});
  const Eigen::Matrix3d R_w_l = T_w_b_post.linear() * T_b_l.linear();
  std::vector<char> used_candidate(plane_points.size(), 0);
  std::vector<PlanePointCandidate> unit_normal_points = plane_points;  // scoring needs no normal
  for (PlanePointCandidate& c : unit_normal_points) c.n_w = Eigen::Vector3d::UnitZ();
  for (size_t k = 0; k < cams.size() && !points_.full(); ++k) {
    const FrameCamera& fc = cams[k];
    const CameraModel& model = *models_[static_cast<size_t>(fc.cam_id)];
    // Score first (once; no normal needed), then look for a plane for the best few of each
    // cell, one round per try.
    std::vector<char> occ = occupied[k];
    const std::vector<ScoredCandidate> scored =
        scoreNewPointCandidates(unit_normal_points, model, fc.T_c_w, *fc.pyramid, grids[k], occ,
                                patch, config_.point.pyramid_levels, config_.min_shi_tomasi, 1.0);
    std::vector<char> tried(plane_points.size(), 0);
    for (int round = 0; round < std::max(1, config_.new_point_tries_per_cell); ++round) {
      const std::vector<NewPointPick> picks = pickNewPoints(scored, grids[k], occ, tried);
      if (picks.empty()) break;
      for (const NewPointPick& pick : picks) {
        const size_t ci = static_cast<size_t>(pick.candidate);
        tried[ci] = 1;
        if (used_candidate[ci]) continue;
        const Eigen::Vector3d p_w = plane_points[ci].p_w;
        const Eigen::Matrix3d cov_w = R_w_l * scan[ci].cov_l * R_w_l.transpose();
        const std::optional<PlaneMatch> plane = map.associate(p_w, cov_w);
        if (!plane) continue;
        // The point on its plane (Eq. 15), normal from the plane.
        const Eigen::Vector3d on_plane = p_w - plane->distance * plane->plane->n_w;
        auto obs = makeObservation(on_plane, model, fc.cam_id, packet.t_sync_ns, fc.T_c_w,
                                   storedTau(x, fc.cam_id), fc.pyramid, config_.point, 1.0);
        if (!obs) continue;
        VisualPoint pt(on_plane, plane->plane->n_w);
        pt.addObservation(std::move(*obs), config_.point);
        pt.markTracked(frame_index, fc.cam_id);
        RootVoxel* voxel = map.findOrCreate(on_plane);
        if (voxel == nullptr) continue;
        const int id = points_.add(std::move(pt));
        if (id < 0) break;
        voxel->visual_point_ids.push_back(id);
        used_candidate[ci] = 1;
        occ[static_cast<size_t>(grids[k].cellOf(pick.uv))] = 1;
        ++vs.new_points;
      }
    }
  }

  stats.timings.vis_points_ms = msSince(t_points);

  // Colored map at the posterior.
  const Clock::time_point t_color = Clock::now();
  std::vector<Eigen::Vector3d> scan_post;
  scan_post.reserve(plane_points.size());
  for (const PlanePointCandidate& c : plane_points) scan_post.push_back(c.p_w);
  for (const FrameCamera& fc : cams) {
    const std::vector<Eigen::Vector3d>& pts = scan_post;
    vs.colored_points_frame += colored_->colorPoints(pts, *models_[static_cast<size_t>(fc.cam_id)],
                                                     fc.T_c_w, fc.frame->rgb, fc.frame->gray);
  }
  stats.timings.vis_color_ms = msSince(t_color);
  vs.colored_points = static_cast<int64_t>(colored_->size());
  vs.visual_map_points = points_.size();
  vs.tau_per_cam = x.tau;
  vs.tau_ratio_log_std_per_cam = tauRatioLogStd(x.tau, P, layout, scale_, gauge_);
  stats.timings.vision_ms = msSince(t_start);
}

}  // namespace omnilivo
