// The tunnel (scenes/scenarios/tunnel.yaml): four planes of constant cross-section whose ends lie
// beyond the LiDAR's range, so point-to-plane registration cannot observe the motion along the
// axis x; the walls are textured. On a 320-px cut the same camera-triggered packets run with the
// vision step and without it (lidar_gap_run.h), and the SE(3)-aligned position error against the
// simulator's truth is split by axis: LIO only drifts along x with the IMU, the cameras bound it.
// Asserted: the full estimator's RMS error along x is a fraction of LIO only's, and across the
// axis both stay small.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "tests/integration/lidar_gap_run.h"
#include "tests/integration/sim_livo_sequence.h"
#include "validation/metrics/alignment.h"

namespace omnilivo {
namespace {

using integration::GapFrame;
using integration::SimLivoOptions;
using integration::SimLivoSequence;

// Full over LIO-only RMS error along the axis: about three times the ratio the test prints.
constexpr double kAxisRatioBound = 0.5;
// Across the axis the LiDAR observes the pose: both variants stay within this.
constexpr double kAcrossAxisRmsM = 0.003;

/// RMS per world axis of the SE(3)-aligned positions of the frames with a pose.
Eigen::Vector3d axisRms(const std::vector<GapFrame>& frames) {
  std::vector<Eigen::Vector3d> p_est, p_true;
  for (const GapFrame& f : frames) {
    if (!f.has_state || !hasPose(f.outcome)) continue;
    p_est.push_back(f.p_est);
    p_true.push_back(f.p_true);
  }
  const Result<SimilarityTransform> S = alignUmeyama(p_est, p_true, /*with_scale=*/false);
  EXPECT_TRUE(S.ok()) << S.error();
  if (!S.ok()) return Eigen::Vector3d::Constant(NAN);
  Eigen::Vector3d sum_sq = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p_est.size(); ++i) {
    sum_sq += (S->apply(p_est[i]) - p_true[i]).cwiseAbs2();
  }
  return (sum_sq / static_cast<double>(p_est.size())).cwiseSqrt();
}

TEST(Tunnel, TheCamerasBoundTheDriftAlongTheDegenerateAxis) {
  SimLivoOptions options;
  options.duration_s = 8.0;
  options.max_image_width = 320;
  auto seq = SimLivoSequence::create("tunnel", options);
  ASSERT_TRUE(seq.ok()) << seq.error();
  const Eigen::Vector3d full =
      axisRms(integration::runThroughGap(**seq, integration::livoSimConfig(true)));
  const Eigen::Vector3d lio =
      axisRms(integration::runThroughGap(**seq, integration::livoSimConfig(false)));
  std::printf(
      "  tunnel 8 s 320 px, RMS per axis (x = tunnel axis): full x %.4f y %.4f z %.4f m, "
      "LIO only x %.4f y %.4f z %.4f m, ratio along x %.3f\n",
      full.x(), full.y(), full.z(), lio.x(), lio.y(), lio.z(), full.x() / lio.x());
  EXPECT_LT(full.x(), kAxisRatioBound * lio.x());
  EXPECT_LT(full.tail<2>().norm(), kAcrossAxisRmsM);
  EXPECT_LT(lio.tail<2>().norm(), kAcrossAxisRmsM);
}

}  // namespace
}  // namespace omnilivo
