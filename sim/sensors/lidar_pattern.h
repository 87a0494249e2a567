#pragma once
// LiDAR scan patterns: which direction (in the LiDAR frame L: x forward, y left, z up) each ray
// of frame k fires in, and when (t_offset_ns from the frame start, sorted, in [0, period)).
//
// Mid360Pattern: a Livox-MID360-like non-repetitive pattern, 360 deg azimuth x [-7, 52] deg
// elevation, ~200k points/s, 10 Hz frames, L laser lines (default 4). Ray i of frame k fires at
// the sensor time tau = k * T + i * dt (dt = 1 / points_per_second) on line l = i mod L with
//   azimuth   phi   = 2 pi * frac(f_az * tau)
//   elevation theta = theta_min + (theta_max - theta_min) * tri(f_el * tau + l / L)
//   tri(x) = 1 - |2 frac(x) - 1|  (a triangle wave in [0, 1], so elevations are uniform)
// i.e. a Lissajous figure in (phi, theta). f_az = 10 sqrt(3) rev/s and f_el = 400 sqrt(2) sweeps/s
// are irrational multiples of the frame rate, so the phases at frame starts (f * k * T mod 1)
// never repeat: every frame traces a different path and the union over frames keeps filling the
// field of view, like Livox's non-repetitive scanning. With the defaults one frame covers
// 1.73 revolutions and its zig-zag passes are ~1.4 deg apart in azimuth with ~1.4 deg elevation
// steps per line (chosen so that the two spacings are equal).
//
// SpinningPattern: an N-ring mechanical LiDAR (Ouster/Hesai/Velodyne-like): `columns_per_rev`
// columns per revolution at `rotation_hz`; column c fires at t = c * T / C (+ ring * stagger) at
// azimuth 2 pi c / C; ring r's elevation is uniform in [min, max] (ring 0 lowest) unless given.
// The same directions repeat every frame, as on the real sensors.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimator/core/status.h"

namespace omnilivo {

struct LidarRay {
  int64_t t_offset_ns = 0;                           // from the frame start
  Eigen::Vector3f dir_l = Eigen::Vector3f::UnitX();  // unit length
  uint8_t ring = 0;                                  // laser line (MID360) or ring (spinning)
};

class ScanPattern {
 public:
  virtual ~ScanPattern() = default;
  virtual int64_t frame_period_ns() const = 0;
  /// Rays of frame `frame_index` (>= 0), sorted by t_offset_ns, all in [0, frame_period_ns()).
  virtual std::vector<LidarRay> frameRays(int64_t frame_index) const = 0;
  virtual std::string name() const = 0;
};

/// Unit direction in L from azimuth (about +z, from +x) and elevation (from the xy plane).
Eigen::Vector3f lidarDirection(double azimuth_rad, double elevation_rad);

struct Mid360PatternConfig {
  double points_per_second = 200000.0;
  double frame_rate_hz = 10.0;
  double elevation_min_deg = -7.0;
  double elevation_max_deg = 52.0;
  int lines = 4;
  double azimuth_rate_hz = 17.320508075688775;    // 10 sqrt(3) revolutions per second
  double elevation_rate_hz = 565.68542494923806;  // 400 sqrt(2) triangle periods per second
};

class Mid360Pattern : public ScanPattern {
 public:
  static Result<std::unique_ptr<Mid360Pattern>> create(const Mid360PatternConfig& config);
  int64_t frame_period_ns() const override { return period_ns_; }
  std::vector<LidarRay> frameRays(int64_t frame_index) const override;
  std::string name() const override { return "mid360"; }
  int64_t point_interval_ns() const { return dt_ns_; }

 private:
  explicit Mid360Pattern(const Mid360PatternConfig& config);
  Mid360PatternConfig config_;
  int64_t period_ns_ = 0;
  int64_t dt_ns_ = 0;
};

struct SpinningPatternConfig {
  int rings = 32;
  double elevation_min_deg = -22.5;
  double elevation_max_deg = 22.5;
  std::vector<double> ring_elevations_deg;  // if non-empty: one per ring, overrides min/max
  int columns_per_rev = 1024;
  double rotation_hz = 10.0;
  int64_t ring_stagger_ns = 0;  // firing delay between consecutive rings of one column
};

class SpinningPattern : public ScanPattern {
 public:
  static Result<std::unique_ptr<SpinningPattern>> create(const SpinningPatternConfig& config);
  int64_t frame_period_ns() const override { return period_ns_; }
  std::vector<LidarRay> frameRays(int64_t frame_index) const override;
  std::string name() const override { return "spinning"; }
  const std::vector<double>& ring_elevations_rad() const { return elevations_rad_; }

 private:
  explicit SpinningPattern(const SpinningPatternConfig& config);
  SpinningPatternConfig config_;
  int64_t period_ns_ = 0;
  std::vector<double> elevations_rad_;
};

}  // namespace omnilivo
