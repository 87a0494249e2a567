#include "estimator/vision/map/visual_map.h"

#include <limits>

namespace omnilivo {

int VisualMap::add(VisualPoint point) {
  if (full() || points_.size() >= static_cast<size_t>(std::numeric_limits<int>::max())) return -1;
  const int id = static_cast<int>(points_.size());
  points_.push_back(std::make_unique<VisualPoint>(std::move(point)));
  ++size_;
  return id;
}

void VisualMap::remove(int id) {
  if (get(id) == nullptr) return;
  points_[static_cast<size_t>(id)].reset();
  --size_;
}

VisualPoint* VisualMap::get(int id) {
  if (id < 0 || id >= static_cast<int>(points_.size())) return nullptr;
  return points_[static_cast<size_t>(id)].get();
}

const VisualPoint* VisualMap::get(int id) const {
  if (id < 0 || id >= static_cast<int>(points_.size())) return nullptr;
  return points_[static_cast<size_t>(id)].get();
}

int64_t VisualMap::numObservations() const {
  int64_t n = 0;
  forEach([&n](int, const VisualPoint& pt) { n += pt.numObservations(); });
  return n;
}

size_t VisualMap::approxMemoryBytes() const {
  size_t bytes = points_.capacity() * sizeof(points_[0]);
  forEach([&bytes](int, const VisualPoint& pt) { bytes += pt.approxMemoryBytes(); });
  return bytes;
}

}  // namespace omnilivo
