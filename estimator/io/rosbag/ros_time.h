#pragma once
// int64 ns <-> ros::Time (uint32 sec, uint32 nsec). ros::Time cannot hold negative times or
// times from 2106 on, and rosbag refuses to write a record before ros::TIME_MIN (1 ns), so the
// conversion to ros::Time is checked. Include only where rosbag/ROS headers are used.

#include <cstdint>
#include <optional>

#include <ros/time.h>

namespace omnilivo {
namespace rosbag_time {

constexpr int64_t kNsPerS = 1000000000;

inline int64_t toNs(const ros::Time& t) {
  return static_cast<int64_t>(t.sec) * kNsPerS + static_cast<int64_t>(t.nsec);
}

/// nullopt when t_ns is negative or past the last second a uint32 can count.
inline std::optional<ros::Time> toRosTime(int64_t t_ns) {
  if (t_ns < 0 || t_ns / kNsPerS > static_cast<int64_t>(UINT32_MAX)) return std::nullopt;
  return ros::Time(static_cast<uint32_t>(t_ns / kNsPerS), static_cast<uint32_t>(t_ns % kNsPerS));
}

}  // namespace rosbag_time
}  // namespace omnilivo
