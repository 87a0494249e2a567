#include "estimator/pipeline/vio_frame.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "estimator/core/flat_hash_map.h"
#include "estimator/vision/map/migration.h"

namespace omnilivo {

Eigen::Isometry3d cameraFromWorld(const Eigen::Isometry3d& T_w_b, const Eigen::Isometry3d& T_b_c) {
  return (T_w_b * T_b_c).inverse();
}

FrameCameras indexCameras(std::vector<FrameCamera> cams,
                          const std::vector<const CameraModel*>& models_by_cam, int n_cams) {
  FrameCameras frame;
  frame.cams = std::move(cams);
  frame.models.assign(static_cast<size_t>(n_cams), nullptr);
  frame.T_c_w_prior.assign(static_cast<size_t>(n_cams), Eigen::Isometry3d::Identity());
  frame.slot_of.assign(static_cast<size_t>(n_cams), -1);
  for (size_t k = 0; k < frame.cams.size(); ++k) {
    const size_t c = static_cast<size_t>(frame.cams[k].cam_id);
    frame.models[c] = models_by_cam[c];
    frame.T_c_w_prior[c] = frame.cams[k].T_c_w;
    frame.slot_of[c] = static_cast<int>(k);
  }
  return frame;
}

std::vector<Eigen::Vector3d> scanInWorld(const std::vector<ScanPoint>& scan,
                                         const Eigen::Isometry3d& T_w_l) {
  std::vector<Eigen::Vector3d> scan_w;
  scan_w.reserve(scan.size());
  for (const ScanPoint& s : scan) scan_w.push_back(T_w_l * s.p_l);
  return scan_w;
}

FrameGrids scanGrids(const FrameCameras& frame, const std::vector<Eigen::Vector3d>& scan_w,
                     int depth_cell_px, int grid_cell_px) {
  FrameGrids grids;
  for (const FrameCamera& fc : frame.cams) {
    const CameraModel& m = *frame.models[static_cast<size_t>(fc.cam_id)];
    grids.depth.emplace_back(m.width(), m.height(), depth_cell_px);
    grids.cells.emplace_back(m.width(), m.height(), grid_cell_px);
    for (const Eigen::Vector3d& p : scan_w) {
      const Eigen::Vector3d p_c = fc.T_c_w * p;
      Eigen::Vector2d uv;
      if (m.project(p_c, &uv) == ProjectionStatus::kOk) grids.depth.back().add(uv, p_c.z());
    }
  }
  return grids;
}

std::vector<int> scanVoxelPoints(const std::vector<Eigen::Vector3d>& scan_w, const VoxelMap& map,
                                 const VisualMap& points) {
  // The voxels the scan hits, in scan order, then each one's 26 neighbours: a downsampled scan
  // does not hit every voxel of the surfaces it sees, and a point of a voxel it missed is still
  // in view (the depth grid tells whether it is occluded).
  std::vector<VoxelKey> keys;
  FlatHashMap<VoxelKey, char, VoxelKeyHash> seen_keys;
  seen_keys.reserve(scan_w.size());
  for (const Eigen::Vector3d& p : scan_w) {
    const VoxelKey key = map.keyOf(p);
    if (seen_keys.emplace(key, 1).second) keys.push_back(key);
  }
  const size_t num_hit = keys.size();
  seen_keys.reserve(27 * num_hit);
  for (size_t i = 0; i < num_hit; ++i) {
    for (int64_t dz = -1; dz <= 1; ++dz) {
      for (int64_t dy = -1; dy <= 1; ++dy) {
        for (int64_t dx = -1; dx <= 1; ++dx) {
          const VoxelKey n{keys[i].x + dx, keys[i].y + dy, keys[i].z + dz};
          if (seen_keys.emplace(n, 1).second) keys.push_back(n);
        }
      }
    }
  }
  std::vector<int> ids;
  std::vector<char> seen_ids(static_cast<size_t>(points.idBound()), 0);
  for (const VoxelKey& key : keys) {
    const RootVoxel* v = map.find(map.centerOf(key));
    if (v == nullptr) continue;
    for (int id : v->visual_point_ids) {
      if (!points.contains(id) || seen_ids[static_cast<size_t>(id)]) continue;
      seen_ids[static_cast<size_t>(id)] = 1;
      ids.push_back(id);
    }
  }
  return ids;
}

std::vector<int> pointsInView(const FrameCameras& frame, const VisualMap& points, double border) {
  std::vector<int> ids;
  points.forEach([&](int id, const VisualPoint& pt) {
    const std::vector<bool> visible =
        visibleCameras(frame.models, frame.T_c_w_prior, pt.position_w(), border);
    if (std::find(visible.begin(), visible.end(), true) != visible.end()) ids.push_back(id);
  });
  return ids;
}

std::vector<Eigen::Vector3d> pointPositions(const std::vector<int>& ids, const VisualMap& points) {
  std::vector<Eigen::Vector3d> p_w;
  p_w.reserve(ids.size());
  for (int id : ids) p_w.push_back(points.get(id)->position_w());
  return p_w;
}

namespace {

/// A point tracked in cam_cur also fills its cell in every other camera that sees it unoccluded:
/// no second point is made there for the same surface.
void markOtherViews(const Eigen::Vector3d& p_w, const std::vector<bool>& visible, int cam_cur,
                    const FrameCameras& frame, const FrameGrids& grids, double tol_abs,
                    double tol_rel, std::vector<std::vector<char>>* occupied) {
  for (size_t c = 0; c < visible.size(); ++c) {
    if (!visible[c] || static_cast<int>(c) == cam_cur) continue;
    const int slot = frame.slot_of[c];
    if (slot < 0) continue;
    const size_t k = static_cast<size_t>(slot);
    const Eigen::Vector3d p_c = frame.cams[k].T_c_w * p_w;
    Eigen::Vector2d uv;
    if (frame.models[c]->project(p_c, &uv) != ProjectionStatus::kOk) continue;
    const int cell = grids.cells[k].cellOf(uv);
    if (cell < 0 || grids.depth[k].occluded(uv, p_c.z(), tol_abs, tol_rel)) continue;
    (*occupied)[k][static_cast<size_t>(cell)] = 1;
  }
}

}  // namespace

CellPicks pickPointPerCell(const std::vector<int>& candidates, const VisualMap& points,
                           const FrameCameras& frame, const FrameGrids& grids, double border,
                           double occlusion_tol_abs_m, double occlusion_tol_rel) {
  CellPicks out;
  out.pick.resize(frame.cams.size());
  out.occupied.resize(frame.cams.size());
  for (size_t k = 0; k < frame.cams.size(); ++k) {
    out.pick[k].assign(static_cast<size_t>(grids.cells[k].numCells()), CellPicks::Pick{});
    out.occupied[k].assign(static_cast<size_t>(grids.cells[k].numCells()), 0);
  }
  for (int id : candidates) {
    const VisualPoint& pt = *points.get(id);
    const std::vector<bool> visible =
        visibleCameras(frame.models, frame.T_c_w_prior, pt.position_w(), border);
    const int cam_cur = selectCurrentCamera(frame.models, frame.T_c_w_prior, pt.position_w(),
                                            visible, pt.referenceCamera());
    if (cam_cur < 0) continue;
    const size_t k = static_cast<size_t>(frame.slot_of[static_cast<size_t>(cam_cur)]);
    const Eigen::Vector3d p_c = frame.cams[k].T_c_w * pt.position_w();
    Eigen::Vector2d uv;
    frame.models[static_cast<size_t>(cam_cur)]->project(p_c, &uv);
    markOtherViews(pt.position_w(), visible, cam_cur, frame, grids, occlusion_tol_abs_m,
                   occlusion_tol_rel, &out.occupied);
    const int cell = grids.cells[k].cellOf(uv);
    if (cell < 0) continue;
    out.occupied[k][static_cast<size_t>(cell)] = 1;
    if (grids.depth[k].occluded(uv, p_c.z(), occlusion_tol_abs_m, occlusion_tol_rel)) {
      ++out.occluded;
      continue;
    }
    CellPicks::Pick& pick = out.pick[k][static_cast<size_t>(cell)];
    if (pick.id < 0 || p_c.z() < pick.depth) pick = CellPicks::Pick{id, p_c.z()};
    out.seen.emplace_back(id, cam_cur);
  }
  return out;
}

void markPointsInView(const VisualMap& points, const FrameCameras& frame, const FrameGrids& grids,
                      double tol_abs, double tol_rel, std::vector<std::vector<char>>* occupied) {
  points.forEach([&](int, const VisualPoint& pt) {
    for (size_t k = 0; k < frame.cams.size(); ++k) {
      const FrameCamera& fc = frame.cams[k];
      const Eigen::Vector3d p_c = fc.T_c_w * pt.position_w();
      if (p_c.z() <= 0.0) continue;
      Eigen::Vector2d uv;
      if (frame.models[static_cast<size_t>(fc.cam_id)]->project(p_c, &uv) != ProjectionStatus::kOk)
        continue;
      const int cell = grids.cells[k].cellOf(uv);
      if (cell < 0 || (*occupied)[k][static_cast<size_t>(cell)]) continue;
      if (grids.depth[k].occluded(uv, p_c.z(), tol_abs, tol_rel)) continue;
      (*occupied)[k][static_cast<size_t>(cell)] = 1;
    }
  });
}

bool cellHasPoint(const std::vector<int>& ids, const VisualMap& points, const CameraModel& model,
                  const Eigen::Isometry3d& T_c_w, const ImageGrid& grid, int cell, double z,
                  double tol_abs, double tol_rel) {
  for (int id : ids) {
    const VisualPoint* pt = points.get(id);
    if (pt == nullptr) continue;
    const Eigen::Vector3d p_c = T_c_w * pt->position_w();
    Eigen::Vector2d uv;
    if (model.project(p_c, &uv) != ProjectionStatus::kOk || grid.cellOf(uv) != cell) continue;
    if (std::abs(p_c.z() - z) <= tol_abs + tol_rel * z) return true;
  }
  return false;
}

void markSeenByReference(const std::vector<std::pair<int, int>>& seen, int64_t frame_index,
                         VisualMap& points) {
  for (const auto& [id, cam] : seen) {
    VisualPoint& pt = *points.get(id);
    if (cam == pt.referenceCamera()) pt.markTracked(frame_index, cam);
  }
}

void moveCameras(const Eigen::Isometry3d& T_w_b, const RigCalib& rig,
                 std::vector<FrameCamera>& cams) {
  for (FrameCamera& fc : cams) {
    fc.T_c_w = cameraFromWorld(T_w_b, rig.cameras[static_cast<size_t>(fc.cam_id)].T_b_c);
  }
}

PosteriorScan posteriorScan(const std::vector<ScanPoint>& scan, const Eigen::Isometry3d& T_w_b,
                            const Eigen::Isometry3d& T_b_l) {
  PosteriorScan out;
  out.scan = &scan;
  out.p_w = scanInWorld(scan, T_w_b * T_b_l);
  out.scoring.reserve(out.p_w.size());
  for (const Eigen::Vector3d& p_w : out.p_w) {
    out.scoring.push_back({p_w, Eigen::Vector3d::UnitZ()});
  }
  out.R_w_l = T_w_b.linear() * T_b_l.linear();
  return out;
}

namespace {

ObservationRecord observationRecord(const VisualObservation& o, bool with_patch) {
  ObservationRecord r;
  r.cam_id = o.cam_id;
  r.t_ns = o.t_ns;
  r.centre_w = o.cameraCentre_w();
  r.uv = o.uv;
  r.tau = o.tau;
  r.has_image = o.image != nullptr;
  if (with_patch && !o.patch.levels.empty()) r.patch = o.patch.levels[0];
  return r;
}

}  // namespace

TrackRecord trackRecord(const VisualPoint& point, int id, int cam_cur, int ref_before,
                        const std::vector<bool>& visible, const Eigen::Vector3d& centre_w,
                        const TrackChoice& choice) {
  TrackRecord r;
  r.id = id;
  r.cam_cur = cam_cur;
  r.ref_before = ref_before;
  r.visible = visible;
  r.last_cam = point.lastCamera();
  r.last_frame = point.lastFrame();
  r.decision = choice.decision;
  r.reselected = choice.reselected;
  r.ref_after = point.referenceIndex();
  r.used = choice.use;
  r.cross_view = choice.use && choice.kind == ResidualKind::kCrossView;
  r.p_w = point.position_w();
  r.centre_w = centre_w;
  const std::vector<VisualObservation>& obs = point.observations();
  for (size_t k = 0; k < obs.size(); ++k) {
    if (k == 0 || obs[k].t_ns < r.oldest.t_ns) r.oldest = observationRecord(obs[k], false);
    if (choice.decision.migrated) r.observations.push_back(observationRecord(obs[k], true));
  }
  return r;
}

}  // namespace omnilivo
