// The VIO update's stacked Jacobian on rendered frames (photometric_residual.h, Eq. 9, 10, 10b):
// visual points are placed by the scene's ray caster at textured pixels of one rendered trigger
// (their reference observations taken from its images, Eq. 18), tracked at a trigger 0.4-0.5 s
// later in every camera that sees them (intra-camera rows in the reference camera, Cross-View
// rows in the others), at the TRUE state (truth pose, tau_c = 1 / t_c of the camera truth). The
// rows of all tracks stacked as the update stacks them (width 6 + N_c: rot, pos, one tau per
// camera) equal central differences of the stacked residual recomputed on the same rendered
// pyramids at x [+] h e_k, column by column, on every pyramid level, with the preset's reference
// tau rules and with the state's tau for both cameras (Eq. 10b's d r / d tau_i column). Rows with
// a sample within kEdgePx of a bilinear cell edge are left out (the interpolant's derivative
// jumps there, so a difference straddling it is meaningless).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <rapidcheck.h>

#include "estimator/io/estimator_config_yaml.h"
#include "tests/drawn/drawn_check.h"
#include "tests/drawn/drawn_frames.h"
#include "tests/drawn/drawn_gen.h"
#include "tests/drawn/drawn_patches.h"

namespace omnilivo::drawn {
namespace rendered_vio {
namespace {

constexpr double kStep = 1e-6;          // rad, m, and tau units
constexpr double kEdgePx = 2e-3;        // level-L pixels
constexpr int kMaxTracksPerLevel = 60;  // spread over the tracks found
// Relative error sqrt(sum (num - an)^2 / sum an^2) of any column over the checked rows
// (measured: up to 1.6e-8 over 12 drawn cases, the central difference's round-off on r ~ 100).
constexpr double kMaxColumnError = 5e-8;
// A column the rows do not involve (another camera's tau) has |numeric| below this.
constexpr double kZeroColumn = 1e-6;

double distanceToCellEdge(const Eigen::Vector2d& uv) {
  const auto frac = [](double a) { return std::abs(a - std::round(a)); };
  return std::min(frac(uv.x()), frac(uv.y()));
}

std::string columnName(int col) {
  static const char* kNames[] = {"rot x", "rot y", "rot z", "pos x", "pos y", "pos z"};
  return col < 6 ? kNames[col] : "tau " + std::to_string(col - 6);
}

/// The worst column of one stacked check.
struct StackCheck {
  int tracks = 0, cross_view = 0, dropped = 0, rows_checked = 0, rows_skipped = 0;
  double worst = 0.0;
  int worst_col = -1;
  double worst_zero = 0.0;  // largest |numeric| in an uninvolved column
};

/// Stacks the tracks' rows at x and their central differences, column by column.
StackCheck checkStack(const RenderedPatches& patches, const std::vector<RenderedTrack>& tracks,
                      const RenderedTrigger& cur, int level, bool state_tau) {
  StackCheck out;
  const int n_cam = patches.numCameras();
  const StateLayout layout(n_cam);
  const std::vector<StateBlock> blocks = photometricBlocks(layout);
  const int width = 6 + n_cam;
  Eigen::VectorXd num_sq = Eigen::VectorXd::Zero(width), err_sq = Eigen::VectorXd::Zero(width);
  Eigen::VectorXd an_sq = Eigen::VectorXd::Zero(width), num_max = Eigen::VectorXd::Zero(width);
  PhotometricRows rows, plus, minus;
  for (const RenderedTrack& t : tracks) {
    ResidualOptions options = patches.residualOptions(t.kind, level);
    if (state_tau) options.reference_tau = ResidualOptions::ReferenceTau::kState;
    if (patches.residual(t, cur, cur.truth, options, &rows) != ResidualStatus::kOk) {
      ++out.dropped;
      continue;
    }
    const int n = rows.rows();
    Eigen::MatrixXd H_num(n, width);
    bool ok = true;
    int col = 0;
    for (const StateBlock& b : blocks) {
      for (int e = 0; e < b.size && ok; ++e, ++col) {
        Eigen::VectorXd dx = Eigen::VectorXd::Zero(layout.dim());
        dx(b.offset + e) = kStep;
        ok = patches.residual(t, cur, boxplus(cur.truth, dx, layout), options, &plus) ==
                 ResidualStatus::kOk &&
             patches.residual(t, cur, boxplus(cur.truth, -dx, layout), options, &minus) ==
                 ResidualStatus::kOk;
        if (ok) H_num.col(col) = (plus.r - minus.r) / (2.0 * kStep);
      }
    }
    if (!ok) {
      ++out.dropped;
      continue;
    }
    ++out.tracks;
    out.cross_view += t.kind == ResidualKind::kCrossView ? 1 : 0;
    for (int k = 0; k < n; ++k) {
      if (distanceToCellEdge(rows.current_uv[static_cast<size_t>(k)]) < kEdgePx ||
          distanceToCellEdge(rows.reference_uv[static_cast<size_t>(k)]) < kEdgePx) {
        ++out.rows_skipped;
        continue;
      }
      ++out.rows_checked;
      const Eigen::RowVectorXd h_an = photometricRow(rows, k, n_cam);
      for (int j = 0; j < width; ++j) {
        err_sq(j) += std::pow(H_num(k, j) - h_an(j), 2);
        an_sq(j) += h_an(j) * h_an(j);
        num_sq(j) += H_num(k, j) * H_num(k, j);
        num_max(j) = std::max(num_max(j), std::abs(H_num(k, j)));
      }
    }
  }
  for (int j = 0; j < width; ++j) {
    if (an_sq(j) == 0.0) {
      out.worst_zero = std::max(out.worst_zero, num_max(j));
      continue;
    }
    const double rel = std::sqrt(err_sq(j) / an_sq(j));
    if (rel >= out.worst) {
      out.worst = rel;
      out.worst_col = j;
    }
  }
  return out;
}

DRAWN_PROP(RenderedJacobian, VioStackEqualsCentralDifferences, kDefaultDrawnCases) {
  DrawnParams params;
  params.bases = kTrackingBases;
  const DrawnCase c = *genDrawnCase(params);
  Result<EstimatorConfig> config = loadEstimatorConfig(presetPath(c.run));
  RC_ASSERT(config.ok());
  const double walk_s = c.scenario.trajectory.walk.static_start_s;
  const DrawnFrames frames = simulateFrames(c.scenario, c.run, walk_s + 0.5);
  RC_ASSERT(frames.ok());
  Result<RenderedPatches> patches = RenderedPatches::create(frames, config->vision);
  RC_ASSERT(patches.ok());
  const std::vector<int64_t> triggers = frames.triggers();
  auto ref_it = std::find_if(triggers.begin(), triggers.end(),
                             [&](int64_t t) { return frames.seconds(t) >= walk_s - 1e-9; });
  RC_ASSERT(ref_it != triggers.end());
  RC_ASSERT(frames.seconds(triggers.back()) - frames.seconds(*ref_it) >= 0.35);
  const RenderedTrigger ref = patches->trigger(*ref_it);
  const RenderedTrigger cur = patches->trigger(triggers.back());
  const RenderedPatchOptions options;
  const std::vector<RenderedPoint> points = patches->referencePoints(ref, options);
  std::printf("[ rendered ] %s\n  %zu points; simulated in %.1f s; step %.0e\n",
              describe(c).c_str(), points.size(), frames.wall_s, kStep);
  int total_tracks = 0;
  for (int level = 0; level < config->vision.point.pyramid_levels; ++level) {
    std::vector<RenderedTrack> all = patches->tracks(points, cur, level, options);
    std::vector<RenderedTrack> tracks;
    const size_t stride = std::max<size_t>(1, all.size() / kMaxTracksPerLevel);
    for (size_t i = 0; i < all.size(); i += stride) tracks.push_back(all[i]);
    for (const bool state_tau : {false, true}) {
      const StackCheck s = checkStack(*patches, tracks, cur, level, state_tau);
      total_tracks += s.tracks;
      std::printf(
          "  level %d, %s tau: %d tracks (%d Cross-View, %d dropped), %d rows checked, %d "
          "skipped; worst column %s relative error %.2e (at most %.0e), uninvolved columns "
          "|d r| <= %.1e\n",
          level, state_tau ? "state" : "preset's", s.tracks, s.cross_view, s.dropped,
          s.rows_checked, s.rows_skipped, s.worst_col < 0 ? "-" : columnName(s.worst_col).c_str(),
          s.worst, kMaxColumnError, s.worst_zero);
      std::fflush(stdout);
      if (s.worst > kMaxColumnError) {
        RC_FAIL("level " + std::to_string(level) + ": column " + columnName(s.worst_col) +
                " differs from central differences by " + std::to_string(s.worst) + " relative");
      }
      RC_ASSERT(s.worst_zero <= kZeroColumn);
    }
  }
  RC_ASSERT(total_tracks > 0);
}

}  // namespace
}  // namespace rendered_vio
}  // namespace omnilivo::drawn
