#pragma once
// Fuzz entry: the estimator (runEstimator: packet builder + Estimator) fed a measurement stream
// decoded from the input. Most values are plausible (a still rig in a box room, so the IMU
// initialises and the LiDAR update runs) and the input bends them: NaN/inf and huge values,
// time going backwards, duplicate stamps, jumps and gaps, empty scans, bad point offsets,
// images of unknown cameras or missing cameras. Stamps stay in what the bag decoders can produce
// ([0, 2^62] ns, point offsets within +-2^32 ns).
// Contract: no crash, and every pose handed out is finite with strictly increasing stamps (the
// TUM writer would reject anything else and stop the run).

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "estimator/pipeline/estimator_runner.h"
#include "fuzz/entries/fuzz_input.h"

namespace omnilivo::fuzz {

/// A double that is usually `nominal` plus a small perturbation, sometimes anything.
inline double fuzzValue(FuzzInput& in, double nominal) {
  const uint8_t kind = in.byte();
  if (kind < 200) return nominal + static_cast<int8_t>(in.byte()) * 1e-3;
  switch (kind % 8) {
    case 0:
      return std::numeric_limits<double>::quiet_NaN();
    case 1:
      return std::numeric_limits<double>::infinity();
    case 2:
      return -std::numeric_limits<double>::infinity();
    case 3:
      return 1e300;
    case 4:
      return -1e30;
    case 5:
      return std::numeric_limits<double>::denorm_min();
    default:
      return in.take<double>();
  }
}

/// First hit of a ray from the origin of the room [-5, 5] x [-4, 4] x [-1.5, 2.5] (a box).
inline Eigen::Vector3f roomPoint(int i) {
  const double phi = 2.399963 * i;  // golden-angle spiral directions
  const double z = 1.0 - 2.0 * ((i % 97) + 0.5) / 97.0;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const Eigen::Vector3d d(r * std::cos(phi), r * std::sin(phi), z);
  const Eigen::Vector3d lo(-5, -4, -1.5), hi(5, 4, 2.5);
  double t = 1e9;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) > 1e-9) t = std::min(t, (d[k] > 0 ? hi[k] : lo[k]) / d[k]);
  }
  return (t * d).cast<float>();
}

inline std::vector<SensorMeasurement> fuzzStream(FuzzInput& in) {
  std::vector<SensorMeasurement> stream;
  int64_t t_ns = 1'000'000'000;
  size_t points = 0;
  int scans = 0;  // at most 24 per input: each frame costs milliseconds under the sanitizers
  int next_point = 0;
  const int64_t kMaxT = int64_t{1} << 62;
  auto advance = [&](int64_t dt) { t_ns = std::clamp<int64_t>(t_ns + dt, 0, kMaxT); };
  while (in.remaining() > 0 && stream.size() < 3000) {
    const uint8_t op = in.byte();
    if (op < 150) {  // IMU sample, usually 5 ms later
      const uint8_t dt = in.byte();
      advance(dt < 240 ? 5'000'000 : (dt < 248 ? 0 : -static_cast<int64_t>(dt - 247) * 3'000'000));
      ImuSample imu;
      imu.t_ns = t_ns;
      if (in.byte() < 240) {
        imu.accel_b = Eigen::Vector3d(0, 0, 9.81);
      } else {
        imu.gyro_b = Eigen::Vector3d(fuzzValue(in, 0), fuzzValue(in, 0), fuzzValue(in, 0));
        imu.accel_b = Eigen::Vector3d(fuzzValue(in, 0), fuzzValue(in, 0), fuzzValue(in, 9.81));
      }
      stream.push_back(imu);
    } else if (op < 200 && scans < 24) {  // a scan that started up to 100 ms ago
      ++scans;
      LidarScan scan;
      const int n = in.byte() % 80;
      const int64_t span = 100'000'000;
      scan.t_ns = std::max<int64_t>(0, t_ns - span);
      const uint8_t bent = in.byte();
      if (bent >= 250) scan.t_ns = in.Range(0, kMaxT);
      for (int k = 0; k < n && points < 60000; ++k, ++points) {
        LidarPoint p;
        p.p_l = roomPoint(next_point++);
        p.t_offset_ns = n > 1 ? span * k / (n - 1) : 0;
        p.intensity = 10.f;
        if (bent >= 200) {  // this scan's points are bent by the input
          const uint8_t what = in.byte();
          if (what % 4 == 0) p.p_l.x() = static_cast<float>(fuzzValue(in, p.p_l.x()));
          if (what % 8 == 1) p.t_offset_ns = in.Range(-(int64_t{1} << 32), int64_t{1} << 32);
          if (what % 16 == 2) p.p_l.setZero();
          if (what % 16 == 3) p.intensity = static_cast<float>(fuzzValue(in, 10.0));
          if (what == 255) p.p_l *= 1e20f;
        }
        scan.points.push_back(p);
      }
      stream.push_back(std::move(scan));
    } else if (op < 200) {
      continue;             // scan budget spent
    } else if (op < 225) {  // an image of some camera (ids -1..3; the rig may have fewer)
      CameraFrame frame;
      frame.cam_id = static_cast<int>(in.byte() % 5) - 1;
      frame.t_ns =
          std::clamp<int64_t>(t_ns - static_cast<int64_t>(in.byte()) * 1'000'000, 0, kMaxT);
      if (in.readBool()) frame.gray = cv::Mat(8, 8, CV_8UC1, cv::Scalar(in.byte()));
      stream.push_back(std::move(frame));
    } else if (op < 245) {  // a time jump (a gap) or a step backwards
      advance(in.Range(-2'000'000'000, 3'000'000'000));
    } else {  // an absolute stamp anywhere
      t_ns = in.Range(0, kMaxT);
    }
  }
  return stream;
}

inline int fuzzEstimator(const uint8_t* data, size_t size) {
  FuzzInput in(data, size);
  RigCalib rig;
  const int num_cameras = in.byte() % 4;
  for (int i = 0; i < num_cameras; ++i) {
    CameraCalib cam;
    cam.name = "cam" + std::to_string(i);
    cam.topic = "/cam" + std::to_string(i);
    cam.width = 8;
    cam.height = 8;
    cam.fx = cam.fy = 8;
    cam.cx = cam.cy = 4;
    cam.time_offset_s = (in.byte() % 5) * 1e-3;
    rig.cameras.push_back(cam);
  }
  rig.lidar.time_offset_s = (static_cast<int>(in.byte() % 11) - 5) * 1e-3;
  EstimatorConfig config;
  const uint8_t c = in.byte();
  config.vision.enabled = (c & 1) != 0;  // camera-triggered packets (the update is LIO only)
  config.imu_init.window_s = 0.05 + 0.05 * ((c >> 1) % 4);
  config.imu_init.min_samples = 5;
  config.imu_init.fallback = static_cast<ImuInitFallback>((c >> 3) % 3);
  config.imu_init.wait_timeout_s = 1.0;
  config.imu_init.assume_level_after_timeout = (c & 0x20) != 0;
  config.preprocess.downsample_voxel_m = (c & 0x40) != 0 ? 0.0 : 0.3;
  config.preprocess.max_points = 200;
  config.packets.max_stream_lag_ns = (c & 0x80) != 0 ? 0 : 1'000'000'000;

  const std::vector<SensorMeasurement> stream = fuzzStream(in);
  size_t next = 0;
  const MeasurementSource source = [&](SensorMeasurement& m) {
    if (next >= stream.size()) return false;
    m = stream[next++];
    return true;
  };
  int64_t last_t = std::numeric_limits<int64_t>::min();
  const FrameCallback on_frame = [&](const FrameResult& frame) {
    if (!frame.hasPose()) return true;
    if (!frame.state.R_w_b.allFinite() || !frame.state.p_w.allFinite() ||
        !frame.state.v_w.allFinite()) {
      contractViolation("estimator handed out a non-finite pose");
    }
    if (frame.state.t_ns <= last_t) contractViolation("estimator poses not increasing in time");
    last_t = frame.state.t_ns;
    return true;
  };
  (void)runEstimator(source, rig, config, on_frame);
  return 0;
}

}  // namespace omnilivo::fuzz
