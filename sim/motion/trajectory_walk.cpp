#include "sim/motion/trajectory_walk.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <string>

#include <Eigen/Geometry>

#include "estimator/core/math_constants.h"

namespace omnilivo {
namespace {

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// Cosine step 0 -> 1 on x in [0, 1].
double smooth(double x) { return 0.5 - 0.5 * std::cos(kPi * std::clamp(x, 0.0, 1.0)); }

/// Distance covered by a cosine speed ramp 0 -> v over ramp_s, after tau seconds.
double rampDistance(double tau, double v, double ramp_s) {
  if (ramp_s <= 0.0) return v * tau;
  if (tau < ramp_s) return v * (0.5 * tau - ramp_s / (2.0 * kPi) * std::sin(kPi * tau / ramp_s));
  return v * (0.5 * ramp_s + (tau - ramp_s));
}

/// Polyline with circular fillets, evaluated by arc length: position and tangent heading.
class FilletedPath {
 public:
  FilletedPath(const std::vector<Eigen::Vector2d>& pts, bool closed, double radius)
      : closed_(closed) {
    const size_t n = pts.size();
    const size_t num_edges = closed ? n : n - 1;
    // Corner i lies at pts[i]: fillet tangent points and arc.
    std::vector<Eigen::Vector2d> in_pt(pts), out_pt(pts);
    std::vector<Piece> arcs(n);
    std::vector<bool> has_arc(n, false);
    for (size_t i = 0; i < n; ++i) {
      if (!closed && (i == 0 || i + 1 == n)) continue;
      const Eigen::Vector2d& prev = pts[(i + n - 1) % n];
      const Eigen::Vector2d& next = pts[(i + 1) % n];
      const Eigen::Vector2d d0 = (pts[i] - prev).normalized(), d1 = (next - pts[i]).normalized();
      const double phi = std::atan2(cross(d0, d1), d0.dot(d1));
      if (std::abs(phi) < 1e-6) continue;
      const double max_len = 0.5 * std::min((pts[i] - prev).norm(), (next - pts[i]).norm());
      const double tan_half = std::tan(0.5 * std::abs(phi));
      const double len = std::min(radius * tan_half, max_len);
      const double r = len / tan_half;
      in_pt[i] = pts[i] - len * d0;
      out_pt[i] = pts[i] + len * d1;
      const Eigen::Vector2d normal =
          phi > 0 ? Eigen::Vector2d(-d0.y(), d0.x()) : Eigen::Vector2d(d0.y(), -d0.x());
      Piece arc;
      arc.is_arc = true;
      arc.center = in_pt[i] + r * normal;
      arc.radius = r;
      arc.angle0 = std::atan2(in_pt[i].y() - arc.center.y(), in_pt[i].x() - arc.center.x());
      arc.sweep = phi;
      arc.length = r * std::abs(phi);
      arcs[i] = arc;
      has_arc[i] = true;
    }
    for (size_t e = 0; e < num_edges; ++e) {
      const size_t j = (e + 1) % n;
      Piece line;
      line.a = out_pt[e];
      line.b = in_pt[j];
      line.length = (line.b - line.a).norm();
      if (line.length > 1e-9) add(line);
      if (has_arc[j]) add(arcs[j]);
    }
  }

  double length() const { return pieces_.empty() ? 0.0 : start_s_.back() + pieces_.back().length; }

  /// Position and heading at arc length s (wrapped for closed paths, clamped for open ones).
  void at(double s, Eigen::Vector2d* p, double* heading) const {
    const double L = length();
    s = closed_ ? s - L * std::floor(s / L) : std::clamp(s, 0.0, L);
    size_t k = static_cast<size_t>(std::upper_bound(start_s_.begin(), start_s_.end(), s) -
                                   start_s_.begin());
    k = k == 0 ? 0 : k - 1;
    const Piece& q = pieces_[k];
    const double x = std::clamp((s - start_s_[k]) / q.length, 0.0, 1.0);
    if (!q.is_arc) {
      *p = q.a + x * (q.b - q.a);
      *heading = std::atan2(q.b.y() - q.a.y(), q.b.x() - q.a.x());
    } else {
      const double ang = q.angle0 + x * q.sweep;
      *p = q.center + q.radius * Eigen::Vector2d(std::cos(ang), std::sin(ang));
      *heading = ang + (q.sweep > 0 ? 0.5 * kPi : -0.5 * kPi);
    }
  }

 private:
  struct Piece {
    bool is_arc = false;
    Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();
    Eigen::Vector2d center = Eigen::Vector2d::Zero();
    double radius = 0.0, angle0 = 0.0, sweep = 0.0, length = 0.0;
  };
  void add(const Piece& p) {
    start_s_.push_back(length());
    pieces_.push_back(p);
  }
  bool closed_;
  std::vector<Piece> pieces_;
  std::vector<double> start_s_;
};

/// Where on the path the walker is at time t (after the static start), and its heading offset
/// from the path tangent (0 forward, pi on the way back, in between while turning on the spot).
struct WalkPhase {
  double s = 0.0;
  double speed_fraction = 0.0;  // |ds/dt| / speed
  double heading_offset = 0.0;
};

WalkPhase phaseAt(double tau, const WalkParams& w, double L) {
  WalkPhase ph;
  const double v = w.speed_mps;
  if (tau <= 0.0) return ph;
  const double ramp = w.ramp_s;
  if (w.closed) {
    ph.s = rampDistance(tau, v, ramp);
    ph.speed_fraction = tau < ramp ? smooth(tau / ramp) : 1.0;
    return ph;
  }
  const double leg_s = L / v + ramp;
  const double turn_s = 180.0 / w.end_turn_rate_dps;
  const double cycle = leg_s + turn_s;
  const double k = std::floor(tau / cycle);
  const double r = tau - k * cycle;
  const bool backward = static_cast<int64_t>(k) % 2 == 1;
  double along = 0.0;  // distance from the leg's start
  if (r < leg_s) {
    const double half = 0.5 * leg_s;
    along = r <= half ? rampDistance(r, v, ramp) : L - rampDistance(leg_s - r, v, ramp);
    const double edge = std::min(r, leg_s - r);
    ph.speed_fraction = edge < ramp ? smooth(edge / ramp) : 1.0;
    ph.heading_offset = k * kPi;
  } else {
    along = L;
    ph.heading_offset = k * kPi + kPi * smooth((r - leg_s) / turn_s);
  }
  ph.s = backward ? L - along : along;
  return ph;
}

double turnOffset(double t_walk, const WalkTurns& turns) {
  if (turns.angle_deg == 0.0 || t_walk <= 0.0) return 0.0;
  static constexpr std::array<double, 4> kSigns = {1.0, -1.0, -1.0, 1.0};
  const double a = turns.angle_deg * kDegToRad;
  const int64_t started = static_cast<int64_t>(std::floor(t_walk / turns.interval_s)) + 1;
  // Completed groups of four turns return to zero; sum the remaining ones.
  double offset = 0.0;
  for (int64_t k = (started - 1) / 4 * 4; k < started; ++k) {
    const double x = (t_walk - static_cast<double>(k) * turns.interval_s) / turns.duration_s;
    offset += kSigns[k % 4] * a * smooth(x);
  }
  return offset;
}

struct Sinusoids {
  std::array<double, 3> amp{}, freq{}, phase{};
  double operator()(double t) const {
    double s = 0.0;
    for (int i = 0; i < 3; ++i) s += amp[i] * std::sin(2.0 * kPi * freq[i] * t + phase[i]);
    return s;
  }
};

std::string paramError(const std::string& name, double value, const std::string& need) {
  return "GenerateWalk: " + name + " = " + std::to_string(value) + ": " + need;
}

}  // namespace

Result<std::vector<Waypoint>> generateWalk(const WalkParams& w, double duration_s, uint64_t seed) {
  if (w.path_xy.size() < 2) {
    return Error{"GenerateWalk: path needs >= 2 points, got " + std::to_string(w.path_xy.size())};
  }
  for (size_t i = 1; i < w.path_xy.size(); ++i) {
    if ((w.path_xy[i] - w.path_xy[i - 1]).norm() < 1e-6 || !w.path_xy[i].allFinite()) {
      return Error{"GenerateWalk: path point " + std::to_string(i) +
                   " repeats the previous one or is not finite"};
    }
  }
  if (!(duration_s > 0.0)) return Error{paramError("duration_s", duration_s, "must be > 0")};
  if (!(w.speed_mps > 0.0)) return Error{paramError("speed_mps", w.speed_mps, "must be > 0")};
  if (!(w.sample_dt_s > 0.0)) {
    return Error{paramError("sample_dt_s", w.sample_dt_s, "must be > 0")};
  }
  if (!(w.ramp_s >= 0.0)) return Error{paramError("ramp_s", w.ramp_s, "must be >= 0")};
  if (!(w.static_start_s >= 0.0)) {
    return Error{paramError("static_start_s", w.static_start_s, "must be >= 0")};
  }
  if (!(w.corner_radius_m > 0.0)) {
    return Error{paramError("corner_radius_m", w.corner_radius_m, "must be > 0")};
  }
  if (!w.closed && !(w.end_turn_rate_dps > 0.0)) {
    return Error{paramError("end_turn_rate_dps", w.end_turn_rate_dps, "must be > 0")};
  }
  if (w.turns.angle_deg != 0.0 &&
      !(w.turns.duration_s > 0.0 && w.turns.interval_s >= w.turns.duration_s)) {
    return Error{paramError("turns.interval_s", w.turns.interval_s,
                            "needs turns.duration_s > 0 and interval_s >= duration_s")};
  }
  if (!(w.shake.freq_max_hz >= w.shake.freq_min_hz && w.shake.freq_min_hz > 0.0)) {
    return Error{paramError("shake.freq_min_hz", w.shake.freq_min_hz,
                            "needs 0 < freq_min_hz <= freq_max_hz")};
  }
  const FilletedPath path(w.path_xy, w.closed, w.corner_radius_m);
  const double L = path.length();
  if (!w.closed && L < w.speed_mps * w.ramp_s) {
    return Error{paramError("ramp_s", w.ramp_s,
                            "the open path (" + std::to_string(L) +
                                " m) is shorter than speed * ramp_s; shorten the ramp")};
  }

  // Shake: x y z roll pitch yaw, one seeded generator for this trajectory.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> freq(w.shake.freq_min_hz, w.shake.freq_max_hz);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  std::uniform_real_distribution<double> weight(0.5, 1.0);
  std::array<Sinusoids, 6> shake;
  for (int c = 0; c < 6; ++c) {
    const double peak = c < 3 ? w.shake.pos_m : w.shake.rot_deg * kDegToRad;
    double total = 0.0;
    for (int i = 0; i < 3; ++i) {
      shake[c].freq[i] = freq(rng);
      shake[c].phase[i] = phase(rng);
      shake[c].amp[i] = weight(rng);
      total += shake[c].amp[i];
    }
    for (int i = 0; i < 3; ++i) shake[c].amp[i] *= peak / total;
  }

  const size_t num = static_cast<size_t>(std::ceil(duration_s / w.sample_dt_s - 1e-9)) + 1;
  std::vector<Waypoint> out;
  out.reserve(num);
  double prev_yaw = 0.0;
  for (size_t i = 0; i < num; ++i) {
    const double t = static_cast<double>(i) * w.sample_dt_s;
    const double tau = t - w.static_start_s;
    const WalkPhase ph = phaseAt(tau, w, L);
    Eigen::Vector2d xy;
    double heading = 0.0;
    path.at(ph.s, &xy, &heading);
    const double envelope = w.ramp_s > 0.0 ? smooth(tau / w.ramp_s) : (tau > 0.0 ? 1.0 : 0.0);
    Eigen::Vector3d p(xy.x(), xy.y(), w.height_m);
    for (int c = 0; c < 3; ++c) p[c] += envelope * shake[c](t);
    p.z() += ph.speed_fraction * w.shake.bob_m * std::sin(2.0 * kPi * w.shake.step_hz * t);
    double yaw =
        heading + ph.heading_offset + turnOffset(tau - w.ramp_s, w.turns) + envelope * shake[5](t);
    if (i > 0) yaw -= 2.0 * kPi * std::round((yaw - prev_yaw) / (2.0 * kPi));
    prev_yaw = yaw;
    const double pitch = w.pitch_deg * kDegToRad + envelope * shake[4](t);
    const double roll = envelope * shake[3](t);
    out.push_back(waypointFromYpr(t, p, yaw, pitch, roll));
  }
  return out;
}

}  // namespace omnilivo
