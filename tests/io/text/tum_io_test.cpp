// TUM trajectory reading/writing (estimator/io/tum.h): round trips, exact stamps, and an error
// naming file and line for every kind of bad line.

#include <string>

#include <gtest/gtest.h>
#include <rapidcheck/gtest.h>

#include "estimator/io/tum.h"
#include "tests/support/shared_data.h"
#include "tests/validation/test_support.h"

namespace omnilivo {
namespace {

using test::ScratchDir;
using test::writeText;

constexpr const char* kGood1 = "1.0 0 0 0 0 0 0 1\n";

/// Reads `text` from a file and expects an error mentioning the file, the line and `what`.
void expectReadError(const std::string& text, int line, const std::string& what) {
  const ScratchDir dir;
  const std::string path = dir.file("bad.tum");
  writeText(path, text);
  auto r = readTum(path);
  ASSERT_FALSE(r.ok()) << "accepted:\n" << text;
  EXPECT_NE(r.error().find(path + ":" + std::to_string(line) + ":"), std::string::npos)
      << r.error();
  EXPECT_NE(r.error().find(what), std::string::npos) << r.error();
}

TEST(TumRead, CommentsBlankLinesAndExactStamps) {
  const ScratchDir dir;
  const std::string path = dir.file("ok.tum");
  writeText(path,
            "# timestamp tx ty tz qx qy qz qw\n"
            "\n"
            "   # indented comment\n"
            "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n"
            "\t\n"
            "1305031098.675800001\t1 2 3 0 0 0 1\r\n"
            "1305031098.7 1e-3 -2.5E+1 +3 0 0 0.70710678 0.70710678\n");
  auto r = readTum(path);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->size(), 3u);
  EXPECT_EQ((*r)[0].t_ns, 1305031098665900000);
  EXPECT_EQ((*r)[1].t_ns, 1305031098675800001);
  EXPECT_EQ((*r)[2].t_ns, 1305031098700000000);
  EXPECT_TRUE((*r)[1].T_w_b.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE((*r)[2].T_w_b.translation().isApprox(Eigen::Vector3d(1e-3, -25, 3)));
  // Rotation matrices are orthonormal after normalisation of the 4-decimal quaternion.
  const Eigen::Matrix3d R = (*r)[0].T_w_b.linear();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  const Eigen::Quaterniond q((*r)[2].T_w_b.linear());
  EXPECT_NEAR(std::abs(q.z()), std::sqrt(0.5), 1e-12);
}

TEST(TumRead, EmptyFileIsEmptyTrajectory) {
  const ScratchDir dir;
  const std::string path = dir.file("empty.tum");
  writeText(path, "# only a comment\n\n");
  auto r = readTum(path);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_TRUE(r->empty());
}

TEST(TumRead, MissingFileNamesIt) {
  const ScratchDir dir;
  const std::string path = dir.file("does_not_exist.tum");
  auto r = readTum(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find(path), std::string::npos) << r.error();
}

TEST(TumRead, WrongColumnCount) {
  expectReadError(std::string(kGood1) + "2.0 0 0 0 0 0 1\n", 2, "expected 8 columns");
  expectReadError("# c\n1.0 0 0 0 0 0 0 1 7\n", 2, "got 9");
  expectReadError("1.0 0 0 0 0 0 0 1 # trailing comment\n", 1, "expected 8 columns");
}

TEST(TumRead, NonNumeric) {
  expectReadError(std::string(kGood1) + "2.0 0 abc 0 0 0 0 1\n", 2,
                  "column 3 (ty) is not a number");
  expectReadError("1.0s 0 0 0 0 0 0 1\n", 1, "column 1 (t)");
  expectReadError("1.0 0 0 0 0 0 0 1,\n", 1, "column 8 (qw) is not a number");
  expectReadError("1.0 0 0 0 0 0 0x1 1\n", 1, "column 7 (qz) is not a number");
}

TEST(TumRead, NanAndInf) {
  expectReadError(std::string(kGood1) + "\n2.0 nan 0 0 0 0 0 1\n", 3, "column 2 (tx) is NaN");
  expectReadError("1.0 0 0 inf 0 0 0 1\n", 1, "column 4 (tz) is NaN or infinite");
  expectReadError("nan 0 0 0 0 0 0 1\n", 1, "not finite");
  expectReadError("1.0 0 0 0 0 0 0 1e999\n", 1, "out of range");
}

TEST(TumRead, NonUnitQuaternion) {
  expectReadError(std::string(kGood1) + "2.0 0 0 0 0 0 0 0.5\n", 2, "norm 0.5");
  expectReadError("1.0 0 0 0 0 0 0 0\n", 1, "quaternion");
  // Within tolerance: accepted and normalised.
  const ScratchDir dir;
  const std::string path = dir.file("q.tum");
  writeText(path, "1.0 0 0 0 0 0 0 1.0009\n");
  auto r = readTum(path);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_TRUE((*r)[0].T_w_b.linear().isApprox(Eigen::Matrix3d::Identity(), 1e-15));
  // A stricter tolerance rejects it.
  TumReadOptions strict;
  strict.quaternion_norm_tolerance = 1e-6;
  EXPECT_FALSE(readTum(path, strict).ok());
}

TEST(TumRead, TimestampsMustIncrease) {
  expectReadError("2.0 0 0 0 0 0 0 1\n# gap\n1.5 0 0 0 0 0 0 1\n", 3, "does not increase");
  expectReadError("2.0 0 0 0 0 0 0 1\n2.000000000 0 0 0 0 0 0 1\n", 2, "line 1");
}

TEST(TumTime, ParseAndFormatSeconds) {
  EXPECT_EQ(*parseSecondsToNs("0"), 0);
  EXPECT_EQ(*parseSecondsToNs("12"), 12'000'000'000);
  EXPECT_EQ(*parseSecondsToNs(".5"), 500'000'000);
  EXPECT_EQ(*parseSecondsToNs("-1.25"), -1'250'000'000);
  EXPECT_EQ(*parseSecondsToNs("1.0000000004"), 1'000'000'000);  // rounds half up past 9 digits
  EXPECT_EQ(*parseSecondsToNs("1.0000000005"), 1'000'000'001);
  EXPECT_EQ(*parseSecondsToNs("0.9999999999"), 1'000'000'000);
  EXPECT_EQ(*parseSecondsToNs("1.5e3"), 1'500'000'000'000);
  EXPECT_FALSE(parseSecondsToNs("").ok());
  EXPECT_FALSE(parseSecondsToNs(".").ok());
  EXPECT_FALSE(parseSecondsToNs("1.2.3").ok());
  EXPECT_FALSE(parseSecondsToNs("99999999999").ok());  // beyond int64 nanoseconds
  EXPECT_EQ(formatNsAsSeconds(1305031098665900000), "1305031098.665900000");
  EXPECT_EQ(formatNsAsSeconds(-1), "-0.000000001");
  EXPECT_EQ(formatNsAsSeconds(0), "0.000000000");
}

RC_GTEST_PROP(TumTime, FormatThenParseIsExact, ()) {
  const int64_t t_ns =
      *rc::gen::inRange<int64_t>(-4'000'000'000'000'000'000, 4'000'000'000'000'000'000);
  const std::string text = formatNsAsSeconds(t_ns);
  RC_ASSERT(*parseSecondsToNs(text) == t_ns);
}

RC_GTEST_PROP(TumWrite, WriteThenReadRoundTrips, ()) {
  const auto n = *rc::gen::inRange<size_t>(0, 60);
  const Trajectory traj = test::makeRandomTrajectory(*rc::gen::arbitrary<uint64_t>(), n);
  const ScratchDir dir;
  const std::string path = dir.file("rt.tum");
  const Status s = writeTum(path, traj);
  RC_ASSERT(s.ok());
  auto back = readTum(path);
  RC_ASSERT(back.ok());
  RC_ASSERT(back->size() == traj.size());
  for (size_t i = 0; i < n; ++i) {
    RC_ASSERT((*back)[i].t_ns == traj[i].t_ns);
    // Shortest round-trip decimals: positions are bit exact, rotations up to normalisation.
    RC_ASSERT((*back)[i].T_w_b.translation() == traj[i].T_w_b.translation());
    RC_ASSERT(((*back)[i].T_w_b.linear() - traj[i].T_w_b.linear()).norm() < 1e-14);
  }
}

TEST(TumWrite, RejectsWhatTheReaderWouldReject) {
  const ScratchDir dir;
  Trajectory traj = test::makeRandomTrajectory(7, 3);
  traj[2].t_ns = traj[1].t_ns;
  EXPECT_FALSE(writeTum(dir.file("a.tum"), traj).ok());
  traj = test::makeRandomTrajectory(7, 3);
  traj[1].T_w_b.translation().x() = std::nan("");
  const Status s = writeTum(dir.file("b.tum"), traj);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().find("pose 1"), std::string::npos) << s.error();
}

TEST(TumWriter, FlushesEveryLineAndRejectsBackwardsTime) {
  const ScratchDir dir;
  const std::string path = dir.file("live.tum");
  auto writer = TumWriter::open(path);
  ASSERT_TRUE(writer.ok()) << writer.error();
  const Trajectory traj = test::makeRandomTrajectory(11, 5);
  for (size_t i = 0; i < 3; ++i) {
    ASSERT_TRUE(writer->append(traj[i]).ok());
  }
  {
    // Read while the writer is still open: all three lines are there and valid.
    auto partial = readTum(path);
    ASSERT_TRUE(partial.ok()) << partial.error();
    ASSERT_EQ(partial->size(), 3u);
    EXPECT_EQ((*partial)[2].t_ns, traj[2].t_ns);
  }
  const Status back = writer->append(traj[1]);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.error().find("does not increase"), std::string::npos) << back.error();
  ASSERT_TRUE(writer->append(traj[3]).ok());
  EXPECT_EQ(writer->lines_written(), 4u);
  ASSERT_TRUE(writer->close().ok());
  EXPECT_FALSE(writer->append(traj[4]).ok());
  auto all = readTum(path);
  ASSERT_TRUE(all.ok()) << all.error();
  EXPECT_EQ(all->size(), 4u);
}

TEST(TumWriter, UnwritablePathIsAnError) {
  const ScratchDir dir;
  auto writer = TumWriter::open(dir.file("no/such/dir/x.tum"));
  ASSERT_FALSE(writer.ok());
  EXPECT_NE(writer.error().find("cannot open"), std::string::npos) << writer.error();
}

TEST(TumRead, FreiburgFilesRead) {
  for (const char* name : {"freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt"}) {
    if (!test_shared::present(name)) GTEST_SKIP() << test_shared::skipMessage(name);
  }
  auto gt = readTum(test::sharedFile("freiburg1_xyz-groundtruth.txt"));
  ASSERT_TRUE(gt.ok()) << gt.error();
  EXPECT_EQ(gt->size(), 3000u);
  auto est = readTum(test::sharedFile("freiburg1_xyz-rgbdslam.txt"));
  ASSERT_TRUE(est.ok()) << est.error();
  EXPECT_EQ(est->size(), 788u);
  EXPECT_EQ(est->front().t_ns, 1305031102160407000);
}

}  // namespace
}  // namespace omnilivo
