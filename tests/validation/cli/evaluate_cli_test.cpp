// `omnilivo evaluate` end to end: the binary is run with std::system on the fr1/xyz pair, and on
// bad input, checking exit codes, the JSON it writes and the error message.

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/omnilivo_cli.h"
#include "tests/support/shared_data.h"
#include "tests/validation/test_support.h"

namespace omnilivo {
namespace {

using test_cli::quote;
using test_cli::readAll;
using test_cli::runOmnilivo;

TEST(OmnilivoCli, EvaluateFreiburgWritesJson) {
  for (const char* name : {"freiburg1_xyz-groundtruth.txt", "freiburg1_xyz-rgbdslam.txt"}) {
    if (!test_shared::present(name)) GTEST_SKIP() << test_shared::skipMessage(name);
  }
  const test::ScratchDir dir;
  const std::string json_path = dir.file("out.json"), log = dir.file("log.txt");
  const std::string args = "evaluate " + quote(test::sharedFile("freiburg1_xyz-groundtruth.txt")) +
                           " " + quote(test::sharedFile("freiburg1_xyz-rgbdslam.txt")) +
                           " --align sim3 --max-dt 0.01 --offset 0 --rpe-delta 1,2 --json " +
                           quote(json_path);
  ASSERT_EQ(runOmnilivo(args, log), 0) << readAll(log);
  const std::string out = readAll(log);
  EXPECT_NE(out.find("matched pairs  785"), std::string::npos) << out;
  EXPECT_NE(out.find("ATE trans [m]"), std::string::npos) << out;

  const nlohmann::json j = nlohmann::json::parse(readAll(json_path));
  EXPECT_EQ(j["association"]["matched_pairs"], 785);
  EXPECT_EQ(j["alignment"]["mode"], "sim3");
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), 0.013389384904168217, 1e-9);
  EXPECT_NEAR(j["alignment"]["S_gt_est"]["scale"].get<double>(), 1.0080013899313383, 1e-9);
  ASSERT_EQ(j["rpe"].size(), 2u);
  EXPECT_EQ(j["rpe"][1]["delta"], 2.0);
  EXPECT_GT(j["rpe"][0]["segments"].get<int>(), 0);
}

TEST(OmnilivoCli, BadInputExitsNonZeroWithAClearMessage) {
  if (!test_shared::present("freiburg1_xyz-groundtruth.txt")) {
    GTEST_SKIP() << test_shared::skipMessage("freiburg1_xyz-groundtruth.txt");
  }
  const test::ScratchDir dir;
  const std::string gt = test::sharedFile("freiburg1_xyz-groundtruth.txt");
  const std::string bad = dir.file("bad.tum"), log = dir.file("log.txt");
  test::writeText(bad, "# header\n1305031102.16 1 2 3 0 0 0 1\n1305031102.20 1 2 x 0 0 0 1\n");
  EXPECT_EQ(runOmnilivo("evaluate " + quote(gt) + " " + quote(bad), log), 1);
  EXPECT_NE(readAll(log).find(bad + ":3: column 4 (tz) is not a number"), std::string::npos)
      << readAll(log);

  EXPECT_EQ(runOmnilivo("evaluate " + quote(gt) + " " + quote(dir.file("missing.tum")), log), 1);
  EXPECT_NE(readAll(log).find("missing.tum"), std::string::npos) << readAll(log);

  // Nothing in common in time.
  const std::string far = dir.file("far.tum");
  test::writeText(far, "1.0 0 0 0 0 0 0 1\n2.0 1 0 0 0 0 0 1\n");
  EXPECT_EQ(runOmnilivo("evaluate " + quote(gt) + " " + quote(far), log), 1);
  EXPECT_NE(readAll(log).find("no matching timestamps"), std::string::npos) << readAll(log);

  // Usage errors: unknown alignment, missing positional argument, no subcommand.
  EXPECT_NE(runOmnilivo("evaluate " + quote(gt) + " " + quote(gt) + " --align foo", log), 0);
  EXPECT_NE(runOmnilivo("evaluate " + quote(gt), log), 0);
  EXPECT_NE(runOmnilivo("", log), 0);
  // An unwritable JSON path is reported after the table.
  EXPECT_EQ(runOmnilivo("evaluate " + quote(gt) + " " + quote(gt) + " --json " +
                            quote(dir.file("no/dir/out.json")),
                        log),
            1);
}

}  // namespace
}  // namespace omnilivo
