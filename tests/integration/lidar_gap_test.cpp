// The cameras carry the estimate through a LiDAR dropout (scenes/scenarios/faults/lidar_dropout*
// .yaml: no scan for 1 s or 3 s of the turning walk). The same camera-triggered packets run with
// the vision step (estimator/config/livo_sim.yaml) and without it (LIO only: IMU propagation
// through the gap); the position error against the simulator's truth over the gap frames is
// compared (lidar_gap_run.h). Asserted on a short 320-px cut of the 3-s dropout: the full
// estimator's RMS and max gap error are a fraction of LIO only's, and the gap frames are
// `vision_only`. OMNILIVO_GAP_SEEDS=1,2,3 prints the same figures for both dropouts at the suites'
// CI size (640x480) for those seeds.

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "tests/integration/lidar_gap_run.h"
#include "tests/integration/sim_livo_sequence.h"

namespace omnilivo {
namespace {

using integration::GapError;
using integration::SimLivoOptions;
using integration::SimLivoSequence;

// Full over LIO-only gap error: about three times the ratios the test prints.
constexpr double kRmsRatioBound = 0.4;
constexpr double kMaxRatioBound = 0.3;

struct GapPair {
  GapError full, lio;
};

GapPair runPair(const SimLivoSequence& seq) {
  GapPair p;
  p.full = integration::gapError(integration::runThroughGap(seq, integration::livoSimConfig(true)));
  p.lio = integration::gapError(integration::runThroughGap(seq, integration::livoSimConfig(false)));
  return p;
}

void print(const std::string& label, const GapPair& p) {
  std::printf(
      "  %-34s gap frames %3d (vision_only %3d)  full: max %.4f rms %.4f m  LIO only: max %.4f "
      "rms %.4f m  ratio max %.3f rms %.3f  (pre-gap rms full %.4f, LIO %.4f m)\n",
      label.c_str(), p.full.frames, p.full.vision_only, p.full.max_m, p.full.rms_m, p.lio.max_m,
      p.lio.rms_m, p.full.max_m / p.lio.max_m, p.full.rms_m / p.lio.rms_m, p.full.pre_gap_rms_m,
      p.lio.pre_gap_rms_m);
}

TEST(LidarGap, TheCamerasBoundThePositionErrorOfAThreeSecondDropout) {
  SimLivoOptions options;
  options.duration_s = 7.2;  // the gap is 4-7 s
  options.max_image_width = 320;
  auto seq = SimLivoSequence::create("faults/lidar_dropout_3s", options);
  ASSERT_TRUE(seq.ok()) << seq.error();
  const GapPair p = runPair(**seq);
  print("lidar_dropout_3s 7.2 s 320 px", p);
  ASSERT_TRUE(p.full.ok && p.lio.ok);
  EXPECT_EQ(p.full.frames, p.lio.frames);
  EXPECT_GE(p.full.frames, 29);
  EXPECT_GE(p.full.vision_only, p.full.frames - 1);
  EXPECT_EQ(p.lio.vision_only, 0);
  EXPECT_LT(p.full.rms_m, kRmsRatioBound * p.lio.rms_m);
  EXPECT_LT(p.full.max_m, kMaxRatioBound * p.lio.max_m);
}

TEST(LidarGap, SeedsReport) {
  const char* seeds_env = std::getenv("OMNILIVO_GAP_SEEDS");
  if (seeds_env == nullptr) GTEST_SKIP() << "set OMNILIVO_GAP_SEEDS=1,2,3 to print the table";
  std::vector<uint64_t> seeds;
  std::stringstream in(seeds_env);
  for (std::string s; std::getline(in, s, ',');) seeds.push_back(std::stoull(s));
  struct Case {
    const char* scenario;
    double duration_s;
  };
  for (const Case& c : {Case{"faults/lidar_dropout", 8.0}, Case{"faults/lidar_dropout_3s", 10.0}}) {
    for (uint64_t seed : seeds) {
      SimLivoOptions options;
      options.duration_s = c.duration_s;
      options.max_image_width = 640;
      options.seed = seed;
      auto seq = SimLivoSequence::create(c.scenario, options);
      ASSERT_TRUE(seq.ok()) << seq.error();
      print(std::string(c.scenario) + " seed " + std::to_string(seed), runPair(**seq));
    }
  }
}

}  // namespace
}  // namespace omnilivo
