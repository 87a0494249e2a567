#pragma once
// Camera projection models pi_c of the paper (Eq. 9-10) behind one interface: pinhole-radtan
// (OpenCV/Kalibr k1 k2 p1 p2) and Kalibr pinhole-equidistant (fisheye k1..k4). Points are in the
// camera frame C (z forward, x right, y down); pixels uv = (column, row) with (0,0) the centre of
// the top-left pixel. Projection never silently succeeds: every failure has a status.

#include <memory>
#include <string>

#include <Eigen/Core>

#include "estimator/types/rig.h"

namespace omnilivo {

enum class ProjectionStatus {
  kOk,            // in front, inside [border, size-1-border]
  kBehind,        // z < kMinDepth (uv and J not filled)
  kOutsideImage,  // valid projection outside the image bounds (uv and J filled)
  kInvalid,       // non-finite input or beyond the region where the lens model is invertible
};

class CameraModel {
 public:
  /// Points with z below this (metres, or units of the input) are kBehind.
  static constexpr double kMinDepth = 1e-6;

  virtual ~CameraModel() = default;

  int width() const { return calib_.width; }
  int height() const { return calib_.height; }
  const CameraCalib& calib() const { return calib_; }

  /// Projects p_c; fills uv and (if asked) J_uv_p = d uv / d p_c (2x3, analytic).
  virtual ProjectionStatus project(const Eigen::Vector3d& p_c, Eigen::Vector2d* uv,
                                   Eigen::Matrix<double, 2, 3>* J_uv_p = nullptr,
                                   double border = 0.0) const = 0;

  /// Unit bearing (z > 0) of pixel uv; false if undistortion fails to converge or uv lies beyond
  /// the invertible region of the lens model. uv may be outside the image.
  virtual bool unproject(const Eigen::Vector2d& uv, Eigen::Vector3d* bearing_c) const = 0;

  /// uv in [border, width-1-border] x [border, height-1-border].
  bool inImage(const Eigen::Vector2d& uv, double border = 0.0) const;

 protected:
  explicit CameraModel(const CameraCalib& calib) : calib_(calib) {}

  /// Shared tail of project(): status from the image bounds.
  ProjectionStatus boundsStatus(const Eigen::Vector2d& uv, double border) const {
    return inImage(uv, border) ? ProjectionStatus::kOk : ProjectionStatus::kOutsideImage;
  }

 private:
  CameraCalib calib_;
};

/// Builds the model calib.model names. Returns nullptr for an unusable calibration (size or focal
/// length not positive, non-finite parameter); *error (if given) then names the field and value.
std::unique_ptr<CameraModel> makeCameraModel(const CameraCalib& calib,
                                             std::string* error = nullptr);

}  // namespace omnilivo
