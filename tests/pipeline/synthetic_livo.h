#pragma once
// The synthetic room sequence of synthetic_lio.h with cameras: N 90-deg cameras (front, left,
// back, right of the body) rendered per pixel by ray casting the same room (SyntheticLio::castRay)
// with a smooth solid texture, per-camera exposure time and vignetting (I = t B / V, 8-bit),
// triggered together at every LiDAR scan end (Eq. 3), inserted into the stream in time order.

#include <vector>

#include "tests/pipeline/synthetic_lio.h"

namespace omnilivo::testing_lio {

struct SyntheticLivoOptions {
  SyntheticLioOptions lio;
  int num_cameras = 3;
  int width = 160, height = 120;
  std::vector<double> exposure;  // per camera, relative (default 1 each)
  double pixel_noise = 0.0;      // std of the 8-bit intensity noise
};

class SyntheticLivo {
 public:
  explicit SyntheticLivo(const SyntheticLivoOptions& options = {});

  const SyntheticLio& lio() const { return lio_; }
  const RigCalib& rig() const { return rig_; }
  const std::vector<SensorMeasurement>& stream() const { return stream_; }
  int images() const { return images_; }

  /// Radiance of a surface point (world, absolute frame of SyntheticLio).
  static double radiance(const Eigen::Vector3d& p_w);

 private:
  SyntheticLio lio_;
  RigCalib rig_;
  std::vector<SensorMeasurement> stream_;
  int images_ = 0;
};

}  // namespace omnilivo::testing_lio
