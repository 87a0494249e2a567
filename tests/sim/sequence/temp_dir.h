#pragma once
// A fresh temporary directory per call (under testing::TempDir()).

#include <stdlib.h>

#include <string>

#include <gtest/gtest.h>

namespace omnilivo::sequence_test {

inline std::string makeTempDir() {
  std::string templ = testing::TempDir() + "omnilivo_sequence_XXXXXX";
  char* dir = mkdtemp(templ.data());
  EXPECT_NE(dir, nullptr);
  return dir != nullptr ? std::string(dir) : testing::TempDir();
}

}  // namespace omnilivo::sequence_test
