#pragma once
// Replays files through a fuzz entry point (fuzz/entries/*.h): the seed corpus of a target
// (fuzz/corpus/<target>/) and the inputs that once crashed it and were fixed
// (tests/fuzz_regressions/inputs/<target>/). A crash or a contract violation fails the test
// (the entry aborts); the file being replayed is printed first so the log names it.

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace omnilivo::fuzz_regressions {

/// Every regular file under the corpus and regression directories of `target`, sorted.
inline std::vector<std::string> replayFiles(const std::string& target) {
  std::vector<std::string> files;
  for (const std::string& dir :
       {std::string(OMNILIVO_SOURCE_DIR) + "/fuzz/corpus/" + target,
        std::string(OMNILIVO_SOURCE_DIR) + "/tests/fuzz_regressions/inputs/" + target}) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      if (entry.is_regular_file()) files.push_back(entry.path().string());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

inline std::vector<uint8_t> readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Runs `entry` on every file of `target`; returns how many were replayed.
template <typename Entry>
size_t replay(const std::string& target, Entry entry) {
  size_t n = 0;
  for (const std::string& path : replayFiles(target)) {
    const std::vector<uint8_t> bytes = readBytes(path);
    std::fprintf(stderr, "replay %s (%zu bytes)\n", path.c_str(), bytes.size());
    entry(bytes.data(), bytes.size());
    ++n;
  }
  return n;
}

}  // namespace omnilivo::fuzz_regressions
