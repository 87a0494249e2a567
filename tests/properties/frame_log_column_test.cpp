// frames.csv carries each camera's posterior photometric error (Eq. 19's e, the next frame's
// e(t-1)) as its last column, after every existing column in its place.

#include <cmath>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "estimator/pipeline/frame_log.h"

namespace omnilivo {
namespace {

TEST(FrameLogColumn, PosteriorErrorPerCameraIsTheLastColumn) {
  const std::vector<std::string>& header = frameLogHeader();
  ASSERT_GE(header.size(), 3u);
  EXPECT_EQ(header.back(), "vis_mse_per_cam");
  EXPECT_EQ(header[header.size() - 2], "rot_std_deg");
  EXPECT_EQ(header[header.size() - 7], "sigma_per_cam");

  FrameResult frame;
  frame.stats.vision.mean_sq_per_cam = {12.5, std::numeric_limits<double>::quiet_NaN(), 0.75};
  const std::vector<FrameLogValue> row = frameLogRow(frame, StateLayout(3));
  ASSERT_EQ(row.size(), header.size());
  ASSERT_TRUE(std::holds_alternative<std::string>(row.back()));
  EXPECT_EQ(std::get<std::string>(row.back()), "12.5;nan;0.75");

  frame.stats.vision.mean_sq_per_cam.clear();  // no VIO update this frame
  EXPECT_EQ(std::get<std::string>(frameLogRow(frame, StateLayout(3)).back()), "");
}

}  // namespace
}  // namespace omnilivo
