#include "estimator/core/imu_propagation.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "estimator/core/esikf_covariance.h"
#include "estimator/core/so3.h"

namespace omnilivo {

namespace {

/// The step's linearisation over the IMU blocks (the first layout.imuDim() error dimensions).
struct StepJacobians {
  Eigen::MatrixXd F;    // imuDim x imuDim
  Eigen::MatrixXd G_g;  // imuDim x 3: d x' / d gyro reading
  Eigen::MatrixXd G_a;  // imuDim x 3: d x' / d accel reading
};

StepJacobians stepJacobians(const NavState& x, const Eigen::Vector3d& gyro_b,
                            const Eigen::Vector3d& accel_b, double dt, const StateLayout& layout) {
  const int n = layout.imuDim();
  const int th = layout.rot().offset, p = layout.pos().offset, v = layout.vel().offset;
  const int bg = layout.bg().offset, ba = layout.ba().offset, g = layout.grav().offset;
  const Eigen::Vector3d w = (gyro_b - x.bg) * dt;
  const Eigen::Vector3d a = accel_b - x.ba;
  const Eigen::Matrix3d Exp_w = so3::exp(w);
  const Eigen::Matrix3d M = so3::exp(0.5 * w);
  const Eigen::Matrix3d RM = x.R_w_b * M;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  // d(R M a): right perturbation of R, and the bias through M = Exp((gyro - b_g) dt / 2).
  const Eigen::Matrix3d dacc_dtheta = -x.R_w_b * so3::hat(M * a);
  const Eigen::Matrix3d dacc_dbg = RM * so3::hat(a) * so3::rightJacobian(0.5 * w) * (0.5 * dt);
  const Eigen::Matrix3d dacc_dba = -RM;
  const double half_dt2 = 0.5 * dt * dt;

  StepJacobians J;
  J.F = Eigen::MatrixXd::Identity(n, n);
  J.F.block<3, 3>(th, th) = Exp_w.transpose();
  J.F.block<3, 3>(th, bg) = -so3::rightJacobian(w) * dt;
  J.F.block<3, 3>(p, th) = half_dt2 * dacc_dtheta;
  J.F.block<3, 3>(p, v) = dt * I;
  J.F.block<3, 3>(p, bg) = half_dt2 * dacc_dbg;
  J.F.block<3, 3>(p, ba) = half_dt2 * dacc_dba;
  J.F.block<3, 3>(p, g) = half_dt2 * I;
  J.F.block<3, 3>(v, th) = dt * dacc_dtheta;
  J.F.block<3, 3>(v, bg) = dt * dacc_dbg;
  J.F.block<3, 3>(v, ba) = dt * dacc_dba;
  J.F.block<3, 3>(v, g) = dt * I;
  // The reading enters as (reading - bias): its Jacobian is minus the bias column, without
  // the bias's own identity row.
  J.G_g = -J.F.middleCols<3>(bg);
  J.G_g.middleRows<3>(bg).setZero();
  J.G_a = -J.F.middleCols<3>(ba);
  J.G_a.middleRows<3>(ba).setZero();
  return J;
}

/// Q over the IMU blocks and the tau diagonal, from the step's noise Jacobians.
void addProcessNoise(const StepJacobians& J, double dt, const NavState& x,
                     const StateLayout& layout, const ImuNoise& noise, Eigen::MatrixXd& P) {
  if (!(dt > 0.0)) return;
  const int n = layout.imuDim();
  const double var_g = noise.gyroscope_noise_density * noise.gyroscope_noise_density / dt;
  const double var_a = noise.accelerometer_noise_density * noise.accelerometer_noise_density / dt;
  P.topLeftCorner(n, n).noalias() += var_g * J.G_g * J.G_g.transpose();
  P.topLeftCorner(n, n).noalias() += var_a * J.G_a * J.G_a.transpose();
  const double rw_g = noise.gyroscope_random_walk * noise.gyroscope_random_walk * dt;
  const double rw_a = noise.accelerometer_random_walk * noise.accelerometer_random_walk * dt;
  const double rw_tau = noise.tau_random_walk * noise.tau_random_walk * dt;
  for (int i = 0; i < 3; ++i) {
    P(layout.bg().offset + i, layout.bg().offset + i) += rw_g;
    P(layout.ba().offset + i, layout.ba().offset + i) += rw_a;
  }
  for (int c = 0; c < layout.numCameras(); ++c) {
    const int k = layout.tau(c).offset;
    // Relative: tau performs a random walk in log tau (exposure and illumination change by
    // factors), Var(d tau) = (rw tau)^2 dt to first order.
    const double tau = c < static_cast<int>(x.tau.size()) ? x.tau[static_cast<size_t>(c)] : 1.0;
    P(k, k) += noise.tau_random_walk_relative ? rw_tau * tau * tau : rw_tau;
  }
}

}  // namespace

NavState propagateNominal(const NavState& x, const Eigen::Vector3d& gyro_b,
                          const Eigen::Vector3d& accel_b, double dt) {
  const Eigen::Vector3d w = (gyro_b - x.bg) * dt;
  const Eigen::Vector3d acc_w = x.R_w_b * (so3::exp(0.5 * w) * (accel_b - x.ba)) + x.g_w;
  NavState y = x;
  y.R_w_b = x.R_w_b * so3::exp(w);
  y.p_w = x.p_w + x.v_w * dt + 0.5 * dt * dt * acc_w;
  y.v_w = x.v_w + acc_w * dt;
  return y;
}

Eigen::MatrixXd transitionMatrix(const NavState& x, const Eigen::Vector3d& gyro_b,
                                 const Eigen::Vector3d& accel_b, double dt,
                                 const StateLayout& layout) {
  Eigen::MatrixXd F = Eigen::MatrixXd::Identity(layout.dim(), layout.dim());
  const int n = layout.imuDim();
  F.topLeftCorner(n, n) = stepJacobians(x, gyro_b, accel_b, dt, layout).F;
  return F;
}

Eigen::MatrixXd processNoise(const NavState& x, const Eigen::Vector3d& gyro_b,
                             const Eigen::Vector3d& accel_b, double dt, const StateLayout& layout,
                             const ImuNoise& noise) {
  Eigen::MatrixXd Q = Eigen::MatrixXd::Zero(layout.dim(), layout.dim());
  addProcessNoise(stepJacobians(x, gyro_b, accel_b, dt, layout), dt, x, layout, noise, Q);
  return Q;
}

void propagateStep(NavState& x, Eigen::MatrixXd& P, const Eigen::Vector3d& gyro_b,
                   const Eigen::Vector3d& accel_b, int64_t dt_ns, const StateLayout& layout,
                   const ImuNoise& noise, Eigen::MatrixXd* cross) {
  if (dt_ns <= 0) return;
  const double dt = 1e-9 * static_cast<double>(dt_ns);
  const StepJacobians J = stepJacobians(x, gyro_b, accel_b, dt, layout);
  // F = [F_imu 0; 0 I]: only the IMU rows and columns change.
  const int n = layout.imuDim();
  const int m = layout.dim() - n;
  const Eigen::MatrixXd P_ii = J.F * P.topLeftCorner(n, n) * J.F.transpose();
  P.topLeftCorner(n, n) = P_ii;
  if (m > 0) {
    const Eigen::MatrixXd P_it = J.F * P.topRightCorner(n, m);
    P.topRightCorner(n, m) = P_it;
    P.bottomLeftCorner(m, n) = P_it.transpose();
  }
  addProcessNoise(J, dt, x, layout, noise, P);
  symmetrize(P);
  if (cross != nullptr && cross->cols() > 0) {
    const Eigen::MatrixXd cross_i = J.F * cross->topRows(n);
    cross->topRows(n) = cross_i;
  }
  const int64_t t = x.t_ns;
  x = propagateNominal(x, gyro_b, accel_b, dt);
  x.t_ns = t + dt_ns;
}

namespace {

void recordPose(const NavState& x, const Eigen::Vector3d& gyro_b, const Eigen::Vector3d& accel_b,
                ImuTrajectory* trajectory) {
  if (trajectory == nullptr) return;
  ImuPose pose;
  pose.t_ns = x.t_ns;
  pose.R_w_b = x.R_w_b;
  pose.p_w = x.p_w;
  pose.v_w = x.v_w;
  pose.omega_b = gyro_b - x.bg;
  pose.acc_b = accel_b - x.ba;
  pose.g_w = x.g_w;
  trajectory->poses.push_back(pose);
}

bool finiteSample(const ImuData& s) { return s.gyro_b.allFinite() && s.accel_b.allFinite(); }

}  // namespace

PropagationReport propagateTo(NavState& x, Eigen::MatrixXd& P, const std::vector<ImuData>& imu,
                              int64_t t_target_ns, const StateLayout& layout,
                              const PropagationConfig& config, ImuTrajectory* trajectory,
                              Eigen::MatrixXd* cross) {
  PropagationReport report;
  if (P.rows() != layout.dim() || P.cols() != layout.dim() ||
      static_cast<int>(x.tau.size()) != layout.numCameras() ||
      (cross != nullptr && cross->rows() != layout.dim() && cross->cols() > 0)) {
    report.message = "imu propagation: state or covariance size does not match the layout";
    return report;
  }
  if (t_target_ns < x.t_ns) {
    std::ostringstream os;
    os << "imu propagation: target time " << t_target_ns << " ns is before the state time "
       << x.t_ns << " ns";
    report.message = os.str();
    return report;
  }
  std::vector<ImuData> samples;
  samples.reserve(imu.size());
  for (const ImuData& s : imu) {
    if (!finiteSample(s)) {
      ++report.samples_non_finite;
    } else if (!samples.empty() && s.t_ns <= samples.back().t_ns) {
      ++report.samples_unordered;
    } else {
      samples.push_back(s);
    }
  }
  if (samples.empty()) {
    report.message = "imu propagation: no usable IMU sample";
    return report;
  }
  if (trajectory != nullptr) trajectory->poses.clear();

  // k: index of the last sample with t <= t (-1 before the first sample).
  const int n = static_cast<int>(samples.size());
  int k =
      static_cast<int>(std::upper_bound(samples.begin(), samples.end(), x.t_ns,
                                        [](int64_t t, const ImuData& s) { return t < s.t_ns; }) -
                       samples.begin()) -
      1;
  std::vector<bool> used(n, false);
  Eigen::Vector3d gyro = samples[std::max(k, 0)].gyro_b;
  Eigen::Vector3d accel = samples[std::max(k, 0)].accel_b;
  const int64_t max_step = std::max<int64_t>(1, config.max_step_ns);
  while (x.t_ns < t_target_ns) {
    const int64_t t_next = k + 1 < n ? std::min(samples[k + 1].t_ns, t_target_ns) : t_target_ns;
    if (k < 0) {
      gyro = samples[0].gyro_b;
      accel = samples[0].accel_b;
      used[0] = true;
      report.extrapolated_start_ns += t_next - x.t_ns;
    } else if (k + 1 >= n) {
      gyro = samples[k].gyro_b;
      accel = samples[k].accel_b;
      used[k] = true;
      report.extrapolated_end_ns += t_next - x.t_ns;
    } else {
      gyro = 0.5 * (samples[k].gyro_b + samples[k + 1].gyro_b);
      accel = 0.5 * (samples[k].accel_b + samples[k + 1].accel_b);
      used[k] = used[k + 1] = true;
      const int64_t interval = samples[k + 1].t_ns - samples[k].t_ns;
      report.max_interval_ns = std::max(report.max_interval_ns, interval);
      if (interval > config.gap_threshold_ns && samples[k].t_ns >= x.t_ns) ++report.gaps;
    }
    // Equal sub-steps of at most max_step. A span of more than kMaxSubsteps steps is a hole the
    // caller treats as a gap (the state is only carried across it): it gets kMaxSubsteps equal
    // steps, so a time jump in the data (seconds to years) costs bounded time.
    constexpr int64_t kMaxSubsteps = 1000;
    const int64_t span = t_next - x.t_ns;
    const int64_t pieces = std::min(span / max_step + (span % max_step != 0), kMaxSubsteps);
    const int64_t t_begin = x.t_ns;
    for (int64_t i = 1; i <= pieces; ++i) {
      // span * i / pieces without overflowing int64.
      const int64_t t_end = t_begin + span / pieces * i + span % pieces * i / pieces;
      const int64_t dt_ns = t_end - x.t_ns;
      recordPose(x, gyro, accel, trajectory);
      propagateStep(x, P, gyro, accel, dt_ns, layout, config.noise, cross);
      ++report.steps;
    }
    if (k + 1 < n && samples[k + 1].t_ns == t_next) ++k;
  }
  x.R_w_b = so3::normalize(x.R_w_b);
  // The end pose with the input held after it (the interval that t_target split).
  if (k < 0) {
    gyro = samples[0].gyro_b;
    accel = samples[0].accel_b;
  } else if (k + 1 < n) {
    gyro = 0.5 * (samples[k].gyro_b + samples[k + 1].gyro_b);
    accel = 0.5 * (samples[k].accel_b + samples[k + 1].accel_b);
  } else {
    gyro = samples[k].gyro_b;
    accel = samples[k].accel_b;
  }
  recordPose(x, gyro, accel, trajectory);
  report.samples_used = static_cast<int>(std::count(used.begin(), used.end(), true));
  report.ok = true;
  return report;
}

}  // namespace omnilivo
