#include "tests/drawn/drawn_metrics.h"

#include <cmath>

#include "validation/metrics/ate.h"

namespace omnilivo::drawn {

PoseCovarianceLog covarianceLog(const DrawnRun& run) {
  const StateLayout layout(run.numCameras());
  PoseCovarianceLog log;
  for (const DrawnFrame& f : run.frames) {
    if (!f.has_pose || f.covariance.rows() != layout.dim()) continue;
    PoseCovarianceSample s;
    s.t_ns = f.stats.t_ns;
    s.P_pos = f.covariance.block<3, 3>(layout.pos().offset, layout.pos().offset);
    s.P_rot = f.covariance.block<3, 3>(layout.rot().offset, layout.rot().offset);
    log.push_back(s);
  }
  return log;
}

Result<NeesSeries> runNees(const DrawnRun& run) {
  NeesOptions options;
  options.alignment = run.config.imu_init.prior.tilt_gauge == TiltGauge::kInitialFrame
                          ? NeesAlignment::kPose
                          : NeesAlignment::kYawPosition;
  return computeNeesSeries(run.truthAtEstimates(), run.estimate(), covarianceLog(run), options);
}

NeesMeans meanNees(const NeesSeries& series) {
  NeesMeans m;
  for (const NeesSample& s : series.samples) {
    if (!std::isfinite(s.position) || !std::isfinite(s.orientation)) continue;
    ++m.samples;
    m.position += s.position;
    m.orientation += s.orientation;
  }
  if (m.samples > 0) {
    m.position /= m.samples;
    m.orientation /= m.samples;
  }
  return m;
}

AteResult firstPoseAte(const DrawnRun& run) {
  const Trajectory truth = run.truthAtEstimates();
  Trajectory est = run.estimate();
  if (truth.empty()) return AteResult{};
  const SimilarityTransform S = alignPoseAtPose(truth.front().T_w_b, est.front().T_w_b);
  for (StampedPose& p : est) p.T_w_b = S.applyToPose(p.T_w_b);
  return computeAte(truth, est);
}

Result<EvaluationResult> se3Ate(const DrawnRun& run) {
  return evaluate(run.truthAtEstimates(), run.estimate());
}

DrawnMotion motionOf(const DrawnRun& run) {
  DrawnMotion m;
  const Trajectory truth = run.truthAtEstimates();
  for (size_t k = 1; k < truth.size(); ++k) {
    const Eigen::Isometry3d& a = truth[k - 1].T_w_b;
    const Eigen::Isometry3d& b = truth[k].T_w_b;
    m.path_m += (b.translation() - a.translation()).norm();
    m.rotation_deg += rotationAngleDeg(a.linear().transpose() * b.linear());
  }
  if (truth.size() > 1)
    m.duration_s = 1e-9 * static_cast<double>(truth.back().t_ns - truth[0].t_ns);
  return m;
}

std::vector<ExposureFrame> exposureFrames(const DrawnRun& run) {
  std::vector<ExposureFrame> out;
  for (const DrawnFrame& f : run.frames) {
    if (f.stats.vision.tau_per_cam.empty()) continue;
    out.push_back(ExposureFrame{f.stats.t_ns, f.stats.vision.tau_per_cam,
                                f.stats.vision.tau_ratio_log_std_per_cam});
  }
  return out;
}

std::vector<ExposureTruthSample> exposureTruth(const DrawnRun& run) {
  std::vector<ExposureTruthSample> out;
  for (const CameraTruth& c : run.camera_truth) {
    out.push_back(ExposureTruthSample{c.cam_id, c.t_ns, c.exposure_ratio});
  }
  return out;
}

}  // namespace omnilivo::drawn
