#include "estimator/pipeline/vio_module.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "estimator/core/wall_clock.h"
#include "estimator/pipeline/vio_frame.h"
#include "estimator/vision/map/new_point_selection.h"
#include "estimator/vision/update/track_selection.h"

namespace omnilivo {
namespace {

using Clock = WallClock;

Eigen::Isometry3d bodyPose(const NavState& x) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = x.R_w_b;
  T.translation() = x.p_w;
  return T;
}

/// An 8-bit image of the camera's size that is neither black nor saturated (those carry no
/// photometric information).
bool usableImage(const cv::Mat& gray, const CameraModel& model) {
  if (gray.type() != CV_8UC1 || gray.cols != model.width() || gray.rows != model.height()) {
    return false;
  }
  const double mean = cv::mean(gray)[0];
  return !(mean < 2.0 || mean > 253.0);
}

}  // namespace

double VioModule::storedTau(const NavState& x, int cam) const {
  return x.tau[static_cast<size_t>(cam)] / scale_.scale(cam);
}

size_t VioModule::imagePoolBytes() const {
  size_t bytes = 0;
  for (const std::shared_ptr<ImagePyramid>& pyramid : pyramid_pool_) {
    if (!pyramid) continue;
    for (const cv::Mat& level : pyramid->levels) bytes += level.total() * level.elemSize();
  }
  return bytes;
}

void VioModule::dropPoints(const std::vector<int>& ids) {
  for (int id : ids) points_.remove(id);
}

void VioModule::processFrame(const MeasurementPacket& packet, const std::vector<ScanPoint>& scan,
                             const Eigen::Isometry3d& T_b_l, int64_t frame_index, bool update,
                             NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                             VoxelMap& map, FrameStats& stats, const PosteriorStep& posterior) {
  const Clock::time_point t_start = Clock::now();
  VisionFrameStats& vs = stats.vision;
  const int n_cams = layout.numCameras();
  vs.points_per_cam.assign(static_cast<size_t>(n_cams), 0);
  vs.sigma_per_cam.assign(static_cast<size_t>(n_cams), 0.0);
  std::vector<FrameCamera> cams = prepareCameras(packet, x, vs);
  stats.timings.vis_images_ms = msSince(t_start);
  const Clock::time_point t_tracks = Clock::now();
  if (cams.empty() || static_cast<int>(rig_.cameras.size()) != n_cams) {
    if (posterior) posterior(x, P);
    recordMapAndTau(x, P, layout, vs);
    stats.timings.vision_ms = msSince(t_start);
    return;
  }
  vs.ran = true;

  // Alg. 1 line 3 at the (LiDAR-updated) prior: the scan in W and its grids in every camera, the
  // visual points of its voxels (Eq. 17), one per grid cell and camera, their references
  // (Eq. 4, 4b), and sigma~ per camera (Eq. 19-20).
  FrameCameras frame = indexCameras(std::move(cams), model_ptrs_, n_cams);
  // Without a scan (a frame the LiDAR step left without update): the visual points in view,
  // occluded by each other's depths.
  const bool no_scan = scan.empty();
  const std::vector<Eigen::Vector3d> scan_w = scanInWorld(scan, bodyPose(x) * T_b_l);
  const std::vector<int> candidates =
      no_scan ? pointsInView(frame, points_, trackBorder()) : scanVoxelPoints(scan_w, map, points_);
  const FrameGrids grids = scanGrids(frame, no_scan ? pointPositions(candidates, points_) : scan_w,
                                     config_.depth_cell_px, config_.grid_cell_px);
  vs.candidates = static_cast<int>(candidates.size());
  CellPicks picks = pickPointPerCell(candidates, points_, frame, grids, trackBorder(),
                                     config_.occlusion_tol_abs_m, config_.occlusion_tol_rel);
  vs.occluded += picks.occluded;
  FrameTracks tracks = selectTracks(frame, picks, frame_index, vs);
  markSeenByReference(picks.seen, frame_index, points_);
  if (config_.record_tracks) vs.seen = picks.seen;
  const std::vector<VioCamera> vio_cams = camerasWithAdaptiveNoise(frame.cams, vs);
  propagateMapScales(packet.t_sync_ns);
  stats.timings.vis_tracks_ms = msSince(t_tracks);

  // Alg. 1 lines 4-16, then the posterior's error (Eq. 19's e) and map scales.
  if (update && !tracks.tracks.empty()) {
    const Clock::time_point t_update = Clock::now();
    const VioUpdateResult r =
        vioUpdate(x, P, layout, vio_cams, tracks.tracks, model_ptrs_, config_.update);
    stats.timings.vio_update_ms = msSince(t_update);
    recordPosteriorError(r, n_cams, vs);
    if (use_scale_) correctMapScales(x, P, layout, vio_cams, tracks.tracks);
  }
  if (posterior) posterior(x, P);

  // Reference-patch maintenance at the posterior: new observations, new points.
  const Clock::time_point t_points = Clock::now();
  const Eigen::Isometry3d T_w_b_post = bodyPose(x);
  moveCameras(T_w_b_post, rig_, frame.cams);
  addObservations(frame, tracks, update, packet.t_sync_ns, x, vs);
  // Not on frames without a scan: no occlusion test, a LiDAR gap keeps its points.
  if (update && !no_scan && !tracks.tracks.empty())
    vs.points_retired = retireRejectedPoints(tracks, map);
  const PosteriorScan scan_post = posteriorScan(scan, T_w_b_post, T_b_l);
  markPointsInView(points_, frame, grids, config_.occlusion_tol_abs_m, config_.occlusion_tol_rel,
                   &picks.occupied);
  addNewPoints(frame, grids, picks, scan_post, packet.t_sync_ns, frame_index, x, map, vs);
  stats.timings.vis_points_ms = msSince(t_points);

  const Clock::time_point t_color = Clock::now();
  colorScan(frame.cams, scan_post.p_w, vs);
  stats.timings.vis_color_ms = msSince(t_color);
  recordMapAndTau(x, P, layout, vs);
  stats.timings.vision_ms = msSince(t_start);
}

// The usable images of the cameras in use, with their normalised pyramids and poses at x.
std::vector<FrameCamera> VioModule::prepareCameras(const MeasurementPacket& packet,
                                                   const NavState& x, VisionFrameStats& vs) {
  std::vector<FrameCamera> cams;
  const Eigen::Isometry3d T_w_b = bodyPose(x);
  const int levels = std::max(config_.point.pyramid_levels, config_.update.levels);
  for (const CameraFrame& image : packet.images) {
    const int c = image.cam_id;
    if (c < 0 || c >= static_cast<int>(in_use_.size()) || !in_use_[static_cast<size_t>(c)]) {
      continue;
    }
    if (!usableImage(image.gray, *models_[static_cast<size_t>(c)])) {
      ++vs.images_rejected;
      continue;
    }
    std::shared_ptr<const ImagePyramid> pyramid = normalisedPyramid(c, image.gray, levels);
    if (pyramid == nullptr) {
      ++vs.images_rejected;
      continue;
    }
    cams.push_back(FrameCamera{c, &image, std::move(pyramid),
                               cameraFromWorld(T_w_b, rig_.cameras[static_cast<size_t>(c)].T_b_c)});
  }
  vs.images = static_cast<int>(cams.size());
  return cams;
}

// Eq. (5-6) into camera c's pooled pyramid (reused when nothing else holds it); null on failure.
std::shared_ptr<const ImagePyramid> VioModule::normalisedPyramid(int c, const cv::Mat& gray,
                                                                 int levels) {
  std::shared_ptr<ImagePyramid>& pyramid = pyramid_pool_[static_cast<size_t>(c)];
  if (pyramid == nullptr || pyramid.use_count() > 1) pyramid = std::make_shared<ImagePyramid>();
  if (!buildNormalisedPyramid(gray, vignetting_maps_[static_cast<size_t>(c)], levels, pyramid.get())
           .ok()) {
    return nullptr;
  }
  return pyramid;
}

// Omega_c's border: the level-0 patch fits (coarser levels leave out the points whose patch does
// not fit there, vio_update.h), so points near the image edges are tracked and can migrate.
double VioModule::trackBorder() const {
  return config_.point.patch_size / 2 + 1.0 + config_.update.border_px;
}

// Per picked point: intra-camera when the current camera has an observation (the closest view),
// else Eq. (4) migration -> Eq. (4b), else a Cross-View reference (when migration is on).
FrameTracks VioModule::selectTracks(const FrameCameras& frame, const CellPicks& picks,
                                    int64_t frame_index, VisionFrameStats& vs) {
  FrameTracks out;
  const double border = trackBorder();
  for (size_t k = 0; k < frame.cams.size(); ++k) {
    const int cam = frame.cams[k].cam_id;
    const Eigen::Vector3d centre_w = frame.cams[k].T_c_w.inverse().translation();
    for (const CellPicks::Pick& pick : picks.pick[k]) {
      if (pick.id < 0) continue;
      VisualPoint& pt = *points_.get(pick.id);
      const std::vector<bool> visible =
          visibleCameras(frame.models, frame.T_c_w_prior, pt.position_w(), border);
      const int ref_before = pt.referenceIndex();
      const TrackChoice choice = chooseReference(pt, cam, visible, frame_index, centre_w,
                                                 config_.migration, config_.reference);
      if (choice.decision.migrated) ++vs.migrations;
      if (config_.record_tracks) {
        vs.tracks.push_back(trackRecord(pt, pick.id, cam, ref_before, visible, centre_w, choice));
      }
      if (!choice.use) continue;
      VioTrack t;
      t.point = &pt;
      t.cam_cur = cam;
      t.ref_index = pt.referenceIndex();
      t.ref_tau_scale = scale_.scale(pt.referenceCamera());
      out.tracks.push_back(t);
      out.ids.push_back(pick.id);
    }
  }
  if (config_.max_tracks_per_frame > 0) {  // the paper's cap of visual points per frame
    FrameTracks kept;
    for (size_t k : capTracks(out.tracks.size(), config_.max_tracks_per_frame)) {
      kept.tracks.push_back(out.tracks[k]);
      kept.ids.push_back(out.ids[k]);
    }
    out = std::move(kept);
  }
  vs.tracked = static_cast<int>(out.tracks.size());
  return out;
}

// Eq. (19-20): the update's cameras, each with sigma~ from its previous frame's error, which is
// then cleared (a camera without rows this frame has no error next frame).
std::vector<VioCamera> VioModule::camerasWithAdaptiveNoise(const std::vector<FrameCamera>& cams,
                                                           VisionFrameStats& vs) {
  std::vector<VioCamera> vio_cams;
  for (const FrameCamera& fc : cams) {
    const size_t c = static_cast<size_t>(fc.cam_id);
    VioCamera vc;
    vc.cam_id = fc.cam_id;
    vc.camera = models_[c].get();
    vc.image = fc.pyramid.get();
    vc.T_b_c = rig_.cameras[c].T_b_c;
    vc.sigma = covariance_.update(fc.cam_id, previous_error_[c]);
    previous_error_[c].reset();
    vs.sigma_per_cam[c] = vc.sigma;
    vio_cams.push_back(vc);
  }
  return vio_cams;
}

// The map scales' random walk up to t_ns (exposure_scale.h); correctMapScales corrects them
// after the update.
void VioModule::propagateMapScales(int64_t t_ns) {
  if (!use_scale_) return;
  if (scale_t_ns_ >= 0 && t_ns > scale_t_ns_) {
    scale_.propagate(1e-9 * static_cast<double>(t_ns - scale_t_ns_));
  }
  scale_t_ns_ = std::max(scale_t_ns_, t_ns);
}

// The update's figures, and per camera the posterior error that sets the next frame's sigma~.
void VioModule::recordPosteriorError(const VioUpdateResult& r, int n_cams, VisionFrameStats& vs) {
  vs.points = r.points;
  vs.cross_view = r.cross_view;
  vs.outliers = r.outliers;
  vs.iterations = r.esikf.iterations;
  vs.outcome = r.esikf.outcome;
  vs.mean_sq_before = r.mean_sq_before;
  vs.mean_sq_after = r.mean_sq_after;
  vs.mean_sq_per_cam.assign(static_cast<size_t>(n_cams), std::numeric_limits<double>::quiet_NaN());
  for (int c = 0; c < n_cams; ++c) {
    const VioCameraStats& cam = r.cameras[static_cast<size_t>(c)];
    vs.points_per_cam[static_cast<size_t>(c)] = cam.points;
    previous_error_[static_cast<size_t>(c)] = cam.mean_sq;
    if (cam.mean_sq) vs.mean_sq_per_cam[static_cast<size_t>(c)] = *cam.mean_sq;
  }
}

// The map scales (exposure_scale.h) from the Cross-View gains at the posterior: camera c's tau
// and its map's stored references are rescaled together (the intra rows do not change), so the
// next frame's Cross-View rows see the corrected scale. At the posterior, not at the prior: the
// prior's tau_j lags camera j's exposure change since the last frame (auto exposure, a dimming),
// and gains taken there would read that lag as a map scale error, which the filter keeps.
void VioModule::correctMapScales(NavState& x, Eigen::MatrixXd& P, const StateLayout& layout,
                                 const std::vector<VioCamera>& vio_cams,
                                 const std::vector<VioTrack>& tracks) {
  const std::vector<ScaleMeasurement> gains =
      crossViewLogGains(x, layout, vio_cams, tracks, model_ptrs_, config_.update);
  const std::vector<double> factor = scale_.update(gains);
  for (int c = 0; c < layout.numCameras() && c < scale_.numCameras(); ++c) {
    const double f = factor[static_cast<size_t>(c)];
    if (f == 1.0) continue;
    x.tau[static_cast<size_t>(c)] *= f;  // the same tau, expressed in the corrected scale
    const int k = layout.tau(c).offset;
    P.row(k) *= f;
    P.col(k) *= f;
  }
}

// A new observation (Eq. 18 rules) of every tracked point the update kept (every one when
// there was no update), in its current camera at the posterior.
void VioModule::addObservations(const FrameCameras& frame, const FrameTracks& tracks, bool update,
                                int64_t t_ns, const NavState& x, VisionFrameStats& vs) {
  for (size_t i = 0; i < tracks.tracks.size(); ++i) {
    if (update && !tracks.tracks[i].inlier) continue;
    VisualPoint& pt = *points_.get(tracks.ids[i]);
    const int cam = tracks.tracks[i].cam_cur;
    const FrameCamera& fc =
        frame.cams[static_cast<size_t>(frame.slot_of[static_cast<size_t>(cam)])];
    if (!isNeeded(shouldAddObservation(pt, cam, fc.T_c_w, config_.point))) continue;
    auto obs = makeObservation(pt.position_w(), *models_[static_cast<size_t>(cam)], cam, t_ns,
                               fc.T_c_w, storedTau(x, cam), fc.pyramid, config_.point, 1.0);
    if (obs) {
      pt.addObservation(std::move(*obs), config_.point);
      ++vs.observations_added;
    }
  }
}

// New points: scan points on map planes, best Shi-Tomasi score per free cell, camera by camera
// until the visual map is full; a scan point becomes at most one point (taken).
void VioModule::addNewPoints(const FrameCameras& frame, const FrameGrids& grids,
                             const CellPicks& picks, const PosteriorScan& scan, int64_t t_ns,
                             int64_t frame_index, const NavState& x, VoxelMap& map,
                             VisionFrameStats& vs) {
  std::vector<char> taken(scan.p_w.size(), 0);
  vs.points_evicted = evictStalePoints(map, frame_index);
  for (size_t k = 0; k < frame.cams.size() && !points_.full(); ++k) {
    vs.new_points +=
        addNewPointsInCamera(frame.cams[k], grids.cells[k], picks.occupied[k], scan, t_ns,
                             frame_index, x, map, taken, vs.new_points_cell_taken);
  }
}

// Scores the candidates once (no normal needed), then looks for a plane for the best of each free
// cell, one round per try (new_point_tries_per_cell). Returns the points added.
int VioModule::addNewPointsInCamera(const FrameCamera& fc, const ImageGrid& grid,
                                    std::vector<char> occupied, const PosteriorScan& scan,
                                    int64_t t_ns, int64_t frame_index, const NavState& x,
                                    VoxelMap& map, std::vector<char>& taken, int& duplicates) {
  const std::vector<ScoredCandidate> scored = scoreNewPointCandidates(
      scan.scoring, *models_[static_cast<size_t>(fc.cam_id)], fc.T_c_w, *fc.pyramid, grid, occupied,
      config_.point.patch_size, config_.point.pyramid_levels, config_.min_shi_tomasi, 1.0);
  std::vector<char> tried(scan.p_w.size(), 0);
  int added = 0;
  for (int round = 0; round < std::max(1, config_.new_point_tries_per_cell); ++round) {
    const std::vector<NewPointPick> picks = pickNewPoints(scored, grid, occupied, tried);
    if (picks.empty()) break;
    for (const NewPointPick& pick : picks) {
      const size_t i = static_cast<size_t>(pick.candidate);
      tried[i] = 1;
      if (taken[i]) continue;
      std::optional<VisualPoint> pt = pointOnPlane(scan, i, fc, t_ns, frame_index, x, map);
      if (!pt) continue;
      RootVoxel* voxel = map.findOrCreate(pt->position_w());
      if (voxel == nullptr) continue;
      const int cell = grid.cellOf(pick.uv);
      const double z = (fc.T_c_w * pt->position_w()).z();
      if (cellHasPoint(voxel->visual_point_ids, points_, *models_[static_cast<size_t>(fc.cam_id)],
                       fc.T_c_w, grid, cell, z, config_.occlusion_tol_abs_m,
                       config_.occlusion_tol_rel)) {
        occupied[static_cast<size_t>(cell)] = 1;
        ++duplicates;
        continue;
      }
      const int id = points_.add(std::move(*pt));
      if (id < 0) break;  // the visual map is full
      voxel->visual_point_ids.push_back(id);
      taken[i] = 1;
      occupied[static_cast<size_t>(cell)] = 1;
      ++added;
    }
  }
  return added;
}

// Every track of this frame's update counts its outcome on its point; a point rejected
// retire_after_rejections times in a row goes (with its id in its voxel), so a better point can
// take its cell.
int VioModule::retireRejectedPoints(const FrameTracks& tracks, VoxelMap& map) {
  int retired = 0;
  for (size_t i = 0; i < tracks.tracks.size(); ++i) {
    VisualPoint* pt = points_.get(tracks.ids[i]);
    if (pt == nullptr) continue;  // a second track of a point retired just now
    pt->recordUpdate(tracks.tracks[i].inlier);
    if (config_.retire_after_rejections <= 0 || pt->rejections() < config_.retire_after_rejections)
      continue;
    removePoint(tracks.ids[i], map);
    ++retired;
  }
  return retired;
}

void VioModule::removePoint(int id, VoxelMap& map) {
  RootVoxel* voxel = map.find(points_.get(id)->position_w());
  if (voxel != nullptr) {
    std::vector<int>& ids = voxel->visual_point_ids;
    ids.erase(std::remove(ids.begin(), ids.end(), id), ids.end());
  }
  points_.remove(id);
}

// A full visual map (max_visual_points) gives up the least recently tracked twentieth of its
// points (ties: the smaller id), none tracked this frame, so new ground still gets points.
int VioModule::evictStalePoints(VoxelMap& map, int64_t frame_index) {
  if (!points_.full()) return 0;
  std::vector<std::pair<int64_t, int>> stale;  // (last tracked frame, id)
  points_.forEach([&](int id, const VisualPoint& pt) {
    if (pt.lastFrame() < frame_index) stale.emplace_back(pt.lastFrame(), id);
  });
  const size_t n =
      std::min(stale.size(), static_cast<size_t>(std::max(1, points_.maxPoints() / 20)));
  std::nth_element(stale.begin(), stale.begin() + static_cast<std::ptrdiff_t>(n), stale.end());
  for (size_t i = 0; i < n; ++i) removePoint(stale[i].second, map);
  return static_cast<int>(n);
}

// Scan point i on its map plane (Eq. 15) with the plane's normal, observed by fc and tracked
// this frame; nullopt when it finds no plane or the patch does not fit.
std::optional<VisualPoint> VioModule::pointOnPlane(const PosteriorScan& scan, size_t i,
                                                   const FrameCamera& fc, int64_t t_ns,
                                                   int64_t frame_index, const NavState& x,
                                                   const VoxelMap& map) const {
  const Eigen::Vector3d& p_w = scan.p_w[i];
  const std::optional<PlaneMatch> plane = map.associate(p_w, scan.covW(i));
  if (!plane) return std::nullopt;
  const Eigen::Vector3d on_plane = p_w - plane->distance * plane->plane->n_w;
  auto obs = makeObservation(on_plane, *models_[static_cast<size_t>(fc.cam_id)], fc.cam_id, t_ns,
                             fc.T_c_w, storedTau(x, fc.cam_id), fc.pyramid, config_.point, 1.0);
  if (!obs) return std::nullopt;
  VisualPoint pt(on_plane, plane->plane->n_w);
  pt.addObservation(std::move(*obs), config_.point);
  pt.markTracked(frame_index, fc.cam_id);
  return pt;
}

// The colored map at the posterior: the scan colored by every camera.
void VioModule::colorScan(const std::vector<FrameCamera>& cams,
                          const std::vector<Eigen::Vector3d>& scan_w, VisionFrameStats& vs) {
  for (const FrameCamera& fc : cams) {
    vs.colored_points_frame += colored_->colorPoints(
        scan_w, *models_[static_cast<size_t>(fc.cam_id)], fc.T_c_w, fc.frame->rgb, fc.frame->gray);
  }
}

// The map sizes and every camera's tau with its std relative to the gauge camera, after the frame.
void VioModule::recordMapAndTau(const NavState& x, const Eigen::MatrixXd& P,
                                const StateLayout& layout, VisionFrameStats& vs) const {
  vs.colored_points = static_cast<int64_t>(colored_->size());
  vs.visual_map_points = points_.size();
  vs.tau_per_cam = x.tau;
  vs.tau_ratio_log_std_per_cam = tauRatioLogStd(x.tau, P, layout, scale_, gauge_);
}

}  // namespace omnilivo
