// The check behind the tests that need ../shared/testdata (tests/support/shared_data.h): a file is
// present only when it is a regular file under <shared_dir>/testdata; otherwise the test skips
// with the message naming the file.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/shared_data.h"
#include "tests/validation/test_support.h"

namespace omnilivo {
namespace {

TEST(SharedData, PathIsTheFileUnderTestdata) {
  EXPECT_EQ(test_shared::path("a.txt", "/x/shared"), "/x/shared/testdata/a.txt");
  EXPECT_EQ(test_shared::path("a.txt"), std::string(OMNILIVO_SHARED_DIR) + "/testdata/a.txt");
}

TEST(SharedData, AbsentFolderOrFileIsNotPresent) {
  const test::ScratchDir dir;
  const std::string shared = dir.file("shared");
  EXPECT_FALSE(test_shared::present("a.txt", shared));  // no shared folder at all
  std::filesystem::create_directories(shared + "/testdata/sub");
  EXPECT_FALSE(test_shared::present("a.txt", shared));  // folder without the file
  EXPECT_FALSE(test_shared::present("sub", shared));    // a directory is not the file
  test::writeText(test_shared::path("a.txt", shared), "1\n");
  EXPECT_TRUE(test_shared::present("a.txt", shared));
}

TEST(SharedData, SkipMessageNamesTheFileAndTheFolder) {
  EXPECT_EQ(test_shared::skipMessage("tf_example.bag"),
            "needs ../shared/testdata/tf_example.bag (the development data folder beside the "
            "repository; absent in this clone)");
}

}  // namespace
}  // namespace omnilivo
