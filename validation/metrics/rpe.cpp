#include "validation/metrics/rpe.h"

#include <algorithm>
#include <cmath>

#include "validation/metrics/ate.h"

namespace omnilivo {
namespace {

std::vector<double> accumulatedPath(const Trajectory& t) {
  std::vector<double> acc(t.size(), 0.0);
  for (size_t i = 1; i < t.size(); ++i) {
    acc[i] = acc[i - 1] + (t[i].T_w_b.translation() - t[i - 1].T_w_b.translation()).norm();
  }
  return acc;
}

}  // namespace

const char* rpeUnitName(RpeUnit unit) { return unit == RpeUnit::kMeters ? "m" : "frames"; }

double pathLength(const Trajectory& trajectory) {
  return trajectory.empty() ? 0.0 : accumulatedPath(trajectory).back();
}

Result<std::vector<std::pair<size_t, size_t>>> selectRpeSegments(const Trajectory& gt,
                                                                 const RpeOptions& options) {
  using Segments = std::vector<std::pair<size_t, size_t>>;
  if (!(options.delta > 0.0) || !std::isfinite(options.delta)) {
    return Error{"RPE: delta must be a positive number, got " + std::to_string(options.delta)};
  }
  Segments segments;
  const size_t n = gt.size();
  if (options.unit == RpeUnit::kFrames) {
    if (options.delta != std::floor(options.delta) || options.delta > 1e9) {
      return Error{"RPE: a delta in frames must be a whole number, got " +
                   std::to_string(options.delta)};
    }
    const size_t d = static_cast<size_t>(options.delta);
    const size_t step = options.all_pairs ? 1 : d;
    for (size_t i = 0; i + d < n; i += step) {
      segments.emplace_back(i, i + d);
    }
    return segments;
  }

  const std::vector<double> acc = accumulatedPath(gt);
  if (!options.all_pairs) {
    size_t start = 0;
    for (size_t i = 1; i < n; ++i) {
      if (acc[i] - acc[start] >= options.delta) {
        segments.emplace_back(start, i);
        start = i;
      }
    }
    return segments;
  }
  if (!(options.rel_tol >= 0.0)) {
    return Error{"RPE: rel_tol must be >= 0, got " + std::to_string(options.rel_tol)};
  }
  const double tol = options.rel_tol * options.delta;
  for (size_t i = 0; i + 1 < n; ++i) {
    // acc is non-decreasing: the best j is at or just before the first acc >= acc[i] + delta.
    const double target = acc[i] + options.delta;
    const auto it =
        std::lower_bound(acc.begin() + static_cast<std::ptrdiff_t>(i) + 1, acc.end(), target);
    size_t best = n;
    double best_err = 0.0;
    for (auto c : {it - 1, it}) {
      if (c <= acc.begin() + static_cast<std::ptrdiff_t>(i) || c >= acc.end()) {
        continue;
      }
      const double err = std::abs(*c - target);
      if (best == n || err < best_err) {
        best = static_cast<size_t>(c - acc.begin());
        best_err = err;
      }
    }
    if (best != n && best_err <= tol) {
      segments.emplace_back(i, best);
    }
  }
  return segments;
}

Result<RpeResult> computeRpe(const Trajectory& gt, const Trajectory& est,
                             const RpeOptions& options) {
  if (gt.size() != est.size()) {
    return Error{"RPE: " + std::to_string(gt.size()) + " ground-truth vs " +
                 std::to_string(est.size()) + " estimated poses; pass matched trajectories"};
  }
  auto segments = selectRpeSegments(gt, options);
  if (!segments) {
    return Error{segments.error()};
  }
  RpeResult r;
  r.options = options;
  r.segments = std::move(*segments);
  for (const auto& [i, j] : r.segments) {
    const Eigen::Isometry3d delta_gt = gt[i].T_w_b.inverse() * gt[j].T_w_b;
    const Eigen::Isometry3d delta_est = est[i].T_w_b.inverse() * est[j].T_w_b;
    const Eigen::Isometry3d E = delta_gt.inverse() * delta_est;
    r.translation_errors_m.push_back(E.translation().norm());
    r.rotation_errors_deg.push_back(rotationAngleDeg(E.linear()));
  }
  r.translation_m = computeErrorStats(r.translation_errors_m);
  r.rotation_deg = computeErrorStats(r.rotation_errors_deg);
  return r;
}

}  // namespace omnilivo
