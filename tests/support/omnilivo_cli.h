#pragma once
// Test support for the tests that drive the built `omnilivo` binary (std::system, shell-quoted
// arguments, output captured into a log file). Header-only; OMNILIVO_BINARY_DIR is the build
// directory (a compile definition of every test target).

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace omnilivo {
namespace test_cli {

/// <build>/bin/omnilivo.
inline std::string omnilivoBinary() { return std::string(OMNILIVO_BINARY_DIR) + "/bin/omnilivo"; }

/// True when the binary has been built (tests skip otherwise).
inline bool omnilivoBuilt() { return std::ifstream(omnilivoBinary()).good(); }

/// Single-quotes `s` for the shell (paths here never hold a quote).
inline std::string quote(const std::string& s) { return "'" + s + "'"; }

/// Runs `omnilivo ARGS` with stdout and stderr into `log`; the exit code, or -1 when the process
/// did not exit normally (killed by a signal) or could not be started.
inline int runOmnilivo(const std::string& args, const std::string& log) {
  const std::string cmd = quote(omnilivoBinary()) + " " + args + " > " + quote(log) + " 2>&1";
  const int status = std::system(cmd.c_str());
  if (status == -1 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

/// The whole file (empty when it cannot be opened).
inline std::string readAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace test_cli
}  // namespace omnilivo
