#pragma once
// The measurement stream the estimator consumes (ARCHITECTURE.md, "The measurement stream").
// Plain structs: the simulator emits them, estimator/io decodes bags into them, the estimator
// takes them. Time is int64 nanoseconds everywhere inside; seconds only at the edges.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace omnilivo {

/// One IMU sample in the body (= IMU) frame B. gyro in rad/s, accel (specific force) in m/s^2.
struct ImuSample {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_b = Eigen::Vector3d::Zero();
};

/// One LiDAR return in the LiDAR frame L, with its own time offset from the scan's t_ns.
struct LidarPoint {
  Eigen::Vector3f p_l = Eigen::Vector3f::Zero();
  float intensity = 0.f;
  int64_t t_offset_ns = 0;  // point time = scan.t_ns + t_offset_ns (>= 0 for well-formed scans)
  uint8_t ring = 0;         // laser line / ring index when the driver reports it
};

/// One LiDAR sweep. t_ns is the scan's reference time (time of its first point by convention).
struct LidarScan {
  int64_t t_ns = 0;
  std::vector<LidarPoint> points;
};

/// One camera image. `gray` is 8-bit single channel (CV_8UC1); `rgb` optional CV_8UC3 (RGB order).
struct CameraFrame {
  int cam_id = 0;
  int64_t t_ns = 0;  // exposure (trigger) time
  cv::Mat gray;
  cv::Mat rgb;
  std::optional<double> exposure_us;  // when the driver or simulator knows it
};

/// A LiDAR point re-timed to an absolute stamp, as the packet builder hands it out.
struct TimedPoint {
  LidarPoint point;  // t_offset_ns is relative to the packet's t_sync_ns (may be negative)
  int64_t t_ns = 0;  // absolute time of the point
};

/// Paper Eq. (1): M_k = {P_k^seg, {J_j}_{j=k-1..k}, {C_k^(i)}_{i=1..N_c}}.
struct MeasurementPacket {
  int64_t t_sync_ns = 0;             // Eq. (3): the common trigger time of all cameras of frame k
  int64_t t_prev_sync_ns = 0;        // trigger time of frame k-1 (start of the IMU interval)
  std::vector<TimedPoint> points;    // Eq. (2): points whose nearest trigger is t_sync_ns
  std::vector<ImuSample> imu;        // samples spanning [t_prev_sync_ns, t_sync_ns]
  std::vector<CameraFrame> images;   // at most one per camera, sorted by cam_id
  std::vector<int> missing_cameras;  // cameras with no image at this trigger
};

}  // namespace omnilivo
