#pragma once
/// @file supervisor.hpp
/// Process supervision for the `hil` launcher: every testbed node (dynamics, sensors, flight
/// software, CAN gateway, wheel drivers) runs as a child process started, watched and stopped here.
///
/// Children stay in the launcher's session and process group (a Ctrl-C in the terminal reaches
/// them too), but each one asks the kernel for SIGTERM when its parent dies
/// (PR_SET_PDEATHSIG), so a crashed or SIGKILLed launcher never leaves nodes behind on the bus.
/// Each child gets stdin from /dev/null, stdout and stderr into its own log file, no other
/// inherited file descriptors, an empty signal mask and default signal dispositions.
///
/// Exits are observed through pidfds (Linux >= 5.3) and poll(): waiting never busy-spins, and
/// every wait is bounded by a timeout.
///
/// Threads: single-threaded use. PR_SET_PDEATHSIG fires when the *thread* that forked exits, so
/// start() must be called from a thread that lives as long as the children (the main thread).
/// Real-time note: set-up/supervision code only; allocates and blocks (bounded). Never call it
/// from a real-time loop.

#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hil::launcher {

/// What to run for one node instance.
struct ChildSpec {
  std::string name;             ///< node instance name, e.g. "dynamics", "rw-x" (used in messages)
  std::filesystem::path exe;    ///< absolute path of the executable (no PATH search)
  std::vector<std::string> args;  ///< argv[1..]; argv[0] is `exe`
  /// Added or overridden environment variables; the rest of the launcher's environment is kept.
  std::vector<std::pair<std::string, std::string>> env;
  /// Receives the child's stdout and stderr; created or truncated, parent directories created.
  std::filesystem::path log_file;
  /// Append to log_file instead of truncating it (a restarted node keeps its earlier life's log).
  bool append_log = false;
};

enum class ChildState { running, exited, signaled };

/// Life of one child as the supervisor knows it.
struct ChildStatus {
  std::string name;
  pid_t pid = -1;
  ChildState state = ChildState::running;
  int exit_code = -1;  ///< valid when state == exited
  int signal = 0;      ///< valid when state == signaled: the terminating signal
  std::chrono::steady_clock::time_point started;  ///< when start() forked it
  std::chrono::steady_clock::time_point ended;    ///< when it was reaped (valid unless running)

  /// Human-readable state: "running", "exited with code 3", "killed by signal 9 (SIGKILL)".
  [[nodiscard]] std::string describe() const;
};

/// Owns a set of child processes. Move-only; the destructor stops every child still running
/// (SIGTERM, then SIGKILL after 2 s) and reaps it.
class Supervisor {
 public:
  Supervisor();
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;
  Supervisor(Supervisor&& other) noexcept;
  /// Stops this supervisor's own children (as the destructor does), then takes over `other`'s.
  Supervisor& operator=(Supervisor&& other) noexcept;

  /// Starts `spec` as a child process and returns its pid once the executable has been exec'd.
  /// Throws std::runtime_error whose text names the node and the reason:
  ///   "node 'x': cannot execute /p: No such file or directory"      (checked before forking)
  ///   "node 'x': cannot execute /p: not executable (Permission denied)" (checked before forking)
  ///   "node 'x': cannot open log file /p: <reason>"                   (checked before forking)
  ///   "node 'x': invalid environment variable name '<k>'"             (checked before forking)
  ///   "node 'x': fork failed: <reason>"
  ///   "node 'x': exec /p: <reason>"  (execve failed in the child, e.g. Exec format error; the
  ///                                   child has been reaped)
  /// A failed start leaves no entry in children().
  pid_t start(const ChildSpec& spec);

  /// Waits up to `timeout` for any running child to end, reaps it and returns its final status
  /// (if several have ended, the earliest started one). Returns std::nullopt on timeout,
  /// immediately if no child is running, and early if a signal handler interrupts the wait
  /// (EINTR), so a caller's stop flag set from a SIGINT handler is seen promptly.
  /// Stopped (SIGSTOP) children are not reported.
  [[nodiscard]] std::optional<ChildStatus> wait_any(std::chrono::milliseconds timeout);

  /// Sends `sig` to every running child. Errors (a child that just died) are ignored.
  void signal_all(int sig) noexcept;

  /// The pid of the running (not yet reaped) child started under `name`, if any. A name may
  /// have been started several times (restarts); at most one of them runs at a time.
  [[nodiscard]] std::optional<pid_t> pid_of(const std::string& name) const noexcept;
  /// Sends `sig` to the running child `name`; false if none runs under that name or kill(2)
  /// failed. A child is never reaped behind the supervisor's back, so its pid is still its own.
  bool signal(const std::string& name, int sig) noexcept;

  /// SIGTERM (and SIGCONT, for stopped children) to every running child; waits up to `grace`
  /// for them to end; SIGKILLs the rest and reaps them (bounded: gives up after a further 5 s,
  /// leaving any unkillable child listed as running). Returns the final status of all children,
  /// in start order.
  std::vector<ChildStatus> stop_all(std::chrono::milliseconds grace);

  /// All children ever started by this supervisor, in start order, with their current state.
  [[nodiscard]] const std::vector<ChildStatus>& children() const noexcept { return children_; }
  /// Number of children not yet reaped.
  [[nodiscard]] std::size_t running() const noexcept;

 private:
  /// Reaps child `i` if it has ended (non-blocking); true if it was reaped.
  bool try_reap(std::size_t i);
  void release() noexcept;

  std::vector<ChildStatus> children_;
  std::vector<int> pidfds_;  ///< parallel to children_; -1 once reaped (or if pidfds are missing)
};

/// Returns the last `n` lines of a text file (e.g. to show a crashed node's log), with their line
/// terminators as in the file. Empty if the file cannot be read or `n` is 0.
[[nodiscard]] std::string tail_lines(const std::filesystem::path& file, std::size_t n);

}  // namespace hil::launcher
