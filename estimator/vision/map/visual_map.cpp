#include "estimator/vision/map/visual_map.h"

#include <algorithm>
#include <functional>

namespace omnilivo {

int VisualMap::add(VisualPoint point) {
  if (full()) return -1;
  int id;
  if (!free_ids_.empty()) {
    std::pop_heap(free_ids_.begin(), free_ids_.end(), std::greater<int>());
    id = free_ids_.back();
    free_ids_.pop_back();
  } else {
    id = static_cast<int>(points_.size());
    points_.emplace_back();
  }
  points_[static_cast<size_t>(id)] = std::make_unique<VisualPoint>(std::move(point));
  ++size_;
  return id;
}

void VisualMap::remove(int id) {
  if (get(id) == nullptr) return;
  points_[static_cast<size_t>(id)].reset();
  free_ids_.push_back(id);
  std::push_heap(free_ids_.begin(), free_ids_.end(), std::greater<int>());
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
  size_t bytes = points_.capacity() * sizeof(points_[0]) + free_ids_.capacity() * sizeof(int);
  forEach([&bytes](int, const VisualPoint& pt) { bytes += pt.approxMemoryBytes(); });
  return bytes;
}

}  // namespace omnilivo
