// `omnilivo evaluate` end to end: the binary is run with std::system on the fr1/xyz pair, and on
// bad input, checking exit codes, the JSON it writes and the error message.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/validation/test_support.h"
#include "tests/support/omnilivo_cli.h"

namespace omnilivo {
namespace {

using test_cli::Quote;
using test_cli::ReadAll;
using test_cli::RunOmnilivo;

TEST(OmnilivoCli, EvaluateFreiburgWritesJson) {
  const test::ScratchDir dir;
  const std::string json_path = dir.File("out.json"), log = dir.File("log.txt");
  const std::string args = "evaluate " + Quote(test::SharedFile("freiburg1_xyz-groundtruth.txt")) +
                           " " + Quote(test::SharedFile("freiburg1_xyz-rgbdslam.txt")) +
                           " --align sim3 --max-dt 0.01 --offset 0 --rpe-delta 1,2 --json " +
                           Quote(json_path);
  ASSERT_EQ(RunOmnilivo(args, log), 0) << ReadAll(log);
  const std::string out = ReadAll(log);
  EXPECT_NE(out.find("matched pairs  785"), std::string::npos) << out;
  EXPECT_NE(out.find("ATE trans [m]"), std::string::npos) << out;

  const nlohmann::json j = nlohmann::json::parse(ReadAll(json_path));
  EXPECT_EQ(j["association"]["matched_pairs"], 785);
  EXPECT_EQ(j["alignment"]["mode"], "sim3");
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), 0.013389384904168217, 1e-9);
  EXPECT_NEAR(j["alignment"]["S_gt_est"]["scale"].get<double>(), 1.0080013899313383, 1e-9);
  ASSERT_EQ(j["rpe"].size(), 2u);
  EXPECT_EQ(j["rpe"][1]["delta"], 2.0);
  EXPECT_GT(j["rpe"][0]["segments"].get<int>(), 0);
}

TEST(OmnilivoCli, BadInputExitsNonZeroWithAClearMessage) {
  const test::ScratchDir dir;
  const std::string gt = test::SharedFile("freiburg1_xyz-groundtruth.txt");
  const std::string bad = dir.File("bad.tum"), log = dir.File("log.txt");
  test::WriteText(bad, "# header\n1305031102.16 1 2 3 0 0 0 1\n1305031102.20 1 2 x 0 0 0 1\n");
  EXPECT_EQ(RunOmnilivo("evaluate " + Quote(gt) + " " + Quote(bad), log), 1);
  EXPECT_NE(ReadAll(log).find(bad + ":3: column 4 (tz) is not a number"), std::string::npos)
      << ReadAll(log);

  EXPECT_EQ(RunOmnilivo("evaluate " + Quote(gt) + " " + Quote(dir.File("missing.tum")), log), 1);
  EXPECT_NE(ReadAll(log).find("missing.tum"), std::string::npos) << ReadAll(log);

  // Nothing in common in time.
  const std::string far = dir.File("far.tum");
  test::WriteText(far, "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n");
  EXPECT_EQ(RunOmnilivo("evaluate " + Quote(gt) + " " + Quote(far), log), 1);
  EXPECT_NE(ReadAll(log).find("no matching timestamps"), std::string::npos) << ReadAll(log);

  // Usage errors: unknown alignment, missing positional argument, no subcommand.
  EXPECT_NE(RunOmnilivo("evaluate " + Quote(gt) + " " + Quote(gt) + " --align foo", log), 0);
  EXPECT_NE(RunOmnilivo("evaluate " + Quote(gt), log), 0);
  EXPECT_NE(RunOmnilivo("", log), 0);
  // An unwritable JSON path is reported after the table.
  EXPECT_EQ(RunOmnilivo("evaluate " + Quote(gt) + " " + Quote(gt) + " --json " +
                            Quote(dir.File("no/dir/out.json")),
                        log),
            1);
}

}  // namespace
}  // namespace omnilivo
