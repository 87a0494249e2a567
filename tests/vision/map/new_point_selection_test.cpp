// New-point selection in rounds (estimator/vision/map/new_point_selection.h): scoring the
// candidates once and picking per round among the untried ones gives, round after round, what
// selectNewPoints gives on the candidates not yet tried (with the cells filled so far occupied),
// on random textures, candidate clouds and occupancies.

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "estimator/vision/image/photometric.h"
#include "estimator/vision/image/reference_patch.h"
#include "estimator/vision/map/new_point_selection.h"
#include "tests/vision/photometric_test_util.h"
#include "tests/vision/vision_generators.h"

namespace omnilivo {
namespace {

RC_GTEST_PROP(NewPointSelection, RoundsEqualSelectingAmongTheUntriedCandidates, ()) {
  const CameraCalib calib = photometric_test::smallCalib(CameraModelType::kPinholeRadtan, 90);
  const auto camera = vision_test::makeModelOrFail(calib);
  std::mt19937_64 rng(*rc::gen::arbitrary<uint64_t>());
  cv::Mat raw(calib.height, calib.width, CV_8UC1);
  std::uniform_int_distribution<int> gray(0, 255);
  // Blocky texture (some flat cells score below the threshold, some ties).
  const int block = *vision_test::genInt(1, 6);
  for (int v = 0; v < raw.rows; ++v) {
    for (int u = 0; u < raw.cols; ++u) {
      raw.at<uint8_t>(v, u) =
          static_cast<uint8_t>((gray(rng) / 64) * 64 * ((u / block + v / block) % 2));
    }
  }
  const auto pyramid =
      buildNormalisedPyramid(raw, cv::Mat(raw.size(), CV_32FC1, cv::Scalar(1.0f)), 3);
  RC_ASSERT(pyramid.ok());
  const ImageGrid grid(calib.width, calib.height, *vision_test::genInt(10, 40));
  std::vector<char> occupied(static_cast<size_t>(grid.numCells()), 0);
  for (char& o : occupied) o = std::bernoulli_distribution(0.2)(rng) ? 1 : 0;
  std::vector<PlanePointCandidate> candidates(static_cast<size_t>(*vision_test::genInt(0, 400)));
  std::uniform_real_distribution<double> lateral(-1.2, 1.2), depth(0.5, 4.0);
  for (PlanePointCandidate& c : candidates) {
    const double z = depth(rng);
    c.p_w = Eigen::Vector3d(lateral(rng) * z, lateral(rng) * z, z);  // some behind or outside
    if (std::bernoulli_distribution(0.05)(rng))
      c.p_w.x() = std::numeric_limits<double>::quiet_NaN();
    c.n_w = Eigen::Vector3d::UnitZ();
  }
  const Eigen::Isometry3d T_c_w = Eigen::Isometry3d::Identity();
  const double min_score = *rc::gen::element(0.0, 10.0, 200.0);
  const int patch = 8, levels = 3;

  std::vector<char> occ = occupied;
  const std::vector<ScoredCandidate> scored = scoreNewPointCandidates(
      candidates, *camera, T_c_w, *pyramid, grid, occ, patch, levels, min_score);
  std::vector<char> tried(candidates.size(), 0);
  std::vector<PlanePointCandidate> untried = candidates;  // the reference: tried ones NaN'd
  for (int round = 0; round < 4; ++round) {
    const std::vector<NewPointPick> picks = pickNewPoints(scored, grid, occ, tried);
    const std::vector<NewPointPick> expected =
        selectNewPoints(untried, *camera, T_c_w, *pyramid, grid, occ, patch, levels, min_score);
    RC_ASSERT(picks.size() == expected.size());
    for (size_t i = 0; i < picks.size(); ++i) {
      RC_ASSERT(picks[i].candidate == expected[i].candidate);
      RC_ASSERT(picks[i].uv == expected[i].uv);
      RC_ASSERT(picks[i].score == expected[i].score);
    }
    if (picks.empty()) break;
    for (const NewPointPick& p : picks) {
      tried[static_cast<size_t>(p.candidate)] = 1;
      untried[static_cast<size_t>(p.candidate)].p_w.setConstant(
          std::numeric_limits<double>::quiet_NaN());
      // Some picks take their cell (a point was made), the others leave it to the next round.
      if (std::bernoulli_distribution(0.5)(rng)) occ[static_cast<size_t>(grid.cellOf(p.uv))] = 1;
    }
  }
}

}  // namespace
}  // namespace omnilivo
