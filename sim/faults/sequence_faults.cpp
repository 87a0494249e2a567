#include "sim/faults/sequence_faults.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace omnilivo {
namespace {

/// Every 8-bit sample v of an image becomes clamp(round(v + N(0, sigma^2)), 0, 255).
void addFaultNoise(double sigma_dn, std::mt19937_64& rng, cv::Mat* image) {
  std::normal_distribution<double> noise(0.0, sigma_dn);
  for (int r = 0; r < image->rows; ++r) {
    unsigned char* row = image->ptr<unsigned char>(r);
    const int n = image->cols * image->channels();
    for (int i = 0; i < n; ++i) {
      row[i] = static_cast<unsigned char>(std::clamp(std::round(row[i] + noise(rng)), 0.0, 255.0));
    }
  }
}

}  // namespace

const char* faultTypeName(FaultType type) {
  switch (type) {
    case FaultType::kCameraBlack:
      return "camera_black";
    case FaultType::kCameraSaturated:
      return "camera_saturated";
    case FaultType::kLidarDropout:
      return "lidar_dropout";
    case FaultType::kImuDrop:
      return "imu_drop";
    case FaultType::kImuJitter:
      return "imu_jitter";
    case FaultType::kCameraTimeOffset:
      return "camera_time_offset";
    case FaultType::kCorruptMessage:
      return "corrupt_message";
    case FaultType::kCameraNoise:
      return "camera_noise";
  }
  return "?";
}

int64_t cameraOffsetNs(const std::vector<ScenarioFault>& faults, int camera) {
  int64_t offset_ns = 0;
  for (const ScenarioFault& f : faults) {
    if (f.type == FaultType::kCameraTimeOffset && f.camera == camera) {
      offset_ns += static_cast<int64_t>(std::llround(f.offset_ms * 1e6));
    }
  }
  return offset_ns;
}

FaultInjector::FaultInjector(const std::vector<ScenarioFault>& faults, uint64_t seed,
                             double imu_period_s)
    : faults_(faults),
      seed_(seed),
      imu_period_s_(imu_period_s),
      drop_rng_(sensorSeed(seed, "fault_imu_drop")),
      jitter_rng_(sensorSeed(seed, "fault_imu_jitter")) {}

bool FaultInjector::dropScan(double t_begin_s, double t_end_s) {
  for (const ScenarioFault& f : faults_) {
    if (f.type != FaultType::kLidarDropout) continue;
    if (t_begin_s < f.start_s + f.duration_s && t_end_s > f.start_s) {
      ++stats_.scans_dropped;
      return true;
    }
  }
  return false;
}

bool FaultInjector::applyImu(ImuSample* sample) {
  bool keep = true;
  int64_t shift_ns = 0;
  for (const ScenarioFault& f : faults_) {
    if (f.type == FaultType::kImuDrop) {
      // One draw per sample and fault, whether or not an earlier fault dropped it.
      if (std::uniform_real_distribution<double>(0.0, 1.0)(drop_rng_) < f.fraction) keep = false;
    } else if (f.type == FaultType::kImuJitter) {
      const double e_s = std::normal_distribution<double>(0.0, f.std_ms * 1e-3)(jitter_rng_);
      const double bound_s = std::min(3.0 * f.std_ms * 1e-3, 0.45 * imu_period_s_);
      shift_ns += static_cast<int64_t>(std::llround(std::clamp(e_s, -bound_s, bound_s) * 1e9));
    }
  }
  if (!keep) {
    ++stats_.imu_dropped;
    return false;
  }
  if (shift_ns != 0) {
    sample->t_ns += shift_ns;
    ++stats_.imu_jittered;
  }
  return true;
}

void FaultInjector::applyCamera(double t_s, CameraFrame* frame) {
  for (const ScenarioFault& f : faults_) {
    if (f.camera != frame->cam_id) continue;
    if ((f.type == FaultType::kCameraBlack || f.type == FaultType::kCameraSaturated) &&
        f.inWindow(t_s)) {
      const bool black = f.type == FaultType::kCameraBlack;
      const cv::Scalar value = cv::Scalar::all(black ? 0 : 255);
      frame->gray.setTo(value);
      if (!frame->rgb.empty()) frame->rgb.setTo(value);
      ++(black ? stats_.images_black : stats_.images_saturated);
    }
    if (f.type == FaultType::kCameraNoise && f.inWindow(t_s)) {
      const uint64_t trigger_us = static_cast<uint64_t>(std::llround(t_s * 1e6));
      std::mt19937_64 rng(
          sensorSeed(seed_ ^ trigger_us, "fault_camera_noise_" + std::to_string(frame->cam_id)));
      addFaultNoise(f.sigma_dn, rng, &frame->gray);
      if (!frame->rgb.empty()) addFaultNoise(f.sigma_dn, rng, &frame->rgb);
      ++stats_.images_noisy;
    }
  }
  const int64_t offset_ns = cameraOffsetNs(faults_, frame->cam_id);
  if (offset_ns != 0) {
    frame->t_ns += offset_ns;
    ++stats_.images_offset;
  }
}

int64_t FaultInjector::minCameraOffsetNs() const {
  int64_t min_ns = 0;
  for (const ScenarioFault& f : faults_) {
    if (f.type == FaultType::kCameraTimeOffset) {
      min_ns = std::min(min_ns, cameraOffsetNs(faults_, f.camera));
    }
  }
  return min_ns;
}

}  // namespace omnilivo
