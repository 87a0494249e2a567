#pragma once
// Temporary files for the text-format tests: each test gets its own fresh directory.

#include <stdlib.h>

#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace omnilivo {
namespace test {

/// A new empty directory under the test temp dir (never the source tree), with a trailing '/'.
inline std::string makeTempDir() {
  std::string tmpl = testing::TempDir();
  if (tmpl.empty() || tmpl.back() != '/') tmpl += '/';
  tmpl += "omnilivo_io_text_XXXXXX";
  if (mkdtemp(tmpl.data()) == nullptr) {
    ADD_FAILURE() << "mkdtemp failed for " << tmpl;
    return "/tmp/";
  }
  return tmpl + "/";
}

/// Writes `text` to `dir + name` and returns the full path.
inline std::string writeFile(const std::string& dir, const std::string& name,
                             const std::string& text) {
  const std::string path = dir + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  EXPECT_TRUE(static_cast<bool>(out)) << "cannot write " << path;
  return path;
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace test
}  // namespace omnilivo
