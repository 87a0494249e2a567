#pragma once
// Test support for the tests that read third-party data from ../shared/testdata (the development
// data folder beside the repository; OMNILIVO_SHARED_DIR, a compile definition of every test
// target). A clone of the public repository has no such folder: those tests skip, saying which
// file they need, instead of failing. Header-only. Use at the top of a test body or SetUp():
//
//   if (!test_shared::present(name)) GTEST_SKIP() << test_shared::skipMessage(name);
//
// (GTEST_SKIP returns from the function it is written in, so the check cannot live in a helper.)

#include <filesystem>
#include <string>

namespace omnilivo {
namespace test_shared {

/// <shared_dir>/testdata/<name>.
inline std::string path(const std::string& name,
                        const std::string& shared_dir = OMNILIVO_SHARED_DIR) {
  return shared_dir + "/testdata/" + name;
}

/// True when <shared_dir>/testdata/<name> is a regular file.
inline bool present(const std::string& name, const std::string& shared_dir = OMNILIVO_SHARED_DIR) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path(name, shared_dir), ec);
}

/// The reason a test skips without <name>.
inline std::string skipMessage(const std::string& name) {
  return "needs ../shared/testdata/" + name +
         " (the development data folder beside the repository; absent in this clone)";
}

}  // namespace test_shared
}  // namespace omnilivo
