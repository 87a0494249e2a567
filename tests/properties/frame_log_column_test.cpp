// frames.csv carries each camera's posterior photometric error (Eq. 19's e, the next frame's
// e(t-1)) after the posterior std columns, then the memory breakdown.

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/pipeline/frame_log.h"

namespace omnilivo {
namespace {

/// Index of a named column; header.size() when it is missing.
size_t columnOf(const std::vector<std::string>& header, const std::string& name) {
  return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
}

TEST(FrameLogColumn, PosteriorErrorPerCameraFollowsTheStdColumns) {
  const std::vector<std::string>& header = frameLogHeader();
  const size_t mse = columnOf(header, "vis_mse_per_cam");
  ASSERT_LT(mse, header.size());
  EXPECT_EQ(header[mse - 1], "rot_std_deg");
  EXPECT_EQ(header[mse - 6], "sigma_per_cam");

  FrameResult frame;
  frame.stats.vision.mean_sq_per_cam = {12.5, std::numeric_limits<double>::quiet_NaN(), 0.75};
  const std::vector<FrameLogValue> row = frameLogRow(frame, StateLayout(3));
  ASSERT_EQ(row.size(), header.size());
  ASSERT_TRUE(std::holds_alternative<std::string>(row[mse]));
  EXPECT_EQ(std::get<std::string>(row[mse]), "12.5;nan;0.75");

  frame.stats.vision.mean_sq_per_cam.clear();  // no VIO update this frame
  EXPECT_EQ(std::get<std::string>(frameLogRow(frame, StateLayout(3))[mse]), "");
}

// The memory columns come after it: resident set and structure sizes in MiB, counts as integers.
TEST(FrameLogColumn, MemoryColumnsCarryTheRunnersBreakdown) {
  const std::vector<std::string>& header = frameLogHeader();
  FrameResult frame;
  frame.stats.memory.rss_bytes = 3 * 1024 * 1024;
  frame.stats.memory.visual_map_bytes = 5 * 1024 * 1024 / 2;
  frame.stats.memory.visual_observations = 42;
  frame.stats.vision.points_evicted = 7;
  const std::vector<FrameLogValue> row = frameLogRow(frame, StateLayout(3));
  ASSERT_EQ(row.size(), header.size());
  EXPECT_GT(columnOf(header, "rss_mb"), columnOf(header, "vis_mse_per_cam"));
  EXPECT_EQ(std::get<double>(row[columnOf(header, "rss_mb")]), 3.0);
  EXPECT_EQ(std::get<double>(row[columnOf(header, "visual_map_mb")]), 2.5);
  EXPECT_EQ(std::get<int64_t>(row[columnOf(header, "visual_observations")]), 42);
  EXPECT_EQ(std::get<int64_t>(row[columnOf(header, "vis_points_evicted")]), 7);
  frame.stats.memory.rss_bytes = -1;  // unknown
  EXPECT_TRUE(
      std::isnan(std::get<double>(frameLogRow(frame, StateLayout(3))[columnOf(header, "rss_mb")])));
}

}  // namespace
}  // namespace omnilivo
