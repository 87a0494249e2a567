#pragma once
// The IMU reading as estimator/core sees it. It mirrors omnilivo::ImuSample (estimator/
// measurement.h, which pulls OpenCV and so stays out of this Eigen-only layer); the template
// entry points of imu_init.h and imu_propagation.h accept ImuSample, or any type with these
// three members, directly.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace omnilivo {

/// One IMU sample in the body frame B: gyro in rad/s, accel (specific force) in m/s^2.
struct ImuData {
  int64_t t_ns = 0;
  Eigen::Vector3d gyro_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_b = Eigen::Vector3d::Zero();
};

/// Copies any range of samples with members t_ns, gyro_b, accel_b into ImuData.
template <typename SampleRange>
std::vector<ImuData> toImuData(const SampleRange& samples) {
  std::vector<ImuData> out;
  out.reserve(samples.size());
  for (const auto& s : samples) out.push_back(ImuData{s.t_ns, s.gyro_b, s.accel_b});
  return out;
}

}  // namespace omnilivo
