#pragma once
// Ground truth of a simulated sequence, as plain data: the body state at every IMU sample and
// what every camera frame was taken with. Free of sim/motion/trajectory.h, so file writers need
// only this next to estimator/io.

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace omnilivo {

/// The true body state at one IMU sample.
struct ImuTruth {
  int64_t t_ns = 0;
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_b = Eigen::Vector3d::Zero();     // body angular rate
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();   // added to this sample
  Eigen::Vector3d accel_bias = Eigen::Vector3d::Zero();  // added to this sample
};

/// What one camera frame was taken with.
struct CameraTruth {
  int cam_id = 0;
  int64_t t_ns = 0;
  double exposure_us = 0.0;     // actual exposure time, after schedule or auto-exposure
  double exposure_ratio = 1.0;  // t_c of Eq. (5): exposure_us / nominal exposure
  bool auto_exposure = false;
  double mean_intensity = 0.0;        // mean gray level of the formed image
  std::vector<double> light_factors;  // one per scheduled light (light_names()), in effect
};

}  // namespace omnilivo
