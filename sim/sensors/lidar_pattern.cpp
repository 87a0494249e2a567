#include "sim/sensors/lidar_pattern.h"
#include "estimator/core/math_constants.h"

#include <cmath>

namespace omnilivo {
namespace {

double frac(double x) { return x - std::floor(x); }
double triangle(double x) { return 1.0 - std::abs(2.0 * frac(x) - 1.0); }

bool finitePositive(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

Eigen::Vector3f lidarDirection(double azimuth_rad, double elevation_rad) {
  const double ce = std::cos(elevation_rad);
  return Eigen::Vector3d(ce * std::cos(azimuth_rad), ce * std::sin(azimuth_rad),
                         std::sin(elevation_rad))
      .cast<float>();
}

// ---- Mid360Pattern --------------------------------------------------------------------------

Result<std::unique_ptr<Mid360Pattern>> Mid360Pattern::create(const Mid360PatternConfig& c) {
  if (!finitePositive(c.points_per_second) || !finitePositive(c.frame_rate_hz)) {
    return Error{"mid360 pattern: points_per_second and frame_rate_hz must be > 0"};
  }
  if (c.points_per_second > 1e9 || c.points_per_second < c.frame_rate_hz) {
    return Error{"mid360 pattern: points_per_second must be in [frame_rate_hz, 1e9]"};
  }
  if (!(c.elevation_min_deg < c.elevation_max_deg) || c.elevation_min_deg < -90 ||
      c.elevation_max_deg > 90) {
    return Error{"mid360 pattern: need -90 <= elevation_min_deg < elevation_max_deg <= 90"};
  }
  if (c.lines < 1 || c.lines > 255) return Error{"mid360 pattern: lines must be in [1, 255]"};
  if (!std::isfinite(c.azimuth_rate_hz) || !std::isfinite(c.elevation_rate_hz)) {
    return Error{"mid360 pattern: azimuth_rate_hz and elevation_rate_hz must be finite"};
  }
  return std::unique_ptr<Mid360Pattern>(new Mid360Pattern(c));
}

Mid360Pattern::Mid360Pattern(const Mid360PatternConfig& config) : config_(config) {
  period_ns_ = std::llround(1e9 / config_.frame_rate_hz);
  dt_ns_ = std::max<int64_t>(1, std::llround(1e9 / config_.points_per_second));
}

std::vector<LidarRay> Mid360Pattern::frameRays(int64_t frame_index) const {
  const int64_t n = (period_ns_ + dt_ns_ - 1) / dt_ns_;  // i * dt < period
  const double el_min = config_.elevation_min_deg * kDegToRad;
  const double el_span = (config_.elevation_max_deg - config_.elevation_min_deg) * kDegToRad;
  const int L = config_.lines;
  // Phases at the frame start, reduced mod 1 in integer-safe steps so that long runs keep
  // full precision: frac(f * (k T + i dt)) = frac(frac(f k T) + f i dt).
  const double frame_s = static_cast<double>(period_ns_) * 1e-9;
  const double az0 = frac(config_.azimuth_rate_hz * frame_s * static_cast<double>(frame_index));
  const double el0 = frac(config_.elevation_rate_hz * frame_s * static_cast<double>(frame_index));
  std::vector<LidarRay> rays(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const double t_s = static_cast<double>(i * dt_ns_) * 1e-9;
    const int l = static_cast<int>(i % L);
    const double az = 2.0 * M_PI * frac(az0 + config_.azimuth_rate_hz * t_s);
    const double el =
        el_min + el_span * triangle(el0 + config_.elevation_rate_hz * t_s + double(l) / L);
    LidarRay& r = rays[static_cast<size_t>(i)];
    r.t_offset_ns = i * dt_ns_;
    r.dir_l = lidarDirection(az, el);
    r.ring = static_cast<uint8_t>(l);
  }
  return rays;
}

// ---- SpinningPattern ------------------------------------------------------------------------

Result<std::unique_ptr<SpinningPattern>> SpinningPattern::create(const SpinningPatternConfig& c) {
  if (c.rings < 1 || c.rings > 256) return Error{"spinning pattern: rings must be in [1, 256]"};
  if (c.columns_per_rev < 1 || c.columns_per_rev > 1 << 16) {
    return Error{"spinning pattern: columns_per_rev must be in [1, 65536]"};
  }
  if (!finitePositive(c.rotation_hz)) return Error{"spinning pattern: rotation_hz must be > 0"};
  if (!c.ring_elevations_deg.empty()) {
    if (static_cast<int>(c.ring_elevations_deg.size()) != c.rings) {
      return Error{"spinning pattern: ring_elevations_deg has " +
                   std::to_string(c.ring_elevations_deg.size()) +
                   " entries, rings = " + std::to_string(c.rings)};
    }
    for (double e : c.ring_elevations_deg) {
      if (!std::isfinite(e) || std::abs(e) > 90) {
        return Error{"spinning pattern: ring elevation " + std::to_string(e) + " deg"};
      }
    }
  } else if (!(c.elevation_min_deg <= c.elevation_max_deg) || c.elevation_min_deg < -90 ||
             c.elevation_max_deg > 90) {
    return Error{"spinning pattern: need -90 <= elevation_min_deg <= elevation_max_deg <= 90"};
  }
  const int64_t period_ns = std::llround(1e9 / c.rotation_hz);
  const int64_t column_ns = period_ns / c.columns_per_rev;
  if (c.ring_stagger_ns < 0 ||
      c.ring_stagger_ns * (c.rings - 1) >= std::max<int64_t>(column_ns, 1)) {
    return Error{"spinning pattern: ring_stagger_ns * (rings - 1) must be < the column time " +
                 std::to_string(column_ns) + " ns (points must stay time-ordered)"};
  }
  return std::unique_ptr<SpinningPattern>(new SpinningPattern(c));
}

SpinningPattern::SpinningPattern(const SpinningPatternConfig& config) : config_(config) {
  period_ns_ = std::llround(1e9 / config_.rotation_hz);
  for (int r = 0; r < config_.rings; ++r) {
    double e_deg;
    if (!config_.ring_elevations_deg.empty()) {
      e_deg = config_.ring_elevations_deg[static_cast<size_t>(r)];
    } else if (config_.rings == 1) {
      e_deg = 0.5 * (config_.elevation_min_deg + config_.elevation_max_deg);
    } else {
      e_deg = config_.elevation_min_deg +
              (config_.elevation_max_deg - config_.elevation_min_deg) * r / (config_.rings - 1);
    }
    elevations_rad_.push_back(e_deg * kDegToRad);
  }
}

std::vector<LidarRay> SpinningPattern::frameRays(int64_t /*frame_index*/) const {
  const int C = config_.columns_per_rev;
  std::vector<LidarRay> rays;
  rays.reserve(static_cast<size_t>(C) * elevations_rad_.size());
  for (int c = 0; c < C; ++c) {
    const int64_t t_col = period_ns_ * c / C;
    const double az = 2.0 * M_PI * c / C;
    for (size_t r = 0; r < elevations_rad_.size(); ++r) {
      LidarRay ray;
      ray.t_offset_ns = t_col + static_cast<int64_t>(r) * config_.ring_stagger_ns;
      ray.dir_l = lidarDirection(az, elevations_rad_[r]);
      ray.ring = static_cast<uint8_t>(r);
      rays.push_back(ray);
    }
  }
  return rays;
}

}  // namespace omnilivo
