#pragma once
// Helpers shared by the fuzz entry points (fuzz/entries/*.h): a reader that turns the fuzzer's
// bytes into typed values (never failing: past the end it yields zeros), and a temporary file
// for loaders that only take a path. Header-only, so the libFuzzer executables (fuzz/) and the
// regression replays (tests/fuzz_regressions) compile the very same entry code.

#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace omnilivo::fuzz {

class FuzzInput {
 public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  template <typename T>
  T take() {
    T v{};
    const size_t n = std::min(sizeof(T), size_ - pos_);
    if (n > 0) std::memcpy(&v, data_ + pos_, n);
    pos_ += n;
    return v;
  }
  uint8_t byte() { return take<uint8_t>(); }
  bool readBool() { return (byte() & 1) != 0; }
  /// An integer in [lo, hi] (lo <= hi).
  int64_t Range(int64_t lo, int64_t hi) {
    const uint64_t span = static_cast<uint64_t>(hi) - static_cast<uint64_t>(lo);
    const uint64_t raw = take<uint64_t>();
    if (span == UINT64_MAX) return static_cast<int64_t>(raw);
    return static_cast<int64_t>(static_cast<uint64_t>(lo) + raw % (span + 1));
  }
  /// Bytes left, as text.
  std::string rest() {
    std::string s(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
    pos_ = size_;
    return s;
  }
  size_t remaining() const { return size_ - pos_; }
  const uint8_t* current() const { return data_ + pos_; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

/// A file in the temporary directory holding given bytes, removed when this goes out of scope.
/// The name carries the process id, so parallel fuzzers (or ctest -j) do not collide.
class TempFile {
 public:
  TempFile(const std::string& stem, const std::string& suffix, const uint8_t* data, size_t size) {
    const char* dir = std::getenv("TMPDIR");
    path_ = std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/omnilivo_fuzz_" + stem +
            "_" + std::to_string(static_cast<long long>(::getpid())) + suffix;
    if (std::FILE* f = std::fopen(path_.c_str(), "wb")) {
      if (size > 0) std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// A fuzz entry point found a contract violation that is not a crash: abort, so libFuzzer (or
/// the regression test, through a death) reports it with the input.
[[noreturn]] inline void contractViolation(const char* what) {
  std::fprintf(stderr, "omnilivo fuzz: contract violated: %s\n", what);
  std::abort();
}

}  // namespace omnilivo::fuzz
