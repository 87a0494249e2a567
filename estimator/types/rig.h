#pragma once
// Rig description shared by the estimator, the simulator and estimator/io (which parses it from
// the calibration YAML). Plain data; validation of ranges happens in the YAML loader.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omnilivo {

enum class CameraModelType { kPinholeRadtan, kPinholeEquidistant };

struct CameraCalib {
  std::string name;   // e.g. "cam_front"
  std::string topic;  // e.g. "/left_camera/image"
  CameraModelType model = CameraModelType::kPinholeRadtan;
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  // radtan: k1 k2 p1 p2 ; equidistant: k1 k2 k3 k4
  std::array<double, 4> distortion{0, 0, 0, 0};
  Eigen::Isometry3d T_b_c = Eigen::Isometry3d::Identity();  // camera -> body (IMU)
  // Eq. (6) V(r^2) = 1 + b1 r^2 + b2 r^4 + b3 r^6, r normalised as `vignetting_norm` says.
  std::array<double, 3> vignetting_beta{0, 0, 0};
  // Radius normalisation for r: "half_diagonal" (r = pixel distance to (cx,cy) / half diagonal)
  // is the default; "focal" uses normalised image coordinates (r = |x/z, y/z|).
  std::string vignetting_norm = "half_diagonal";
  double time_offset_s = 0.0;  // t_imu = t_cam + offset
};

enum class LidarType { kLivoxCustom, kLivoxPointCloud2, kOuster, kVelodyne, kHesai, kGeneric };

struct LidarCalib {
  std::string topic = "/livox/lidar";
  LidarType type = LidarType::kLivoxCustom;
  Eigen::Isometry3d T_b_l = Eigen::Isometry3d::Identity();  // LiDAR -> body
  double min_range_m = 0.1, max_range_m = 100.0;
  double time_offset_s = 0.0;
};

/// Kalibr noise model names (continuous-time densities).
struct ImuCalib {
  std::string topic = "/livox/imu";
  double rate_hz = 200.0;
  double gyroscope_noise_density = 1.7e-4;      // rad/s/sqrt(Hz)
  double gyroscope_random_walk = 2.0e-5;        // rad/s^2/sqrt(Hz)
  double accelerometer_noise_density = 2.0e-3;  // m/s^2/sqrt(Hz)
  double accelerometer_random_walk = 3.0e-3;    // m/s^3/sqrt(Hz)
  double accel_scale = 1.0;  // multiply raw accel by this (9.81 for drivers reporting g)
};

struct RigCalib {
  std::vector<CameraCalib> cameras;
  LidarCalib lidar;
  ImuCalib imu;
};

}  // namespace omnilivo
