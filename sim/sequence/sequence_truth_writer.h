#pragma once
// Streams a sequence's ground truth to DIR (every row flushed as it is written):
//   groundtruth.tum          body poses T_w_b at IMU rate (TUM: t tx ty tz qx qy qz qw)
//   groundtruth_state.csv    t_ns, t_s, p_w, q_w_b (x y z w), v_w, omega_b, gyro / accel bias
//   exposure.csv             t_ns, t_s, camera, cam_id, exposure_us, exposure_ratio,
//                            auto_exposure (0/1), mean_intensity, factor_<light> per light
// Errors name the file.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "estimator/core/status.h"
#include "sim/sensors/sensor_truth.h"

namespace omnilivo {

class TruthWriter {
 public:
  /// Creates the three files in `dir` (which must exist). camera_names[cam_id] names a camera;
  /// light_names are the columns of exposure.csv, in CameraTruth::light_factors order.
  static Result<std::unique_ptr<TruthWriter>> open(const std::string& dir,
                                                   std::vector<std::string> camera_names,
                                                   const std::vector<std::string>& light_names);
  ~TruthWriter();

  Status appendImu(const ImuTruth& truth);
  Status appendCamera(const CameraTruth& truth);
  /// Flushes and closes every file (also done by the destructor).
  Status close();

  std::vector<std::string> paths() const;
  int64_t imu_rows() const { return imu_rows_; }
  int64_t camera_rows() const { return camera_rows_; }

 private:
  struct Impl;
  explicit TruthWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  int64_t imu_rows_ = 0, camera_rows_ = 0;
};

}  // namespace omnilivo
