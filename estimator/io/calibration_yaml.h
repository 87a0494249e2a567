#pragma once
// Rig calibration YAML <-> omnilivo::RigCalib (estimator/types/rig.h). The loader validates every
// value and returns an error naming the file, the line, the key path and the bad value; it never
// throws or exits. The writer emits the canonical schema below, doubles in shortest round-trip
// form, so write-then-read reproduces a valid rig bit for bit. Examples:
// estimator/config/sim_*.yaml.
//
// Schema (canonical keys first; [Kalibr spellings] accepted on input; "opt" = optional):
//
//   cameras:                        # sequence (may be empty: LIO only), or a Kalibr-style mapping
//     - name: cam_front             #   {cam0: {...}, cam1: {...}} whose keys default the names
//       topic: /cam_front/image_raw # [rostopic]
//       model: pinhole-radtan       # pinhole-radtan | pinhole-equidistant, or Kalibr's pair
//                                   # [camera_model: pinhole + distortion_model:
//                                   radtan|equidistant]
//       intrinsics: [fu, fv, pu, pv]          # pixels, Kalibr order; fu, fv > 0, (pu, pv) in image
//       distortion_coeffs: [k1, k2, p1, p2]   # radtan; equidistant: [k1, k2, k3, k4]
//       resolution: [width, height]           # integers > 0
//       T_b_c: [[r00, r01, r02, tx], [r10, ...], [...], [0, 0, 0, 1]]   # or 16 numbers
//                                   # camera -> body (IMU): p_b = T_b_c * p_c, row-major.
//                                   # [T_cam_imu] = Kalibr's body -> camera (p_c = T_cam_imu * p_b)
//                                   # is accepted instead and inverted on load: T_b_c =
//                                   T_cam_imu^-1.
//       vignetting_beta: [b1, b2, b3]         # opt, [0, 0, 0]: Eq. (6) V(r^2) = 1 + b1 r^2 + ...
//       vignetting_norm: half_diagonal        # opt: half_diagonal | focal (see rig.h)
//       time_offset_s: 0.0          # opt [timeshift_cam_imu]: t_imu = t_cam + offset (Kalibr's
//       sign)
//   lidar:
//     type: livox_custom            # livox_custom | livox_pointcloud2 | ouster | velodyne | hesai
//                                   # | generic
//     topic: /livox/lidar           # [rostopic]
//     T_b_l: 4x4 as above           # LiDAR -> body: p_b = T_b_l * p_l
//     min_range_m: 0.1              # opt, >= 0
//     max_range_m: 100.0            # opt, > min_range_m
//     time_offset_s: 0.0            # opt: t_imu = t_lidar + offset
//   imu:                            # the body frame B is the IMU frame
//     topic: /livox/imu             # [rostopic]
//     update_rate: 200.0            # Hz, > 0
//     accelerometer_noise_density: 2.0e-3   # m/s^2/sqrt(Hz), > 0 (Kalibr continuous-time names)
//     accelerometer_random_walk: 3.0e-3     # m/s^3/sqrt(Hz), > 0
//     gyroscope_noise_density: 1.7e-4       # rad/s/sqrt(Hz), > 0
//     gyroscope_random_walk: 2.0e-5         # rad/s^2/sqrt(Hz), > 0
//     accel_unit: m/s^2             # opt: m/s^2 (scale 1) | g (scale 9.80665, e.g. Livox's IMU);
//                                   # or accel_scale: <number > 0>, not both
//
// Frames: camera axes are x right, y down, z along the optical axis (Kalibr/OpenCV). A rotation
// block must be orthonormal with det +1 to 1e-4; one not orthonormal to 1e-12 (rounded by hand)
// is projected onto SO(3) on load. Checked as well: NaN/inf anywhere, vector lengths, vignetting
// V(r^2) > 0 over the whole image, duplicate camera names and duplicate topics (all sensors).
// Unknown keys inside cameras[i], lidar and imu are errors (Kalibr's cam_overlaps and T_cn_cnm1
// are ignored); unknown top-level keys are ignored, so the rig may share a file with other config.

#include <string>

#include "estimator/core/status.h"
#include "estimator/types/rig.h"

namespace omnilivo {

/// Reads and validates a rig calibration file.
Result<RigCalib> loadRigCalib(const std::string& path);

/// Same, from YAML text; `source_name` stands for the file name in error messages.
Result<RigCalib> parseRigCalib(const std::string& yaml_text, const std::string& source_name);

/// The loader's value checks for a rig built in code; errors name the key path (cameras[i].x).
Status validateRigCalib(const RigCalib& rig);

/// The rig in the canonical schema (no validation; see writeRigCalib).
std::string rigCalibToYaml(const RigCalib& rig);

/// Validates the rig, then writes rigCalibToYaml(rig) to `path` (flushed; error names the path).
Status writeRigCalib(const RigCalib& rig, const std::string& path);

/// Canonical names of the enums, as written in the YAML ("pinhole-radtan", "livox_custom").
const char* cameraModelName(CameraModelType model);
const char* lidarTypeName(LidarType type);

}  // namespace omnilivo
