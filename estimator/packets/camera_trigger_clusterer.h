#pragma once
// Groups camera images into sync triggers (paper Eq. 3: all cameras are triggered together).
// Contract: images sorted by (t_ns, cam_id); the earliest open image s starts a window
// [s, s + tolerance]; the first image of each camera inside the window joins the cluster. A
// cluster with >= min_images images is a trigger at the lower median of its stamps; a smaller one
// is "unmatched" (a late or lone image). Used by the packet builder
// (estimator/packets/packet_builder.h).

#include <cstdint>
#include <optional>
#include <vector>

#include "estimator/types/measurement.h"

namespace omnilivo {

/// One sync trigger t_sync^(k) and the images that belong to it.
struct SyncTrigger {
  int64_t t_sync_ns = 0;
  std::vector<CameraFrame> images;   // at most one per camera, sorted by cam_id
  std::vector<int> missing_cameras;  // cameras in [0, num_cameras) without an image
};

class CameraTriggerClusterer {
 public:
  /// min_images is clamped to [1, num_cameras]; tolerance_ns to >= 0.
  CameraTriggerClusterer(int num_cameras, int64_t tolerance_ns, int min_images);

  /// Adds an image; precondition: 0 <= cam_id < num_cameras.
  void add(CameraFrame frame);

  /// Stamp of the earliest image not yet in a closed cluster.
  std::optional<int64_t> earliestOpenNs() const;

  /// Closes, in time order, every cluster whose window ends before `horizon_ns` (the caller
  /// guarantees that every later add() has t_ns >= horizon_ns), or all clusters when `flush`.
  /// Triggers go to `triggers`, images of clusters below the quorum to `unmatched`.
  void close(int64_t horizon_ns, bool flush, std::vector<SyncTrigger>* triggers,
             std::vector<CameraFrame>* unmatched);

  int numCameras() const { return num_cameras_; }
  int minImages() const { return min_images_; }

 private:
  int num_cameras_;
  int64_t tolerance_ns_;
  int min_images_;
  std::vector<CameraFrame> open_;  // sorted by (t_ns, cam_id)
};

}  // namespace omnilivo
