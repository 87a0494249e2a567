#include "estimator/pipeline/estimator_stats.h"

#include <cstdio>

namespace omnilivo {

const char* toString(FrameOutcome outcome) {
  switch (outcome) {
    case FrameOutcome::kUpdated:
      return "updated";
    case FrameOutcome::kMapInitialized:
      return "map_initialized";
    case FrameOutcome::kWaitingImuInit:
      return "waiting_imu_init";
    case FrameOutcome::kImuInitFailed:
      return "imu_init_failed";
    case FrameOutcome::kOlderThanState:
      return "older_than_state";
    case FrameOutcome::kEmptyScan:
      return "empty_scan";
    case FrameOutcome::kNoValidPoints:
      return "no_valid_points";
    case FrameOutcome::kImuGap:
      return "imu_gap";
    case FrameOutcome::kPropagationFailed:
      return "propagation_failed";
    case FrameOutcome::kTooFewResiduals:
      return "too_few_residuals";
    case FrameOutcome::kUpdateFailed:
      return "update_failed";
    case FrameOutcome::kVisionOnly:
      return "vision_only";
  }
  return "?";
}

void countImuIntervals(const std::vector<ImuSample>& imu, int64_t t_prev_ns, int64_t t_sync_ns,
                       double rate_hz, EstimatorReport* report) {
  if (!(rate_hz > 0.0)) return;
  const double period_ns = 1e9 / rate_hz;
  for (size_t i = 1; i < imu.size(); ++i) {
    if (imu[i].t_ns <= t_prev_ns || imu[i].t_ns > t_sync_ns) continue;
    const double dt_ns = static_cast<double>(imu[i].t_ns - imu[i - 1].t_ns);
    if (dt_ns > 1.5 * period_ns) ++report->imu_intervals_long;
    if (dt_ns < 0.5 * period_ns) ++report->imu_intervals_short;
  }
}

std::string formatReport(const EstimatorReport& report) {
  std::string out;
  auto line = [&out](const char* label, int64_t value) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "  %-28s %lld\n", label, static_cast<long long>(value));
    out += buf;
  };
  line("packets", report.packets);
  line("poses", report.poses());
  for (int i = 0; i < kNumFrameOutcomes; ++i) {
    const auto o = static_cast<FrameOutcome>(i);
    const bool always = o == FrameOutcome::kUpdated || o == FrameOutcome::kMapInitialized;
    if (report.outcomes[i] != 0 || always) line(toString(o), report.outcomes[i]);
  }
  if (report.updates_not_converged) line("updates not converged", report.updates_not_converged);
  if (report.imu_samples_non_finite) line("imu samples non-finite", report.imu_samples_non_finite);
  if (report.imu_samples_unordered) line("imu samples unordered", report.imu_samples_unordered);
  if (report.undistort_points_clamped) {
    line("points beyond undistortion", report.undistort_points_clamped);
  }
  if (report.map_points_skipped) line("map points refused", report.map_points_skipped);
  if (report.images_rejected) line("images rejected (vision)", report.images_rejected);
  if (report.imu_intervals_long) line("imu intervals > 1.5 periods", report.imu_intervals_long);
  if (report.imu_intervals_short) line("imu intervals < 0.5 period", report.imu_intervals_short);
  if (!report.imu_init_message.empty()) out += "  imu init: " + report.imu_init_message + "\n";
  return out;
}

}  // namespace omnilivo
