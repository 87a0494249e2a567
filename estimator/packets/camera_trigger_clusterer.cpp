#include "estimator/packets/camera_trigger_clusterer.h"

#include <algorithm>
#include <utility>

namespace omnilivo {

namespace {

bool earlierFrame(const CameraFrame& a, const CameraFrame& b) {
  return a.t_ns != b.t_ns ? a.t_ns < b.t_ns : a.cam_id < b.cam_id;
}

}  // namespace

CameraTriggerClusterer::CameraTriggerClusterer(int num_cameras, int64_t tolerance_ns,
                                               int min_images)
    : num_cameras_(std::max(0, num_cameras)),
      tolerance_ns_(std::max<int64_t>(0, tolerance_ns)),
      min_images_(std::clamp(min_images, 1, std::max(1, num_cameras_))) {}

void CameraTriggerClusterer::add(CameraFrame frame) {
  auto pos = std::upper_bound(open_.begin(), open_.end(), frame, earlierFrame);
  open_.insert(pos, std::move(frame));
}

std::optional<int64_t> CameraTriggerClusterer::earliestOpenNs() const {
  if (open_.empty()) return std::nullopt;
  return open_.front().t_ns;
}

void CameraTriggerClusterer::close(int64_t horizon_ns, bool flush,
                                   std::vector<SyncTrigger>* triggers,
                                   std::vector<CameraFrame>* unmatched) {
  while (!open_.empty()) {
    // Window [s, s + tolerance] in 128 bits: stamps may be anywhere in the int64 range.
    const __int128 window_end = static_cast<__int128>(open_.front().t_ns) + tolerance_ns_;
    if (!flush && !(static_cast<__int128>(horizon_ns) > window_end)) return;

    std::vector<bool> taken_cam(num_cameras_, false);
    std::vector<CameraFrame> members;  // sorted by time (open_ is)
    std::vector<CameraFrame> rest;
    rest.reserve(open_.size());
    for (CameraFrame& f : open_) {
      if (static_cast<__int128>(f.t_ns) <= window_end && !taken_cam[f.cam_id]) {
        taken_cam[f.cam_id] = true;
        members.push_back(std::move(f));
      } else {
        rest.push_back(std::move(f));
      }
    }
    open_ = std::move(rest);

    if (static_cast<int>(members.size()) < min_images_) {
      for (CameraFrame& f : members) unmatched->push_back(std::move(f));
      continue;
    }
    SyncTrigger trigger;
    // Eq. (3): the common trigger stamp; the lower median is robust to one camera's offset.
    trigger.t_sync_ns = members[(members.size() - 1) / 2].t_ns;
    std::sort(members.begin(), members.end(),
              [](const CameraFrame& a, const CameraFrame& b) { return a.cam_id < b.cam_id; });
    for (int c = 0; c < num_cameras_; ++c) {
      if (!taken_cam[c]) trigger.missing_cameras.push_back(c);
    }
    trigger.images = std::move(members);
    triggers->push_back(std::move(trigger));
  }
}

}  // namespace omnilivo
