// The in-process stream drives the estimator directly (runEstimator with the simulator as its
// MeasurementSource, no disk): every point reaches the packet builder and the LIO tracks the
// true trajectory. (The simulator is built in tiny_sequence.cpp: estimator_runner.h cannot be
// included next to sim/ headers, see tiny_sequence.h.)

#include <gtest/gtest.h>

#include "estimator/pipeline/estimator_runner.h"
#include "tests/sim/sequence/tiny_sequence.h"

namespace omnilivo {
namespace {

TEST(SequenceEstimatorSource, LioRunsOnTheInProcessStream) {
  auto tiny = sequence_test::makeTinySource("corridor", 3.0);
  ASSERT_TRUE(tiny->error.empty()) << tiny->error;
  EstimatorConfig config;
  config.vision.enabled = false;
  const RunSummary run = runEstimator(tiny->source, tiny->rig, config);
  EXPECT_EQ(run.packets.points_in, tiny->points);
  EXPECT_GT(tiny->points, 0);
  EXPECT_EQ(run.packets.imu_backwards, 0);
  EXPECT_EQ(run.packets.scans_backwards, 0);
  EXPECT_EQ(run.packets.packets, 30);  // one per scan end (LiDAR-triggered, no cameras)
  ASSERT_FALSE(run.trajectory.empty());
  // The estimator's world is its own (first pose at rest): compare the distance travelled from
  // the first packet (the rig rests for 1 s) to the end, ~1.5 m of corridor walk.
  const double travelled_true = (tiny->p_w_end - tiny->p_w_begin).norm();
  const double travelled_est =
      (run.trajectory.back().T_w_b.translation() - run.trajectory.front().T_w_b.translation())
          .norm();
  EXPECT_GT(travelled_true, 0.5);
  EXPECT_NEAR(travelled_est, travelled_true, 0.1);
}

}  // namespace
}  // namespace omnilivo
