#include "validation/metrics/evaluate.h"

#include <cstdio>
#include <string>

namespace omnilivo {
namespace {

std::string Seconds(int64_t t_ns, int decimals = 3) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, static_cast<double>(t_ns) * 1e-9);
  return buf;
}

std::string Span(const Trajectory& t) {
  return "[" + Seconds(t.front().t_ns) + ", " + Seconds(t.back().t_ns) + "] s";
}

std::vector<Eigen::Vector3d> Positions(const Trajectory& t) {
  std::vector<Eigen::Vector3d> p;
  p.reserve(t.size());
  for (const StampedPose& s : t) {
    p.push_back(s.T_w_b.translation());
  }
  return p;
}

}  // namespace

Result<EvaluationResult> Evaluate(const Trajectory& gt, const Trajectory& est,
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

  r.pairs = Associate(gt, est, options.association);
  if (r.pairs.empty()) {
    return Error{"no matching timestamps: ground truth spans " + Span(gt) + ", estimate spans " +
                 Span(est) + " (max |dt| " + Seconds(options.association.max_dt_ns, 6) +
                 " s, offset " + Seconds(options.association.offset_ns, 6) +
                 " s added to estimate)"};
  }
  MatchedTrajectories m = SelectMatched(gt, est, r.pairs);
  r.gt_path_length_m = PathLength(m.gt);

  auto S = AlignPositions(options.alignment, Positions(m.est), Positions(m.gt));
  if (!S) {
    return Error{S.error() + " (" + std::to_string(r.pairs.size()) + " matched pairs, --align " +
                 AlignmentModeName(options.alignment) + ")"};
  }
  r.S_gt_est = *S;
  Trajectory est_aligned = m.est;
  for (StampedPose& p : est_aligned) {
    p.T_w_b = r.S_gt_est.ApplyToPose(p.T_w_b);
  }

  r.ate = ComputeAte(m.gt, est_aligned);
  for (const RpeOptions& rpe_options : options.rpe) {
    auto rpe = ComputeRpe(m.gt, est_aligned, rpe_options);
    if (!rpe) {
      return Error{rpe.error()};
    }
    r.rpe.push_back(std::move(*rpe));
  }
  return r;
}

}  // namespace omnilivo
