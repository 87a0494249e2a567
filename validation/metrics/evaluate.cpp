#include "validation/metrics/evaluate.h"

#include <cstdio>
#include <string>

namespace omnilivo {
namespace {

std::string seconds(int64_t t_ns, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, static_cast<double>(t_ns) * 1e-9);
  return buf;
}

std::string span(const Trajectory& t) {
  return "[" + seconds(t.front().t_ns) + ", " + seconds(t.back().t_ns) + "] s";
}

std::vector<Eigen::Vector3d> positions(const Trajectory& t) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(t.size());
  for (const StampedPose& s : t) {
    p.push_back(s.T_w_b.translation());
  }
  return p;
}

}  // namespace

Result<EvaluationResult> evaluate(const Trajectory& gt, const Trajectory& est,
                                  const EvaluationOptions& options) {
  if (gt.empty()) {
    return Error{"ground truth has no poses"};
  }
  if (est.empty()) {
    return Error{"estimate has no poses"};
  }
  EvaluationResult r;
  r.options = options;
  r.gt_poses = gt.size();
  r.est_poses = est.size();
  r.gt_duration_s = static_cast<double>(gt.back().t_ns - gt.front().t_ns) * 1e-9;

  r.pairs = associate(gt, est, options.association);
  if (r.pairs.empty()) {
    return Error{"no matching timestamps: ground truth spans " + span(gt) + ", estimate spans " +
                 span(est) + " (max |dt| " + seconds(options.association.max_dt_ns, 6) +
                 " s, offset " + seconds(options.association.offset_ns, 6) +
                 " s added to estimate)"};
  }
  MatchedTrajectories m = selectMatched(gt, est, r.pairs);
  r.gt_path_length_m = pathLength(m.gt);

  auto S = alignPositions(options.alignment, positions(m.est), positions(m.gt));
  if (!S) {
    return Error{S.error() + " (" + std::to_string(r.pairs.size()) + " matched pairs, --align " +
                 alignmentModeName(options.alignment) + ")"};
  }
  r.S_gt_est = *S;
  Trajectory est_aligned = m.est;
  for (StampedPose& p : est_aligned) {
    p.T_w_b = r.S_gt_est.applyToPose(p.T_w_b);
  }

  r.ate = computeAte(m.gt, est_aligned);
  for (const RpeOptions& rpe_options : options.rpe) {
    auto rpe = computeRpe(m.gt, est_aligned, rpe_options);
    if (!rpe) {
      return Error{rpe.error()};
    }
    r.rpe.push_back(std::move(*rpe));
  }
  return r;
}

}  // namespace omnilivo
