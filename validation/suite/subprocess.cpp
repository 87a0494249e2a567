#include "validation/suite/subprocess.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>

extern char** environ;  // POSIX: the process environment, passed on to the child

namespace omnilivo {

std::string ChildResult::describe() const {
  if (term_signal != 0) {
    return "killed by signal " + std::to_string(term_signal) + " (" + strsignal(term_signal) + ")";
  }
  return exit_code == 0 ? "ok" : "exit " + std::to_string(exit_code);
}

namespace {

// Adds "redirect fd to path" to the spawn actions; false when the path is unusable.
bool addRedirect(posix_spawn_file_actions_t* actions, int fd, const std::string& path) {
  if (path.empty()) return true;
  return posix_spawn_file_actions_addopen(actions, fd, path.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                          0644) == 0;
}

}  // namespace

Result<ChildResult> runChild(const std::vector<std::string>& argv, const std::string& stdout_path,
                             const std::string& stderr_path) {
  if (argv.empty()) return Error{"RunChild: no program given"};
  for (const std::string* path : {&stdout_path, &stderr_path}) {
    if (path->empty()) continue;
    const int fd = ::open(path->c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) return Error{*path + ": cannot open for writing (" + std::strerror(errno) + ")"};
    ::close(fd);
  }
  std::vector<char*> c_argv;
  for (const std::string& a : argv) c_argv.push_back(const_cast<char*>(a.c_str()));
  c_argv.push_back(nullptr);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const bool redirected = addRedirect(&actions, STDOUT_FILENO, stdout_path) &&
                          addRedirect(&actions, STDERR_FILENO, stderr_path);
  if (!redirected) {
    posix_spawn_file_actions_destroy(&actions);
    return Error{"RunChild: cannot set up the output redirection"};
  }
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, c_argv[0], &actions, nullptr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    return Error{argv[0] + ": cannot start (" + std::strerror(spawned) + ")"};
  }
  int status = 0;
  struct rusage usage {};
  pid_t waited = -1;
  do {
    waited = wait4(pid, &status, 0, &usage);
  } while (waited < 0 && errno == EINTR);
  if (waited < 0) return Error{argv[0] + ": wait failed (" + std::strerror(errno) + ")"};

  ChildResult result;
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  result.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
  if (WIFEXITED(status)) {
    result.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    result.term_signal = WTERMSIG(status);
  }
  return result;
}

Result<std::string> selfExecutable() {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return Error{"/proc/self/exe: cannot resolve the running program (" + ec.message() + ")"};
  return self.string();
}

}  // namespace omnilivo
