#pragma once
// Helpers for the ROS bag tests: a fresh temporary directory per test, deterministic sample
// measurements, and running Debian's /usr/bin/python3 on tests/io/rosbag/bag_tool.py.

#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "estimator/types/measurement.h"

namespace omnilivo::rosbag_test {

/// A new empty directory under testing::TempDir(), removed with everything in it at scope exit.
class ScopedTempDir {
 public:
  ScopedTempDir() {
    std::string pattern = testing::TempDir() + "/omnilivo_rosbag_XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      ADD_FAILURE() << "mkdtemp failed for " << pattern;
      return;
    }
    path_ = pattern;
  }
  ~ScopedTempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout
};

inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) result.output.append(buf, n);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

/// Runs bag_tool.py with Debian's interpreter (which has python3-rosbag).
inline CommandResult runBagTool(const std::string& args) {
  const std::string script = std::string(OMNILIVO_SOURCE_DIR) + "/tests/io/rosbag/bag_tool.py";
  return RunCommand("/usr/bin/python3 '" + script + "' " + args);
}

inline LidarScan makeScan(int64_t t_ns, int num_points, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> coord(-50.f, 50.f);
  std::uniform_int_distribution<int> intensity(0, 255), ring(0, 63);
  std::uniform_int_distribution<int64_t> offset(0, 99999999);
  LidarScan scan;
  scan.t_ns = t_ns;
  for (int i = 0; i < num_points; ++i) {
    LidarPoint p;
    p.p_l = Eigen::Vector3f(coord(rng), coord(rng), coord(rng));
    p.intensity = static_cast<float>(intensity(rng));
    p.t_offset_ns = offset(rng);
    p.ring = static_cast<uint8_t>(ring(rng));
    scan.points.push_back(p);
  }
  return scan;
}

/// A smooth colour test pattern (JPEG-friendly) with gray = cvtColor(rgb).
inline CameraFrame makeFrame(int cam_id, int64_t t_ns, int width, int height, bool color) {
  CameraFrame f;
  f.cam_id = cam_id;
  f.t_ns = t_ns;
  cv::Mat rgb(height, width, CV_8UC3);
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      rgb.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uint8_t>(4 * c + cam_id), static_cast<uint8_t>(3 * r + 7),
                    static_cast<uint8_t>(128 + 60 * std::sin(0.1 * (r + c))));
    }
  }
  cv::cvtColor(rgb, f.gray, cv::COLOR_RGB2GRAY);
  if (color) f.rgb = rgb;
  return f;
}

inline bool matEqual(const cv::Mat& a, const cv::Mat& b) {
  if (a.empty() || b.empty()) return a.empty() && b.empty();
  if (a.size() != b.size() || a.type() != b.type()) return false;
  return cv::norm(a, b, cv::NORM_INF) == 0.0;
}

}  // namespace omnilivo::rosbag_test
