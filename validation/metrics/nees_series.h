#pragma once
// NEES over time of one run, and its Monte Carlo average over runs (validation/metrics/nees.h has
// the statistics). The estimator's world is its own initial frame: yaw 0 and the first position at
// start-up, roll/pitch levelled by the measured specific force. Where the tilt uncertainty of
// that levelling lives decides the alignment (estimator/core/imu_init.h, TiltGauge):
// - kGravity (default): the world is taken as gravity aligned and the tilt error is in P_rot, so
//   the truth is brought into it by the 4-DoF transform (yaw about z + translation) that makes
//   it coincide with the estimate at the FIRST estimated pose (NeesAlignment::kYawPosition;
//   ov_eval's "posyaw" with one pose; OpenVINS's simulator initialises from the truth).
// - kInitialFrame: the tilt is exact in the estimator's world and the unknown tilt against true
//   gravity is carried by g_w, so the alignment is the 6-DoF one at the first pose (kPose).
// Why not a fit over the whole run: a least-squares SE3/4-DoF fit absorbs drift and the
// estimator's own yaw and position uncertainty, which its covariance (growing from ~0 at the
// first pose) accounts for.
// Errors follow estimator/core/state.h and nees.h: dθ = Log(R_est^T R_gt) (body frame),
// dp = p_gt - p_est (estimator world, where P_pos lives). The alignment pose itself is left out
// (its errors are zero by construction).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "estimator/core/status.h"
#include "estimator/types/trajectory.h"
#include "validation/metrics/alignment.h"
#include "validation/metrics/covariance_csv.h"
#include "validation/metrics/nees.h"

namespace omnilivo {

/// The 4-DoF S_gt_est (p_gt = R p_est + t, R = Rz(yaw)) with S * T_est_b0 = T_gt_b0 in yaw and
/// position: yaw is the z-rotation closest to R_gt_b0 R_est_b0^T.
SimilarityTransform alignYawPositionAtPose(const Eigen::Isometry3d& T_gt_b0,
                                           const Eigen::Isometry3d& T_est_b0);

/// The 6-DoF S_gt_est with S * T_est_b0 = T_gt_b0 exactly.
SimilarityTransform alignPoseAtPose(const Eigen::Isometry3d& T_gt_b0,
                                    const Eigen::Isometry3d& T_est_b0);

enum class NeesAlignment { kPose, kYawPosition };
const char* describe(NeesAlignment alignment);  // for the reports

/// The pose of `traj` at t_ns: linear in position, slerp in rotation between the neighbours,
/// when they are at most max_gap_ns apart (or a sample lies exactly at t_ns); nullopt outside.
std::optional<Eigen::Isometry3d> interpolatePose(const Trajectory& traj, int64_t t_ns,
                                                 int64_t max_gap_ns);

struct NeesSample {
  int64_t t_ns = 0;
  double position = 0.0;     // dp^T P_pos^-1 dp (3 dof), NaN if P_pos is not positive definite
  double orientation = 0.0;  // dθ^T P_rot^-1 dθ (3 dof)
};

struct NeesSeries {
  SimilarityTransform S_gt_est;  // the alignment (at the first estimated pose with truth)
  int64_t aligned_at_t_ns = 0;
  std::vector<NeesSample> samples;
  size_t without_covariance = 0;  // estimated poses with no covariance row at their stamp
  size_t without_truth = 0;       // estimated poses outside the ground truth
};

struct NeesOptions {
  int64_t gt_max_gap_ns = 50'000'000;  // ground-truth neighbours used for interpolation
  int64_t cov_max_dt_ns = 1'000'000;   // covariance row matched to a pose within this
  // kYawPosition for the default TiltGauge::kGravity; kPose for TiltGauge::kInitialFrame.
  NeesAlignment alignment = NeesAlignment::kYawPosition;
};

/// NEES of every estimated pose after the alignment pose. Errors: empty inputs, no estimated
/// pose inside the ground truth, no covariance row matching any pose.
Result<NeesSeries> computeNeesSeries(const Trajectory& gt, const Trajectory& est,
                                     const PoseCovarianceLog& covariance,
                                     const NeesOptions& options = {});

/// nees.csv: t_ns, t_s, nees_position, nees_orientation.
Status writeNeesCsv(const std::string& path, const std::vector<NeesSample>& samples);
Result<std::vector<NeesSample>> readNeesCsv(const std::string& path);

/// Monte Carlo ANEES of N runs at the time steps they share (stamps matched to step_ns bins):
/// at each step the average over runs, chi2(3N)/N for a consistent filter (nees.h).
struct MonteCarloNees {
  int runs = 0;
  std::vector<double> position_t_s, orientation_t_s;  // stamps (s) of the steps used
  NeesSummary position, orientation;                  // 3 dof each
};

MonteCarloNees aggregateNees(const std::vector<std::vector<NeesSample>>& runs,
                             int64_t step_ns = 1'000'000, double confidence = 0.95);

}  // namespace omnilivo
