#include "estimator/pipeline/estimator.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <utility>

#include "estimator/core/imu_propagation.h"
#include "estimator/core/imu_undistort.h"
#include "estimator/core/wall_clock.h"
#include "estimator/lidar/map/point_covariance.h"
#include "estimator/lidar/update/lidar_update.h"
#include "estimator/lidar/update/map_error.h"
#include "estimator/lidar/update/map_error_update.h"
#include "estimator/lidar/update/scan_preprocess.h"

namespace omnilivo {
namespace {

// Σ_m may take at most this share of the LiDAR posterior's pose block before the VIO update
// (that posterior holds Σ_m plus the positive map-relative part, so this only guards rounding).
constexpr double kVioMapErrorMaxFraction = 0.99;

using Clock = WallClock;

std::string msText(int64_t ns) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f ms", static_cast<double>(ns) * 1e-6);
  return buf;
}

std::string secondsText(int64_t ns) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.6f s", static_cast<double>(ns) * 1e-9);
  return buf;
}

// Whether the VIO update's ESIKF changed the state (esikf.h: only the skips leave it).
bool visionUpdated(EsikfOutcome outcome) {
  return outcome != EsikfOutcome::kSkippedNoRows && outcome != EsikfOutcome::kSkippedInvalid;
}

}  // namespace

Estimator::Estimator(const EstimatorConfig& config, const RigCalib& rig)
    : config_(config),
      rig_(rig),
      layout_(static_cast<int>(rig.cameras.size())),
      T_b_l_(rig.lidar.T_b_l),
      imu_init_(config.imu_init),
      map_(config.map) {
  // The IMU noise is a property of the sensor: the rig's Kalibr densities.
  ImuNoise& noise = config_.propagation.noise;
  noise.gyroscope_noise_density = rig.imu.gyroscope_noise_density;
  noise.accelerometer_noise_density = rig.imu.accelerometer_noise_density;
  noise.gyroscope_random_walk = rig.imu.gyroscope_random_walk;
  noise.accelerometer_random_walk = rig.imu.accelerometer_random_walk;
  min_range_m_ = std::max(rig.lidar.min_range_m, config.preprocess.min_range_m);
  max_range_m_ = std::min(rig.lidar.max_range_m, config.preprocess.max_range_m);
  if (map_.configError()) config_warning_ = "map: " + *map_.configError() + " (defaults used)";
  if (const auto e = validate(config.lidar.noise)) {
    config_warning_ += (config_warning_.empty() ? "" : "; ") + ("lidar.noise: " + *e);
  }
  // vision.enabled runs the rig's cameras: a rig without cameras runs LIO only.
  if (config.vision.enabled && !rig.cameras.empty()) {
    vio_ = std::make_unique<VioModule>(config.vision, rig);
    if (!vio_->configWarning().empty()) {
      config_warning_ += (config_warning_.empty() ? "" : "; ") + vio_->configWarning();
    }
  }
  x_.tau.assign(static_cast<size_t>(layout_.numCameras()), 1.0);
  P_ = Eigen::MatrixXd::Identity(layout_.dim(), layout_.dim());
}

MemoryStats Estimator::memoryBreakdown() const {
  MemoryStats m;
  m.voxel_map_bytes = static_cast<int64_t>(map_.approxMemoryBytes());
  if (vio_) {
    m.visual_observations = vio_->visualMap().numObservations();
    m.visual_map_bytes = static_cast<int64_t>(vio_->visualMap().approxMemoryBytes());
    m.colored_map_bytes = static_cast<int64_t>(vio_->coloredMap()->approxMemoryBytes());
    m.image_pool_bytes = static_cast<int64_t>(vio_->imagePoolBytes());
  }
  return m;
}

FrameResult Estimator::processPacket(const MeasurementPacket& packet) {
  const Clock::time_point t_start = Clock::now();
  FrameResult frame;
  FrameStats& stats = frame.stats;
  stats.frame = next_frame_++;
  stats.t_ns = packet.t_sync_ns;
  stats.imu_samples = static_cast<int>(packet.imu.size());
  stats.points_in = static_cast<int>(packet.points.size());
  ++report_.packets;

  // Raw accelerometer units (e.g. Livox's g) to m/s^2, as the rig says.
  std::vector<ImuSample> scaled_imu;
  const std::vector<ImuSample>* imu = &packet.imu;
  if (rig_.imu.accel_scale != 1.0) {
    scaled_imu = packet.imu;
    for (ImuSample& s : scaled_imu) s.accel_b *= rig_.imu.accel_scale;
    imu = &scaled_imu;
  }

  runPipeline(packet, *imu, frame);
  report_.images_rejected += stats.vision.images_rejected;
  countImuIntervals(packet.imu, packet.t_prev_sync_ns, packet.t_sync_ns, rig_.imu.rate_hz,
                    &report_);

  if (frame.hasPose()) {
    frame.state = x_;
    frame.covariance = P_;
  }
  if (vio_) frame.colored_map = vio_->coloredMap();
  stats.map_voxels = static_cast<int64_t>(map_.numVoxels());
  ++report_.outcomes[static_cast<int>(stats.outcome)];
  stats.timings.total_ms = msSince(t_start);
  return frame;
}

void Estimator::runPipeline(const MeasurementPacket& packet, const std::vector<ImuSample>& imu,
                            FrameResult& frame) {
  FrameStats& stats = frame.stats;
  // IMU initialisation from the first static window.
  if (!initialized_ && !initializeImu(imu, frame)) return;
  const bool not_after_state =
      packet.t_sync_ns < x_.t_ns || (packet.t_sync_ns == x_.t_ns && map_started_);
  if (not_after_state && !map_started_) {
    skip(frame, FrameOutcome::kWaitingImuInit, "");  // the static window ended after t_sync
    return;
  }
  if (not_after_state) {
    skip(frame, FrameOutcome::kOlderThanState,
         "packet at " + secondsText(packet.t_sync_ns) + " is not after the state time " +
             secondsText(x_.t_ns));
    return;
  }
  // Alg. 1 line 1: IMU propagation to t_sync gives the prior x̂^-, P^-.
  ImuTrajectory trajectory;
  if (!propagate(imu, packet.t_sync_ns, frame, &trajectory)) return;
  if (packet.points.empty()) {
    skip(frame, FrameOutcome::kEmptyScan, "packet without LiDAR points");
    runVisionOnly(packet, frame);
    return;
  }
  // Backward propagation (undistortion) and downsampling of the scan.
  std::vector<ScanPoint> scan;
  std::vector<float> intensity;
  if (!prepareScan(packet, trajectory, frame, &scan, &intensity)) {
    runVisionOnly(packet, frame);
    return;
  }
  if (!map_started_) {
    // The first frame initialises the map: no update against an empty map.
    insertScan(scan, intensity, frame);
    map_started_ = true;
    if (vio_) runVision(packet, scan, /*update=*/false, frame);  // first visual points
    stats.outcome = FrameOutcome::kMapInitialized;
    return;
  }
  // Alg. 1 line 2: iterated LiDAR update with the point-to-plane residuals of Eq. (16).
  if (!updateWithScan(scan, frame)) {
    // Map lock-out: too few points found a plane, e.g. after entering unmapped space.
    // The update is skipped (counted), but the scan is inserted at the propagated pose (or the
    // cameras' posterior) so that the map grows into the new area and later scans match again
    // instead of freezing the map.
    const bool lock_out = stats.outcome == FrameOutcome::kTooFewResiduals;
    runVisionOnly(packet, frame);
    if (lock_out) insertScan(scan, intensity, frame);
    return;
  }
  // Alg. 1 lines 3-16: the multi-camera VIO update on top of the LiDAR posterior.
  if (vio_) runVision(packet, scan, /*update=*/true, frame);
  // Map update (Eq. 14-15) with the registered scan, then the bounded-map pruning.
  insertScan(scan, intensity, frame);
  stats.outcome = FrameOutcome::kUpdated;
}

bool Estimator::initializeImu(const std::vector<ImuSample>& imu, FrameResult& frame) {
  if (imu_init_.state() == ImuInitializer::State::kCollecting) {
    for (const ImuSample& s : imu) {
      if (imu_init_.push(s) != ImuInitializer::State::kCollecting) break;
    }
  }
  switch (imu_init_.state()) {
    case ImuInitializer::State::kCollecting:
      // Normal at the start; the message says why a window was rejected (not static).
      skip(frame, FrameOutcome::kWaitingImuInit, imu_init_.message());
      return false;
    case ImuInitializer::State::kFailed:
      report_.imu_init_message = imu_init_.message();
      skip(frame, FrameOutcome::kImuInitFailed,
           "IMU initialisation failed: " + imu_init_.message());
      return false;
    case ImuInitializer::State::kInitialized:
      break;
  }
  const ImuInitResult& init = *imu_init_.result();
  x_ = init.toState(layout_.numCameras());
  P_ = init.covariance(layout_, config_.imu_init.prior);
  report_.imu_init_message = init.note;
  initialized_ = true;
  return true;
}

bool Estimator::propagate(const std::vector<ImuSample>& imu, int64_t t_sync_ns, FrameResult& frame,
                          ImuTrajectory* trajectory) {
  const Clock::time_point t0 = Clock::now();
  const PropagationReport r =
      propagateTo(x_, P_, imu, t_sync_ns, layout_, config_.propagation, trajectory,
                  mapEpochsOn() ? map_epochs_.mutableCrossCovariance() : nullptr);
  frame.stats.timings.propagate_ms = msSince(t0);
  report_.imu_samples_non_finite += r.samples_non_finite;
  report_.imu_samples_unordered += r.samples_unordered;
  if (!r.ok) {
    skip(frame, FrameOutcome::kPropagationFailed, r.message);
    return false;
  }
  const int64_t hole =
      std::max({r.max_interval_ns, r.extrapolated_start_ns, r.extrapolated_end_ns});
  if (hole > config_.robustness.max_imu_gap_ns) {
    // Carried across the hole with the held reading; the velocity is then poorly known.
    const StateBlock& vel = layout_.vel();
    const double s = config_.robustness.gap_velocity_std_m_s;
    P_.block(vel.offset, vel.offset, vel.size, vel.size).diagonal().array() += s * s;
    skip(frame, FrameOutcome::kImuGap,
         "IMU gap of " + msText(hole) + " (max_imu_gap " +
             msText(config_.robustness.max_imu_gap_ns) + ") before " + secondsText(t_sync_ns));
    return false;
  }
  return true;
}

bool Estimator::prepareScan(const MeasurementPacket& packet, const ImuTrajectory& trajectory,
                            FrameResult& frame, std::vector<ScanPoint>* scan,
                            std::vector<float>* intensity) {
  FrameStats& stats = frame.stats;
  Clock::time_point t0 = Clock::now();
  // The range gate, then one point per voxel (raw points in B) and the cap: only the kept
  // points are undistorted.
  const RawSelection selection = selectAndDownsample(
      packet.points, min_range_m_, max_range_m_, config_.preprocess.point_stride, T_b_l_,
      config_.preprocess.downsample_voxel_m, config_.preprocess.max_points);
  stats.points_valid = selection.valid;
  if (selection.valid == 0) {
    stats.timings.downsample_ms = msSince(t0);
    skip(frame, FrameOutcome::kNoValidPoints,
         "none of the " + std::to_string(packet.points.size()) +
             " points is finite and within the range gate");
    return false;
  }
  std::vector<TimedPoint> points;
  points.reserve(selection.kept.size());
  for (int i : selection.kept) points.push_back(packet.points[static_cast<size_t>(i)]);
  double gate_ms = msSince(t0);

  // Backward propagation: p_bk = T_bk_w T_w_bi T_b_l p_li for each point's own time.
  t0 = Clock::now();
  UndistortReport undistort;
  const std::vector<Eigen::Vector3d> p_b = undistortTimedPoints(
      trajectory, packet.t_sync_ns, points, T_b_l_, config_.undistort, &undistort);
  stats.undistort_clamped = undistort.clamped;
  report_.undistort_points_clamped += undistort.clamped;
  stats.timings.undistort_ms = msSince(t0);

  // The update works on p_l = T_l_b p_b.
  t0 = Clock::now();
  const Eigen::Isometry3d T_l_b = T_b_l_.inverse();
  const LidarPointNoise noise(config_.lidar.noise);
  scan->reserve(p_b.size());
  intensity->reserve(p_b.size());
  for (size_t i = 0; i < p_b.size(); ++i) {
    ScanPoint s;
    s.p_l = T_l_b * p_b[i];
    s.cov_l = noise.covariance(s.p_l);
    scan->push_back(s);
    intensity->push_back(points[i].point.intensity);
  }
  stats.points_used = static_cast<int>(scan->size());
  stats.timings.downsample_ms = gate_ms + msSince(t0);
  return true;
}

bool Estimator::updateWithScan(const std::vector<ScanPoint>& scan, FrameResult& frame) {
  FrameStats& stats = frame.stats;
  const Clock::time_point t0 = Clock::now();
  const LidarUpdateResult u = lidarUpdate(x_, P_, layout_, map_, scan, T_b_l_, config_.lidar,
                                          mapEpochsOn() ? &map_epochs_ : nullptr);
  stats.timings.update_ms = msSince(t0);
  if (u.esikf.updated && !u.too_few_residuals) {
    map_pose_covariance_ = u.map_pose_covariance;
    map_error_model_ = u.map_error_model;
  }
  stats.residuals = u.residuals;
  stats.residual_mean_m = u.residual_mean_m;
  stats.residual_mean_sigma = u.residual_mean_sigma;
  stats.iterations = u.esikf.iterations;
  stats.converged = u.esikf.converged;
  stats.esikf_outcome = u.esikf.outcome;
  if (u.too_few_residuals) {
    skip(frame, FrameOutcome::kTooFewResiduals,
         "only " + std::to_string(u.residuals) + " of " + std::to_string(scan.size()) +
             " points found a plane (min_residuals " + std::to_string(config_.lidar.min_residuals) +
             ")");
    return false;
  }
  if (!u.esikf.updated) {
    skip(frame, FrameOutcome::kUpdateFailed,
         std::string("LiDAR update not applied (") + toString(u.esikf.outcome) +
             "): " + u.esikf.message);
    return false;
  }
  if (!u.esikf.converged) ++report_.updates_not_converged;
  return true;
}

void Estimator::insertScan(const std::vector<ScanPoint>& scan, const std::vector<float>& intensity,
                           FrameResult& frame) {
  Clock::time_point t0 = Clock::now();
  const Eigen::Matrix<double, 6, 6> cov_pose = poseCovariance(P_, layout_);
  const std::vector<PointWithCov> points_w = scanToWorld(scan, T_b_l_, x_.R_w_b, x_.p_w, &cov_pose);
  // The pose's error is the anchor of the voxels this scan creates (lidar/update/map_error.h).
  const Eigen::Matrix<double, 6, 6> cov_anchor_w =
      worldAnchorCovariance(x_.R_w_b, x_.p_w, cov_pose);
  const int epoch = mapEpochsOn() ? anchorEpochForInsert() : -1;
  report_.map_points_skipped += map_.insertScan(points_w, &cov_anchor_w, epoch);
  frame.stats.timings.map_insert_ms = msSince(t0);

  t0 = Clock::now();
  const PruneResult pruned = map_.prune(x_.p_w);
  if (vio_) vio_->dropPoints(pruned.dropped_visual_point_ids);  // Eq. (17): W_k goes with V_k
  if (mapEpochsOn()) boundMapEpochs();
  frame.stats.timings.prune_ms = msSince(t0);

  if (config_.map_cloud.enabled) {
    frame.scan_w.reserve(points_w.size());
    for (const PointWithCov& p : points_w) frame.scan_w.push_back(p.p_w.cast<float>());
    // scanToWorld drops non-finite points; every ScanPoint here is finite, so indices agree.
    frame.scan_intensity = intensity;
    frame.scan_intensity.resize(frame.scan_w.size(), 0.f);
  }
}

int Estimator::anchorEpochForInsert() {
  const double period_ns = 1e9 * config_.map.map_error_epoch_s;
  if (map_epochs_.currentEpoch() < 0 ||
      static_cast<double>(x_.t_ns - map_epochs_.currentEpochStartNs()) >= period_ns) {
    return map_epochs_.addEpoch(x_, P_, layout_, x_.t_ns);
  }
  return map_epochs_.currentEpoch();
}

void Estimator::boundMapEpochs() {
  // Epochs without voxels (all pruned, or the scan created none) are dropped; above the cap
  // the closest neighbours in time are merged, in the map and in the tracker.
  map_epochs_.retain(map_.anchorEpochVoxels());
  for (;;) {
    const auto [from, into] = map_epochs_.mergeCandidate(config_.map.map_error_max_epochs);
    if (from < 0) break;
    map_.relabelAnchorEpoch(from, into);
    map_epochs_.merge(from, into);
  }
}

void Estimator::runVision(const MeasurementPacket& packet, const std::vector<ScanPoint>& scan,
                          bool update, FrameResult& frame) {
  // The photometric residuals, on visual points of the LiDAR map, see the pose relative to the
  // map too: the VIO update runs on the map-relative prior of the LiDAR update's Σ_m (clamped
  // again, for rounding) and its result becomes the state's update by the same rule
  // (lidar/update/map_error_update.h; estimator_config.h VisionConfig::model_map_error), before
  // the frame's new reference patches are made (VioModule::PosteriorStep): patches made at the
  // relative iterate would sit (I - A) Δy off the state, an offset the side cameras read as yaw.
  // A frame without a LiDAR update keeps the last update's Σ_m and epoch mixing: the map the
  // visual points sit on has not changed, and no scan says which part of it is in view now.
  const bool relative = update && config_.vision.model_map_error && config_.map.model_map_error;
  if (relative && mapEpochsOn()) {
    // The tracked map error with the mixing of this frame's LiDAR matches
    // (lidar/update/map_epochs.h).
    const EpochRelativeUpdate epoch_relative =
        map_epochs_.enter(map_error_model_, layout_, x_, &P_);
    vio_->processFrame(packet, scan, T_b_l_, frame.stats.frame, update, x_, P_, layout_, map_,
                       frame.stats, [&](NavState& x, Eigen::MatrixXd& P) {
                         map_epochs_.leave(epoch_relative, layout_, &x, &P);
                       });
    return;
  }
  MapRelativeUpdate map_relative;
  if (relative) {
    map_relative = enterMapRelative(
        clampToPrior(map_pose_covariance_, P_, layout_, kVioMapErrorMaxFraction),
        config_.map.map_error_correlation, config_.map.map_error_whole_state, layout_, x_, &P_);
  }
  VioModule::PosteriorStep leave;
  if (relative) {
    leave = [&](NavState& x, Eigen::MatrixXd& P) {
      leaveMapRelative(map_relative, layout_, &x, &P);
    };
  }
  vio_->processFrame(packet, scan, T_b_l_, frame.stats.frame, update, x_, P_, layout_, map_,
                     frame.stats, leave);
}

void Estimator::runVisionOnly(const MeasurementPacket& packet, FrameResult& frame) {
  // The paper's vision step follows every LiDAR step (Alg. 1 lines 3-16), also one that gave no
  // update: on the propagated prior, against the visual points already in the map. Without the
  // scan: a scan that did not register gives no depth to make new points at, and its voxels
  // need not hold the points in view. The frame has a pose when the VIO update changed the state.
  if (!vio_ || !map_started_ || vio_->visualMap().size() == 0) return;
  runVision(packet, {}, /*update=*/true, frame);
  if (!visionUpdated(frame.stats.vision.outcome)) return;
  frame.stats.outcome = FrameOutcome::kVisionOnly;
  frame.warning += "; the pose is the cameras' alone";
}

void Estimator::skip(FrameResult& frame, FrameOutcome outcome, std::string warning) {
  frame.stats.outcome = outcome;
  frame.warning = std::move(warning);
}

}  // namespace omnilivo
