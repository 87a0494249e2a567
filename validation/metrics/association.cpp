#include "validation/metrics/association.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace omnilivo {
namespace {

int64_t absDiff(int64_t a, int64_t b) { return a > b ? a - b : b - a; }

}  // namespace

std::vector<MatchedPair> associate(const Trajectory& gt, const Trajectory& est,
                                   const AssociationOptions& options) {
  std::vector<MatchedPair> pairs;
  if (gt.empty() || est.empty() || options.max_dt_ns < 0) {
    return pairs;
  }

  // Ground-truth indices ordered by time (the Trajectory contract says they already are; sorting
  // an index array keeps this correct for any input).
  std::vector<size_t> gt_order(gt.size());
  std::iota(gt_order.begin(), gt_order.end(), size_t{0});
  std::stable_sort(gt_order.begin(), gt_order.end(),
                   [&](size_t a, size_t b) { return gt[a].t_ns < gt[b].t_ns; });

  // Best estimated pose claiming each ground-truth pose: (|dt|, est index).
  constexpr size_t kNone = std::numeric_limits<size_t>::max();
  std::vector<size_t> claimant(gt.size(), kNone);
  std::vector<int64_t> claim_dt(gt.size(), 0);

  for (size_t e = 0; e < est.size(); ++e) {
    const int64_t t = est[e].t_ns + options.offset_ns;
    const auto it = std::lower_bound(gt_order.begin(), gt_order.end(), t,
                                     [&](size_t g, int64_t value) { return gt[g].t_ns < value; });
    // Nearest of the neighbours around the insertion point; the earlier one wins ties (evo's
    // argmin takes the first index).
    size_t best = kNone;
    int64_t best_abs = 0;
    if (it != gt_order.begin()) {
      best = *(it - 1);
      best_abs = absDiff(t, gt[best].t_ns);
    }
    if (it != gt_order.end()) {
      const int64_t d = absDiff(t, gt[*it].t_ns);
      if (best == kNone || d < best_abs) {
        best = *it;
        best_abs = d;
      }
    }
    if (best == kNone || best_abs > options.max_dt_ns) {
      continue;
    }
    if (claimant[best] == kNone || best_abs < absDiff(claim_dt[best], 0)) {
      claimant[best] = e;
      claim_dt[best] = t - gt[best].t_ns;
    }
  }

  for (size_t g = 0; g < gt.size(); ++g) {
    if (claimant[g] != kNone) {
      pairs.push_back(MatchedPair{g, claimant[g], claim_dt[g]});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const MatchedPair& a, const MatchedPair& b) { return a.est_index < b.est_index; });
  return pairs;
}

MatchedTrajectories selectMatched(const Trajectory& gt, const Trajectory& est,
                                  const std::vector<MatchedPair>& pairs) {
  MatchedTrajectories m;
  m.pairs = pairs;
  m.gt.reserve(pairs.size());
  m.est.reserve(pairs.size());
  for (const MatchedPair& p : pairs) {
    m.gt.push_back(gt.at(p.gt_index));
    m.est.push_back(est.at(p.est_index));
  }
  return m;
}

}  // namespace omnilivo
