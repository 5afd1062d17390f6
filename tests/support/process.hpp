#pragma once
// Child processes for end-to-end tests: start a program with its output into a file, wait for
// it with a limit.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "tests/support/temp_dir.hpp"

namespace hil::test {

struct Proc {
  pid_t pid = -1;
  std::filesystem::path output;  ///< its stdout and stderr
};

/// Starts `exe args...` with stdout and stderr into `output`; `in_child` (if set) runs in the
/// child just before exec (e.g. to drop privileges) and may _exit() on failure.
inline Proc spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& output,
                  const std::function<void()>& in_child = {}) {
  Proc p;
  p.output = output;
  p.pid = fork();
  if (p.pid == 0) {
    std::FILE* f = std::fopen(output.c_str(), "w");
    if (f == nullptr) _exit(126);
    dup2(fileno(f), 1);
    dup2(fileno(f), 2);
    if (in_child) in_child();
    std::vector<char*> argv;
    std::string e = exe;
    argv.push_back(e.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(e.c_str(), argv.data());
    _exit(127);
  }
  return p;
}

/// Waits for the process; its exit code (or 128 + signal), -1 on timeout (it is killed then).
inline int wait_exit(pid_t pid, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  int st = 0;
  while (std::chrono::steady_clock::now() < until) {
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &st, 0);
  return -1;
}

/// A finished process: its exit code (as wait_exit) and what it wrote to stdout and stderr.
struct Result {
  int rc = -1;
  std::string text;
};

/// Runs `exe` to its end (at most `limit`), its output into `output`.
inline Result run(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& output,
                  std::chrono::seconds limit) {
  auto p = spawn(exe, args, output);
  Result r;
  r.rc = wait_exit(p.pid, limit);
  r.text = read_text(output);
  return r;
}

}  // namespace hil::test
