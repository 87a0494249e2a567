#pragma once
// The noisy synthetic camera room (synthetic_livo.h) and the estimator configuration the
// pipeline tests run on it: a 0.5 s static window for the IMU initialisation and a 20 px
// new-point grid for the small images.

#include "estimator/pipeline/estimator_config.h"
#include "tests/pipeline/synthetic_livo.h"

namespace omnilivo::testing_lio {

inline SyntheticLivoOptions noisyRoom(int cameras, double duration_s = 4.0) {
  SyntheticLivoOptions o;
  o.lio.duration_s = duration_s;
  o.lio.range_noise_m = 0.01;
  o.lio.gyro_noise_std = 2e-3;
  o.lio.accel_noise_std = 2e-2;
  o.num_cameras = cameras;
  o.pixel_noise = 1.0;
  return o;
}

inline EstimatorConfig roomConfig(bool vision) {
  EstimatorConfig c;
  c.imu_init.window_s = 0.5;
  c.imu_init.min_samples = 50;
  c.vision.enabled = vision;
  c.vision.grid_cell_px = 20;
  return c;
}

}  // namespace omnilivo::testing_lio
