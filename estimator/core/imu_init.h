#pragma once
// IMU initialisation from a static interval: the mean specific force gives the gravity direction
// and magnitude, the mean rate the gyro bias. R_w_b is chosen so that the mean specific force
// maps to +z (the world z axis points up, g_w = (0, 0, -|f|)) with yaw = 0 (ZYX Euler); the
// accelerometer bias is unobservable when static, so it starts at 0 with a prior. A window is
// static when the std of |accel| and of |gyro| and the mean |gyro| are below thresholds and
// |mean accel| is near the nominal gravity (which also catches accelerations reported in g).
// A start that is not static gets a message naming the figures, the thresholds and the options,
// then the configured fallback: fail, assume level (R = I, nominal gravity, zero biases), or
// slide the window until a static one is found (up to a timeout, then fail or assume level).

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/imu_data.h"
#include "estimator/core/state.h"
#include "estimator/core/status.h"

namespace omnilivo {

enum class ImuInitFallback {
  kFail,           // report the message and stop
  kAssumeLevel,    // R_w_b = I, g_w = (0, 0, -nominal_gravity), b_g = b_a = 0
  kWaitForStatic,  // slide the window until one is static, up to wait_timeout_s
};

/// Which frame the estimator's world is, i.e. where the static window's tilt uncertainty goes.
/// The accelerometer at rest measures a_m = -R_w_b^T g_w + b_a, so the window fixes g_w - R b_a
/// but not the tilt of the world against true gravity (b_a is not observable while static).
enum class TiltGauge {
  // The world is the initial body frame levelled by the measured specific force: R_w_b's tilt is
  // exact there (std yaw_std_rad, a gauge like yaw) and the unknown tilt lives in g_w, which is
  // correlated with b_a: g_w = -R_w_b (a_mean - b_a), so dg = R_w_b db_a (FAST-LIO's choice of
  // world, with g_w in the state). The LiDAR map is built in this frame, so registering against
  // it does not pretend to measure the tilt against true gravity. g_w starts at the nominal
  // |g| and b_a at the rest of the measured force (OpenVINS's static initialiser).
  kInitialFrame,
  // The world is gravity aligned (g_w ~ (0, 0, -|g|)); the tilt of R_w_b has std
  // roll_pitch_std_rad, uncorrelated with b_a. The map built in the first frame then anchors the
  // tilt, and the covariance shrinks below the true error (the orientation is overconfident).
  kGravity,
};

/// The initial covariance (standard deviations) around the initialised state.
struct ImuInitPrior {
  // kGravity when not configured; the presets (estimator/config/*.yaml) choose kInitialFrame
  // with map.map_error_epochs (tracked map error, lidar/update/map_epochs.h). kInitialFrame is
  // far more consistent than kGravity (handheld Monte Carlo, LIO), but with the plain map-error
  // hold-out a long corridor run (LioLongRun) drifts: the hold-out keeps the velocity's full
  // correlation with the pose, and the lagging velocity is believed. The whole-state map error
  // (lidar/update/map_error_update.h) or the tracked epochs keep that run on track.
  TiltGauge tilt_gauge = TiltGauge::kGravity;  // the level fallback always uses kGravity
  double roll_pitch_std_rad = 0.01;            // about the world x/y axes (kGravity)
  double yaw_std_rad = 1e-3;                   // yaw is a gauge (fixed to 0)
  double pos_std_m = 1e-3;                     // position is a gauge (starts at 0)
  double vel_std_m_s = 0.05;
  double gyro_bias_std = 0.01;               // rad/s
  double accel_bias_std = 0.1;               // m/s^2 (unobservable while static)
  double gravity_std = 0.01;                 // m/s^2 per axis
  double tau_std = 0.1;                      // per camera inverse exposure
  double fallback_roll_pitch_std_rad = 0.2;  // used instead when the level fallback was taken
};

struct ImuInitConfig {
  double window_s = 1.0;             // length of the static window
  int min_samples = 50;              // and at least this many samples in it
  double max_accel_norm_std = 0.15;  // m/s^2
  double max_gyro_norm_std = 0.03;   // rad/s
  double max_gyro_mean = 0.05;       // rad/s: a larger mean rate is rotation, not bias
  // A single sample farther than this factor times max_*_norm_std from the window's mean
  // (|accel_i - mean|, |gyro_i - mean|) rejects the window.
  double max_deviation_factor = 4.0;
  double nominal_gravity = 9.81;       // m/s^2
  double max_gravity_deviation = 0.5;  // | |mean accel| - nominal | above this is rejected
  ImuInitFallback fallback = ImuInitFallback::kWaitForStatic;
  double wait_timeout_s = 10.0;             // kWaitForStatic: give up after this much data
  bool assume_level_after_timeout = false;  // kWaitForStatic: then assume level instead of fail
  ImuInitPrior prior;
};

/// Statistics of a window of samples.
struct ImuStillness {
  int samples = 0;
  double duration_s = 0.0;
  Eigen::Vector3d accel_mean = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_mean = Eigen::Vector3d::Zero();
  double accel_norm_mean = 0.0, accel_norm_std = 0.0;
  double gyro_norm_mean = 0.0, gyro_norm_std = 0.0;
  double accel_max_deviation = 0.0;  // max_i |accel_i - accel_mean|
  double gyro_max_deviation = 0.0;   // max_i |gyro_i - gyro_mean|
};

struct ImuInitResult {
  int64_t t_ns = 0;  // the last sample of the window: the time of the initial state
  Eigen::Matrix3d R_w_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d g_w{0.0, 0.0, -9.81};
  Eigen::Vector3d bg = Eigen::Vector3d::Zero();
  Eigen::Vector3d ba = Eigen::Vector3d::Zero();
  ImuStillness stillness;      // of the window used (or the last one rejected, for a fallback)
  bool used_fallback = false;  // assume-level was taken
  std::string note;            // what was done, for the log

  /// The initial NavState (p = v = 0) with `num_cameras` inverse exposures set to tau0.
  NavState toState(int num_cameras, double tau0 = 1.0) const;
  /// The initial covariance from the prior (rotation stds about world axes, mapped to the body
  /// frame of the right perturbation: P_rot = R^T diag(rp^2, rp^2, yaw^2) R). kInitialFrame:
  /// rp = yaw_std_rad; with S_w = accel_bias_std^2 (I - z z^T) + gravity_std^2 z z^T (the
  /// world-frame bias: horizontal free, vertical fixed by the nominal |g|), P_ba = R^T S_w R,
  /// P_gg = S_w + gravity_std^2 I, P_g,ba = S_w R (dg = R db_a).
  Eigen::MatrixXd covariance(const StateLayout& layout, const ImuInitPrior& prior) const;
};

ImuStillness computeStillness(const std::vector<ImuData>& window);

/// Why `s` is not a static start under `config` ("" when it is).
std::string checkStillness(const ImuStillness& s, const ImuInitConfig& config);

/// R_w_b with yaw = 0 that maps the specific force f_b to +z: R_w_b f_b / |f_b| = e_z.
Eigen::Matrix3d levelRotationFromSpecificForce(const Eigen::Vector3d& f_b);

/// Initialisation from one window assumed to be the static start; an error with the stillness
/// message when it is not static (no fallback here).
Result<ImuInitResult> initializeFromStaticWindow(const std::vector<ImuData>& window,
                                                 const ImuInitConfig& config);

/// The assume-level fallback at time t_ns.
ImuInitResult assumeLevel(int64_t t_ns, const ImuInitConfig& config, const ImuStillness& seen,
                          const std::string& why);

/// Streaming initialisation with the configured fallback: push samples until state() is not
/// kCollecting. Non-finite samples and stamps not after the previous one are skipped (counted).
class ImuInitializer {
 public:
  enum class State { kCollecting, kInitialized, kFailed };

  explicit ImuInitializer(const ImuInitConfig& config = {});

  State push(const ImuData& sample);
  template <typename Sample, typename = std::enable_if_t<!std::is_same_v<Sample, ImuData>>>
  State push(const Sample& s) {
    return push(ImuData{s.t_ns, s.gyro_b, s.accel_b});
  }

  State state() const { return state_; }
  /// Set once state() == kInitialized.
  const std::optional<ImuInitResult>& result() const { return result_; }
  /// Failure reason, or why the last window was rejected while waiting ("" otherwise).
  const std::string& message() const { return message_; }
  int skippedSamples() const { return skipped_; }
  int rejectedWindows() const { return rejected_windows_; }

 private:
  void evaluateWindow();

  ImuInitConfig config_;
  State state_ = State::kCollecting;
  std::deque<ImuData> window_;
  std::optional<int64_t> first_t_ns_;
  std::optional<ImuInitResult> result_;
  std::string message_;
  int skipped_ = 0;
  int rejected_windows_ = 0;
};

}  // namespace omnilivo
