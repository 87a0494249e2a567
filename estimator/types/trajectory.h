#pragma once
// A trajectory as the estimator produces it and the validation layer consumes it: body poses in
// the world frame with int64 nanosecond stamps. Plain data; no file format here (see
// estimator/io/tum.h for the TUM text format).

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

namespace omnilivo {

/// The pose of the body (IMU) frame B in the world frame W at time t_ns: p_w = T_w_b * p_b.
struct StampedPose {
  int64_t t_ns = 0;
  Eigen::Isometry3d T_w_b = Eigen::Isometry3d::Identity();
};

/// Poses ordered by strictly increasing t_ns (readers and writers enforce it).
using Trajectory = std::vector<StampedPose>;

}  // namespace omnilivo
