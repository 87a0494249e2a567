#include "validation/metrics/nees_series.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iterator>
#include <map>

#include "estimator/io/csv.h"

namespace omnilivo {
namespace {

constexpr double kNoValue = std::numeric_limits<double>::quiet_NaN();  // NaN

// Index of the covariance row nearest to t_ns within max_dt_ns, -1 when none (rows sorted).
int64_t nearestRow(const PoseCovarianceLog& log, int64_t t_ns, int64_t max_dt_ns) {
  auto it = std::lower_bound(log.begin(), log.end(), t_ns,
                             [](const PoseCovarianceSample& s, int64_t t) { return s.t_ns < t; });
  int64_t best = -1;
  int64_t best_dt = max_dt_ns + 1;
  for (auto c : {it, it == log.begin() ? log.end() : std::prev(it)}) {
    if (c == log.end()) continue;
    const int64_t dt = std::llabs(c->t_ns - t_ns);
    if (dt < best_dt) {
      best_dt = dt;
      best = c - log.begin();
    }
  }
  return best;
}

// Stamps and values of the steps every run has with a finite value.
void commonSteps(const std::vector<std::map<int64_t, double>>& runs, std::vector<double>* t_s,
                 std::vector<std::vector<double>>* matrix) {
  matrix->assign(runs.size(), {});
  if (runs.empty()) return;
  for (const auto& [key, unused] : runs.front()) {
    bool everywhere = true;
    for (const auto& run : runs) {
      auto it = run.find(key);
      everywhere = everywhere && it != run.end() && std::isfinite(it->second);
    }
    if (!everywhere) continue;
    t_s->push_back(static_cast<double>(key) * 1e-3);  // keys are milliseconds
    for (size_t r = 0; r < runs.size(); ++r) (*matrix)[r].push_back(runs[r].at(key));
  }
}

}  // namespace

SimilarityTransform alignYawPositionAtPose(const Eigen::Isometry3d& T_gt_b0,
                                           const Eigen::Isometry3d& T_est_b0) {
  // The Rz(yaw) closest (Frobenius) to R_rel maximises tr(Rz^T R_rel): tan(yaw) = (R10 - R01) /
  // (R00 + R11).
  const Eigen::Matrix3d R_rel = T_gt_b0.linear() * T_est_b0.linear().transpose();
  const double yaw = std::atan2(R_rel(1, 0) - R_rel(0, 1), R_rel(0, 0) + R_rel(1, 1));
  SimilarityTransform S;
  S.R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  S.t = T_gt_b0.translation() - S.R * T_est_b0.translation();
  return S;
}

SimilarityTransform alignPoseAtPose(const Eigen::Isometry3d& T_gt_b0,
                                    const Eigen::Isometry3d& T_est_b0) {
  SimilarityTransform S;
  S.R = T_gt_b0.linear() * T_est_b0.linear().transpose();
  S.t = T_gt_b0.translation() - S.R * T_est_b0.translation();
  return S;
}

const char* describe(NeesAlignment alignment) {
  return alignment == NeesAlignment::kPose ? "6-DoF at the first estimated pose"
                                           : "4-DoF (yaw + position) at the first estimated pose";
}

std::optional<Eigen::Isometry3d> interpolatePose(const Trajectory& traj, int64_t t_ns,
                                                 int64_t max_gap_ns) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t_ns,
                             [](const StampedPose& p, int64_t t) { return p.t_ns < t; });
  if (it == traj.end()) return std::nullopt;
  if (it->t_ns == t_ns) return it->T_w_b;
  if (it == traj.begin()) return std::nullopt;
  const StampedPose& a = *std::prev(it);
  const StampedPose& b = *it;
  if (b.t_ns - a.t_ns > max_gap_ns) return std::nullopt;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  const Eigen::Quaterniond qa(a.T_w_b.linear()), qb(b.T_w_b.linear());
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = qa.slerp(s, qb).toRotationMatrix();
  T.translation() = (1.0 - s) * a.T_w_b.translation() + s * b.T_w_b.translation();
  return T;
}

Result<NeesSeries> computeNeesSeries(const Trajectory& gt, const Trajectory& est,
                                     const PoseCovarianceLog& covariance,
                                     const NeesOptions& options) {
  if (gt.empty()) return Error{"ground truth has no poses"};
  if (est.empty()) return Error{"estimate has no poses"};
  if (covariance.empty()) return Error{"covariance log has no rows"};
  NeesSeries series;
  bool aligned = false;
  Eigen::Matrix3d R_est_gt = Eigen::Matrix3d::Identity();  // ground-truth world -> estimator's
  Eigen::Vector3d t_est_gt = Eigen::Vector3d::Zero();
  size_t with_covariance = 0;
  for (const StampedPose& pose : est) {
    const std::optional<Eigen::Isometry3d> T_gt =
        interpolatePose(gt, pose.t_ns, options.gt_max_gap_ns);
    if (!T_gt) {
      ++series.without_truth;
      continue;
    }
    if (!aligned) {  // the alignment pose: zero yaw/position error by construction, left out
      series.S_gt_est = options.alignment == NeesAlignment::kPose
                            ? alignPoseAtPose(*T_gt, pose.T_w_b)
                            : alignYawPositionAtPose(*T_gt, pose.T_w_b);
      series.aligned_at_t_ns = pose.t_ns;
      R_est_gt = series.S_gt_est.R.transpose();
      t_est_gt = -R_est_gt * series.S_gt_est.t;
      aligned = true;
      continue;
    }
    const int64_t row = nearestRow(covariance, pose.t_ns, options.cov_max_dt_ns);
    if (row < 0) {
      ++series.without_covariance;
      continue;
    }
    ++with_covariance;
    const PoseCovarianceSample& cov = covariance[static_cast<size_t>(row)];
    NavState x;
    x.R_w_b = pose.T_w_b.linear();
    x.p_w = pose.T_w_b.translation();
    const Eigen::Matrix3d R_gt_in_est = R_est_gt * T_gt->linear();
    const Eigen::Vector3d p_gt_in_est = R_est_gt * T_gt->translation() + t_est_gt;
    const Eigen::Matrix<double, 6, 1> e = poseError(x, R_gt_in_est, p_gt_in_est);  // [dθ; dp]
    NeesSample s;
    s.t_ns = pose.t_ns;
    s.orientation = normalizedSquaredError(e.head<3>(), cov.P_rot);
    s.position = normalizedSquaredError(e.tail<3>(), cov.P_pos);
    series.samples.push_back(s);
  }
  if (!aligned) return Error{"no estimated pose lies inside the ground truth's time span"};
  if (with_covariance == 0 && est.size() > 1) {
    return Error{"no covariance row matches an estimated pose (within " +
                 std::to_string(options.cov_max_dt_ns) + " ns)"};
  }
  return series;
}

Status writeNeesCsv(const std::string& path, const std::vector<NeesSample>& samples) {
  auto csv = CsvWriter::open(path, {"t_ns", "t_s", "nees_position", "nees_orientation"});
  if (!csv) return Error{csv.error()};
  for (const NeesSample& s : samples) {
    Status st = csv->writeRow({CsvCell(static_cast<long long>(s.t_ns)),
                               CsvCell(static_cast<double>(s.t_ns) * 1e-9), CsvCell(s.position),
                               CsvCell(s.orientation)});
    if (!st.ok()) return st;
  }
  return csv->close();
}

Result<std::vector<NeesSample>> readNeesCsv(const std::string& path) {
  auto table = readCsv(path);
  if (!table) return Error{table.error()};
  auto t = table->int64s("t_ns");
  if (!t) return Error{t.error()};
  auto pos = table->doubles("nees_position", true);
  if (!pos) return Error{pos.error()};
  auto ori = table->doubles("nees_orientation", true);
  if (!ori) return Error{ori.error()};
  std::vector<NeesSample> out(t->size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = {(*t)[i], (*pos)[i], (*ori)[i]};
  return out;
}

MonteCarloNees aggregateNees(const std::vector<std::vector<NeesSample>>& runs, int64_t step_ns,
                             double confidence) {
  MonteCarloNees mc;
  mc.runs = static_cast<int>(runs.size());
  std::vector<std::map<int64_t, double>> pos(runs.size()), ori(runs.size());
  const double ms_per_step = static_cast<double>(std::max<int64_t>(step_ns, 1)) * 1e-6;
  for (size_t r = 0; r < runs.size(); ++r) {
    for (const NeesSample& s : runs[r]) {
      // The step's key in milliseconds, rounded to the step grid.
      const double step = std::round(static_cast<double>(s.t_ns) / static_cast<double>(step_ns));
      const auto key = static_cast<int64_t>(std::llround(step * ms_per_step));
      pos[r].emplace(key, s.position);
      ori[r].emplace(key, s.orientation);
    }
  }
  std::vector<std::vector<double>> matrix;
  commonSteps(pos, &mc.position_t_s, &matrix);
  mc.position = summarizeNees(matrix, 3, confidence);
  commonSteps(ori, &mc.orientation_t_s, &matrix);
  mc.orientation = summarizeNees(matrix, 3, confidence);
  if (runs.empty()) {
    mc.position.step_band = mc.orientation.step_band = NeesBand{kNoValue, kNoValue};
  }
  return mc;
}

}  // namespace omnilivo
