#include "nodes/hil/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <spdlog/spdlog.h>

extern char** environ;

namespace hil::launcher {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

/// Poll period when the kernel offers no pidfds (Linux < 5.3): short sleeps instead of a spin.
constexpr milliseconds kNoPidfdPoll{20};
/// How long stop_all waits for SIGKILLed children before giving up on them.
constexpr milliseconds kKillReapTimeout{5000};
constexpr milliseconds kDestructorGrace{2000};
/// How long start() waits for the child to reach execve (it never blocks before that).
constexpr int kExecReportTimeoutMs = 5000;

class Fd {
 public:
  explicit Fd(int fd = -1) noexcept : fd_(fd) {}
  ~Fd() { reset(); }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  [[nodiscard]] int get() const noexcept { return fd_; }
  void reset() noexcept {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

std::string errno_text(int err) { return std::generic_category().message(err); }

[[noreturn]] void fail(const ChildSpec& spec, const std::string& what) {
  throw std::runtime_error("node '" + spec.name + "': " + what);
}

/// Moves `fd` to a number >= 3 (keeping O_CLOEXEC) so that dup2() onto 0/1/2 in the child can
/// never be a no-op that leaves close-on-exec set.
int above_stdio(int fd) {
  if (fd < 0 || fd > 2) return fd;
  const int moved = ::fcntl(fd, F_DUPFD_CLOEXEC, 3);
  const int err = errno;
  ::close(fd);
  errno = err;
  return moved;
}

/// glibc 2.36's <sys/pidfd.h> lacks C linkage for C++, so go through syscall(2).
int open_pidfd(pid_t pid) noexcept {
#ifdef SYS_pidfd_open
  return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0U));
#else
  static_cast<void>(pid);
  return -1;
#endif
}

int ms_until(Clock::time_point deadline) {
  const auto left = std::chrono::ceil<milliseconds>(deadline - Clock::now()).count();
  return static_cast<int>(std::clamp<decltype(left)>(left, 0, 1'000'000));
}

/// Runs in the forked child: only async-signal-safe calls, no allocation. Never returns.
[[noreturn]] void exec_child(pid_t parent, int log_fd, int null_fd, int report_fd, const char* exe,
                             char* const argv[], char* const envp[]) {
  // Die with the launcher; the getppid() check closes the race of it dying before the prctl.
  int err = ::prctl(PR_SET_PDEATHSIG, SIGTERM) == 0 ? 0 : errno;
  if (::getppid() != parent) ::_exit(127);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  for (int sig = 1; sig < NSIG; ++sig) {
    if (sig != SIGKILL && sig != SIGSTOP) ::sigaction(sig, &dfl, nullptr);
  }
  sigset_t none;
  ::sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);  // a pending PDEATHSIG SIGTERM lands here

  if (err == 0 && (::dup2(null_fd, STDIN_FILENO) < 0 || ::dup2(log_fd, STDOUT_FILENO) < 0 ||
      ::dup2(log_fd, STDERR_FILENO) < 0)) {
    err = errno;
  }
  if (err == 0) {
    // Everything above stderr is closed by execve; report_fd stays open until then.
    if (::close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) != 0) {
      const long max_fd = ::sysconf(_SC_OPEN_MAX);
      for (int fd = 3; fd < (max_fd > 0 ? max_fd : 1024); ++fd) ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    }
    ::execve(exe, argv, envp);
    err = errno;
  }
  const ssize_t n = ::write(report_fd, &err, sizeof err);
  static_cast<void>(n);
  ::_exit(127);
}

void record_end(ChildStatus& st, int wstatus) {
  if (WIFEXITED(wstatus)) {
    st.state = ChildState::exited;
    st.exit_code = WEXITSTATUS(wstatus);
  } else {
    st.state = ChildState::signaled;
    st.signal = WTERMSIG(wstatus);
  }
  st.ended = Clock::now();
}

}  // namespace

std::string ChildStatus::describe() const {
  switch (state) {
    case ChildState::running:
      return "running";
    case ChildState::exited:
      return "exited with code " + std::to_string(exit_code);
    case ChildState::signaled: {
      std::string text = "killed by signal " + std::to_string(signal);
      if (const char* abbrev = ::sigabbrev_np(signal)) text += std::string(" (SIG") + abbrev + ")";
      return text;
    }
  }
  return "unknown";
}

Supervisor::Supervisor() = default;

Supervisor::~Supervisor() { release(); }

Supervisor::Supervisor(Supervisor&& other) noexcept
    : children_(std::move(other.children_)), pidfds_(std::move(other.pidfds_)) {
  other.children_.clear();
  other.pidfds_.clear();
}

Supervisor& Supervisor::operator=(Supervisor&& other) noexcept {
  if (this != &other) {
    release();
    children_ = std::move(other.children_);
    pidfds_ = std::move(other.pidfds_);
    other.children_.clear();
    other.pidfds_.clear();
  }
  return *this;
}

void Supervisor::release() noexcept {
  try {
    if (running() > 0) static_cast<void>(stop_all(kDestructorGrace));
  } catch (const std::exception& e) {
    spdlog::error("supervisor: stopping children failed: {}", e.what());
  }
  for (int& fd : pidfds_) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  children_.clear();
  pidfds_.clear();
}

pid_t Supervisor::start(const ChildSpec& spec) {
  // --- Everything that can fail is checked, opened and allocated before forking. ---
  struct stat st {};
  if (::stat(spec.exe.c_str(), &st) != 0) {
    fail(spec, "cannot execute " + spec.exe.string() + ": " + errno_text(errno));
  }
  if (!S_ISREG(st.st_mode)) fail(spec, "cannot execute " + spec.exe.string() + ": not a file");
  if (::access(spec.exe.c_str(), X_OK) != 0) {
    fail(spec, "cannot execute " + spec.exe.string() + ": not executable (" + errno_text(errno) +
                   ")");
  }

  std::error_code ec;
  if (spec.log_file.has_parent_path()) {
    std::filesystem::create_directories(spec.log_file.parent_path(), ec);
  }
  if (ec) fail(spec, "cannot open log file " + spec.log_file.string() + ": " + ec.message());
  Fd log_fd(above_stdio(
      ::open(spec.log_file.c_str(), O_WRONLY | O_CREAT | (spec.append_log ? O_APPEND : O_TRUNC) | O_CLOEXEC | O_NOCTTY,
             0644)));
  if (log_fd.get() < 0) {
    fail(spec, "cannot open log file " + spec.log_file.string() + ": " + errno_text(errno));
  }
  Fd null_fd(above_stdio(::open("/dev/null", O_RDONLY | O_CLOEXEC)));
  if (null_fd.get() < 0) fail(spec, "cannot open /dev/null: " + errno_text(errno));

  std::vector<std::string> env_strings;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) env_strings.emplace_back(*e);
  for (const auto& [key, value] : spec.env) {
    if (key.empty() || key.find('=') != std::string::npos) {
      fail(spec, "invalid environment variable name '" + key + "'");
    }
    const std::string prefix = key + "=";
    std::erase_if(env_strings, [&](const std::string& s) { return s.starts_with(prefix); });
    env_strings.push_back(prefix + value);
  }
  std::vector<char*> envp;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string exe = spec.exe.string();
  std::vector<std::string> arg_strings{exe};
  arg_strings.insert(arg_strings.end(), spec.args.begin(), spec.args.end());
  std::vector<char*> argv;
  for (auto& s : arg_strings) argv.push_back(s.data());
  argv.push_back(nullptr);

  children_.reserve(children_.size() + 1);  // nothing may throw once the child exists
  pidfds_.reserve(pidfds_.size() + 1);
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) fail(spec, "cannot create pipe: " + errno_text(errno));
  Fd report_rd(report[0]);
  Fd report_wr(report[1]);

  // Block all signals across fork so no launcher handler runs in the child before it resets them.
  sigset_t all;
  sigset_t old;
  ::sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &old);
  const pid_t parent = ::getpid();
  const auto started = Clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    exec_child(parent, log_fd.get(), null_fd.get(), report_wr.get(), exe.c_str(), argv.data(),
               envp.data());
  }
  const int fork_errno = errno;
  ::pthread_sigmask(SIG_SETMASK, &old, nullptr);
  if (pid < 0) fail(spec, "fork failed: " + errno_text(fork_errno));
  report_wr.reset();

  // EOF on the pipe means execve succeeded (the write end was close-on-exec).
  int child_errno = 0;
  ssize_t got = -1;
  const auto report_deadline = Clock::now() + milliseconds(kExecReportTimeoutMs);
  for (;;) {
    pollfd pfd{report_rd.get(), POLLIN, 0};
    const int ready = ::poll(&pfd, 1, ms_until(report_deadline));
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) break;  // no report in time: treat as started; wait_any sees what follows
    got = ::read(report_rd.get(), &child_errno, sizeof child_errno);
    if (got < 0 && errno == EINTR) continue;
    break;
  }
  if (got == static_cast<ssize_t>(sizeof child_errno)) {
    int wstatus = 0;
    while (::waitpid(pid, &wstatus, 0) < 0 && errno == EINTR) {
    }
    fail(spec, "exec " + exe + ": " + errno_text(child_errno));
  }

  ChildStatus status;
  status.name = spec.name;
  status.pid = pid;
  status.started = started;
  children_.push_back(std::move(status));
  pidfds_.push_back(open_pidfd(pid));  // -1 on old kernels: wait_any falls back to polling
  spdlog::debug("node '{}' started: pid {}, log {}", spec.name, pid, spec.log_file.string());
  return pid;
}

bool Supervisor::try_reap(std::size_t i) {
  ChildStatus& st = children_[i];
  int wstatus = 0;
  pid_t r;
  do {
    r = ::waitpid(st.pid, &wstatus, WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r == 0) return false;
  if (r < 0) {
    // ECHILD: reaped behind our back (e.g. SIGCHLD set to SIG_IGN); the exit status is lost.
    st.state = ChildState::exited;
    st.exit_code = -1;
    st.ended = Clock::now();
  } else {
    record_end(st, wstatus);
  }
  if (pidfds_[i] >= 0) ::close(pidfds_[i]);
  pidfds_[i] = -1;
  return true;
}

std::optional<ChildStatus> Supervisor::wait_any(milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  std::vector<pollfd> fds;
  for (;;) {
    bool any_running = false;
    bool missing_pidfd = false;
    fds.clear();
    for (std::size_t i = 0; i < children_.size(); ++i) {
      if (children_[i].state != ChildState::running) continue;
      if (try_reap(i)) return children_[i];
      any_running = true;
      if (pidfds_[i] >= 0) {
        fds.push_back({pidfds_[i], POLLIN, 0});
      } else {
        missing_pidfd = true;
      }
    }
    if (!any_running) return std::nullopt;
    int wait_ms = ms_until(deadline);
    if (wait_ms == 0) return std::nullopt;
    if (missing_pidfd) wait_ms = std::min(wait_ms, static_cast<int>(kNoPidfdPoll.count()));
    const int ready = ::poll(fds.data(), static_cast<nfds_t>(fds.size()), wait_ms);
    if (ready < 0 && errno == EINTR) return std::nullopt;  // let the caller check its flags
    if (ready < 0) {
      spdlog::warn("supervisor: poll failed: {}", errno_text(errno));
      std::this_thread::sleep_for(kNoPidfdPoll);
    }
  }
}

void Supervisor::signal_all(int sig) noexcept {
  // A child is never reaped behind our back, so its pid cannot have been reused.
  for (const auto& st : children_) {
    if (st.state == ChildState::running) ::kill(st.pid, sig);
  }
}

std::optional<pid_t> Supervisor::pid_of(const std::string& name) const noexcept {
  for (const auto& st : children_) {
    if (st.state == ChildState::running && st.name == name) return st.pid;
  }
  return std::nullopt;
}

bool Supervisor::signal(const std::string& name, int sig) noexcept {
  const auto pid = pid_of(name);
  return pid && ::kill(*pid, sig) == 0;
}

std::vector<ChildStatus> Supervisor::stop_all(milliseconds grace) {
  signal_all(SIGTERM);
  signal_all(SIGCONT);
  const auto deadline = Clock::now() + grace;
  while (running() > 0 && Clock::now() < deadline) {
    static_cast<void>(wait_any(std::chrono::ceil<milliseconds>(deadline - Clock::now())));
  }
  if (running() > 0) {
    for (const auto& st : children_) {
      if (st.state == ChildState::running) {
        spdlog::warn("node '{}' (pid {}) still running {} ms after SIGTERM: sending SIGKILL",
                     st.name, st.pid, grace.count());
      }
    }
    signal_all(SIGKILL);
    const auto kill_deadline = Clock::now() + kKillReapTimeout;
    while (running() > 0 && Clock::now() < kill_deadline) {
      static_cast<void>(wait_any(std::chrono::ceil<milliseconds>(kill_deadline - Clock::now())));
    }
    if (running() > 0) spdlog::error("supervisor: {} children survived SIGKILL", running());
  }
  return children_;
}

std::size_t Supervisor::running() const noexcept {
  return static_cast<std::size_t>(std::count_if(children_.begin(), children_.end(), [](auto& s) {
    return s.state == ChildState::running;
  }));
}

std::string tail_lines(const std::filesystem::path& file, std::size_t n) {
  if (n == 0) return {};
  Fd fd(::open(file.c_str(), O_RDONLY | O_CLOEXEC));
  struct stat st {};
  if (fd.get() < 0 || ::fstat(fd.get(), &st) != 0 || !S_ISREG(st.st_mode)) return {};
  const auto size = static_cast<std::size_t>(st.st_size);
  // Read backwards in growing chunks until n line breaks (before the last line) are in view.
  std::string buf;
  for (std::size_t chunk = 4096;; chunk *= 4) {
    const std::size_t begin = size > chunk ? size - chunk : 0;
    buf.resize(size - begin);
    std::size_t have = 0;
    while (have < buf.size()) {
      const ssize_t r = ::pread(fd.get(), buf.data() + have, buf.size() - have,
                                static_cast<off_t>(begin + have));
      if (r < 0 && errno == EINTR) continue;
      if (r <= 0) break;
      have += static_cast<std::size_t>(r);
    }
    buf.resize(have);
    std::size_t end = buf.size();
    if (end > 0 && buf[end - 1] == '\n') --end;  // the final terminator does not start a line
    std::size_t lines = 0;
    for (std::size_t pos = end; pos > 0; --pos) {
      if (buf[pos - 1] == '\n' && ++lines == n) return buf.substr(pos);
    }
    if (begin == 0 || have < size - begin) return buf;
  }
}

}  // namespace hil::launcher
