// Unit tests of the launcher's process supervisor, with /bin/sh scripts as children.
#include "nodes/hil/supervisor.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using hil::launcher::ChildSpec;
using hil::launcher::ChildState;
using hil::launcher::Supervisor;
using hil::launcher::tail_lines;

namespace {

using Clock = std::chrono::steady_clock;

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text, fs::perms perms) {
  std::ofstream(p) << text;
  fs::permissions(p, perms);
}

/// Polls (bounded) until `p` contains `text`; true if it did.
bool wait_for_text(const fs::path& p, const std::string& text) {
  for (auto until = Clock::now() + 5s; Clock::now() < until; std::this_thread::sleep_for(10ms)) {
    if (read_file(p).find(text) != std::string::npos) return true;
  }
  return false;
}

class SupervisorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("hil_sup_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  ChildSpec sh(const std::string& name, const std::string& script) const {
    return ChildSpec{name, "/bin/sh", {"-c", script}, {}, dir_ / (name + ".log")};
  }

  fs::path dir_;
};

TEST_F(SupervisorTest, ReportsExitCodesInStartOrder) {
  Supervisor sup;
  const pid_t a = sup.start(sh("a", "exit 3"));
  sup.start(sh("b", "exit 0"));
  EXPECT_EQ(sup.children().size(), 2u);
  for (int i = 0; i < 2; ++i) {
    auto st = sup.wait_any(5s);
    ASSERT_TRUE(st.has_value());
    EXPECT_EQ(st->state, ChildState::exited);
  }
  EXPECT_EQ(sup.running(), 0u);
  const auto& c = sup.children();
  EXPECT_EQ(c[0].name, "a");
  EXPECT_EQ(c[0].pid, a);
  EXPECT_EQ(c[0].exit_code, 3);
  EXPECT_EQ(c[0].describe(), "exited with code 3");
  EXPECT_EQ(c[1].exit_code, 0);
  EXPECT_GE(c[0].ended, c[0].started);
}

TEST_F(SupervisorTest, ReportsTerminatingSignal) {
  Supervisor sup;
  sup.start(sh("crash", "kill -9 $$"));
  auto st = sup.wait_any(5s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->state, ChildState::signaled);
  EXPECT_EQ(st->signal, SIGKILL);
  EXPECT_EQ(st->describe(), "killed by signal 9 (SIGKILL)");
}

TEST_F(SupervisorTest, LogGetsStdoutAndStderrAndIsTruncated) {
  Supervisor sup;
  ChildSpec spec = sh("talk", "echo to-out; echo to-err >&2");
  spec.log_file = dir_ / "nested" / "deeper" / "talk.log";
  fs::create_directories(spec.log_file.parent_path());
  std::ofstream(spec.log_file) << "stale content from an earlier run\n";
  sup.start(spec);
  ASSERT_TRUE(sup.wait_any(5s).has_value());
  EXPECT_EQ(read_file(spec.log_file), "to-out\nto-err\n");
}

TEST_F(SupervisorTest, CreatesLogDirectories) {
  Supervisor sup;
  ChildSpec spec = sh("mk", "echo hi");
  spec.log_file = dir_ / "x" / "y" / "mk.log";
  sup.start(spec);
  ASSERT_TRUE(sup.wait_any(5s).has_value());
  EXPECT_EQ(read_file(spec.log_file), "hi\n");
}

TEST_F(SupervisorTest, PassesArgsAndEnvironment) {
  ::setenv("HIL_SUP_OVERRIDDEN", "old", 1);
  ::setenv("HIL_SUP_KEPT", "kept", 1);
  Supervisor sup;
  ChildSpec spec = sh("env", R"(echo "$0|$1|$HIL_SUP_NEW|$HIL_SUP_OVERRIDDEN|$HIL_SUP_KEPT")");
  spec.args.insert(spec.args.end(), {"zero", "one two"});
  spec.env = {{"HIL_SUP_NEW", "fresh"}, {"HIL_SUP_OVERRIDDEN", "new"}};
  sup.start(spec);
  ASSERT_TRUE(sup.wait_any(5s).has_value());
  EXPECT_EQ(read_file(spec.log_file), "zero|one two|fresh|new|kept\n");
  ::unsetenv("HIL_SUP_OVERRIDDEN");
  ::unsetenv("HIL_SUP_KEPT");
}

TEST_F(SupervisorTest, StdinIsDevNullAndInheritedFdsAreClosed) {
  const int leaked = ::open("/dev/null", O_RDONLY);  // deliberately without O_CLOEXEC
  ASSERT_GE(leaked, 3);
  Supervisor sup;
  const std::string fd = std::to_string(leaked);
  ChildSpec spec = sh("fds", "if read x; then echo got-input; else echo eof; fi; "
                             "if [ -e /proc/self/fd/" + fd + " ]; then echo leaked; else echo closed; fi");
  sup.start(spec);
  ASSERT_TRUE(sup.wait_any(5s).has_value());
  ::close(leaked);
  EXPECT_EQ(read_file(spec.log_file), "eof\nclosed\n");
}

TEST_F(SupervisorTest, MissingExecutableThrowsWithNameAndReason) {
  Supervisor sup;
  ChildSpec spec{"ghost", dir_ / "no_such_node", {}, {}, dir_ / "ghost.log"};
  try {
    sup.start(spec);
    FAIL() << "start() did not throw";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("node 'ghost'"), std::string::npos) << what;
    EXPECT_NE(what.find("No such file or directory"), std::string::npos) << what;
  }
  EXPECT_TRUE(sup.children().empty());
}

TEST_F(SupervisorTest, NonExecutableFileThrows) {
  Supervisor sup;
  const fs::path exe = dir_ / "plain.txt";
  write_file(exe, "#!/bin/sh\nexit 0\n", fs::perms::owner_read | fs::perms::owner_write);
  try {
    sup.start(ChildSpec{"plain", exe, {}, {}, dir_ / "plain.log"});
    FAIL() << "start() did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("node 'plain'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not executable"), std::string::npos) << e.what();
  }
}

TEST_F(SupervisorTest, ExecFailureInChildIsReported) {
  Supervisor sup;
  const fs::path exe = dir_ / "garbage";
  write_file(exe, "this is not a program\n", fs::perms::owner_all);
  try {
    sup.start(ChildSpec{"junk", exe, {}, {}, dir_ / "junk.log"});
    FAIL() << "start() did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "node 'junk': exec " + exe.string() + ": Exec format error");
  }
  EXPECT_TRUE(sup.children().empty());
  int status = 0;
  EXPECT_EQ(::waitpid(-1, &status, WNOHANG), -1) << "failed child was not reaped";
}

TEST_F(SupervisorTest, UnopenableLogFileThrows) {
  Supervisor sup;
  write_file(dir_ / "file", "", fs::perms::owner_all);
  ChildSpec spec = sh("nolog", "exit 0");
  spec.log_file = dir_ / "file" / "sub" / "nolog.log";  // parent is a regular file
  try {
    sup.start(spec);
    FAIL() << "start() did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("node 'nolog': cannot open log file"), std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(sup.children().empty());
}

TEST_F(SupervisorTest, InvalidEnvironmentNameThrows) {
  Supervisor sup;
  ChildSpec spec = sh("badenv", "exit 0");
  spec.env = {{"A=B", "x"}};
  EXPECT_THROW(sup.start(spec), std::runtime_error);
}

TEST_F(SupervisorTest, WaitAnyTimesOutWhenNothingEnds) {
  Supervisor sup;
  sup.start(sh("sleeper", "exec sleep 30"));
  const auto t0 = Clock::now();
  EXPECT_FALSE(sup.wait_any(100ms).has_value());
  EXPECT_LT(Clock::now() - t0, 2500ms);
  EXPECT_EQ(sup.running(), 1u);
  EXPECT_EQ(sup.children()[0].describe(), "running");
  sup.signal_all(SIGINT);
  auto st = sup.wait_any(5s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->signal, SIGINT);
}

TEST_F(SupervisorTest, WaitAnyWithoutChildrenReturnsAtOnce) {
  Supervisor sup;
  const auto t0 = Clock::now();
  EXPECT_FALSE(sup.wait_any(10s).has_value());
  EXPECT_LT(Clock::now() - t0, 2s);
}

TEST_F(SupervisorTest, StopAllTerminatesCooperativeChildren) {
  Supervisor sup;
  sup.start(sh("one", "exec sleep 30"));
  sup.start(sh("two", "exec sleep 30"));
  const auto result = sup.stop_all(2000ms);
  ASSERT_EQ(result.size(), 2u);
  for (const auto& st : result) {
    EXPECT_EQ(st.state, ChildState::signaled) << st.name;
    EXPECT_EQ(st.signal, SIGTERM) << st.name;
  }
  EXPECT_EQ(sup.running(), 0u);
}

TEST_F(SupervisorTest, StopAllKillsChildIgnoringSigterm) {
  Supervisor sup;
  ChildSpec spec = sh("stubborn", "trap '' TERM; echo ready; exec sleep 30");
  sup.start(spec);
  ASSERT_TRUE(wait_for_text(spec.log_file, "ready"));
  const auto t0 = Clock::now();
  const auto result = sup.stop_all(300ms);
  EXPECT_LT(Clock::now() - t0, 300ms + 2500ms);
  ASSERT_EQ(result.size(), 1u);
  EXPECT_EQ(result[0].state, ChildState::signaled);
  EXPECT_EQ(result[0].signal, SIGKILL);
}

TEST_F(SupervisorTest, DestructorStopsChildren) {
  pid_t pid = -1;
  {
    Supervisor sup;
    pid = sup.start(sh("orphan", "exec sleep 30"));
    Supervisor moved(std::move(sup));  // ownership moves; the empty original stops nothing
  }
  EXPECT_EQ(::kill(pid, 0), -1);
  EXPECT_EQ(errno, ESRCH);
}

TEST_F(SupervisorTest, ChildrenDieWhenLauncherDies) {
  // Become the reaper of orphaned descendants so the grandchild can be waited for here.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  const fs::path pid_file = dir_ / "grandchild.pid";
  const pid_t launcher = ::fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {  // a launcher that dies without stopping its children
    Supervisor* sup = new Supervisor;
    std::ofstream(pid_file) << sup->start(sh("left", "exec sleep 30")) << "\n";
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(launcher, &status, 0), launcher);
  const pid_t grandchild = std::stoi(read_file(pid_file));
  pid_t r = 0;
  for (auto until = Clock::now() + 5s; r == 0 && Clock::now() < until;) {
    r = ::waitpid(grandchild, &status, WNOHANG);
    if (r == 0) std::this_thread::sleep_for(10ms);
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  if (r == 0) ::kill(grandchild, SIGKILL);
  ASSERT_EQ(r, grandchild);
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
}

TEST_F(SupervisorTest, TailLines) {
  const fs::path f = dir_ / "log.txt";
  std::ofstream(f) << "one\ntwo\nthree\n";
  EXPECT_EQ(tail_lines(f, 2), "two\nthree\n");
  EXPECT_EQ(tail_lines(f, 3), "one\ntwo\nthree\n");
  EXPECT_EQ(tail_lines(f, 10), "one\ntwo\nthree\n");
  EXPECT_EQ(tail_lines(f, 0), "");
  std::ofstream(f) << "a\nb\nno newline";
  EXPECT_EQ(tail_lines(f, 1), "no newline");
  EXPECT_EQ(tail_lines(f, 2), "b\nno newline");
  EXPECT_EQ(tail_lines(dir_ / "missing.txt", 5), "");
  EXPECT_EQ(tail_lines(dir_, 5), "");
  {
    std::ofstream big(f);
    for (int i = 0; i < 20000; ++i) big << "line " << i << "\n";  // spans several read chunks
  }
  EXPECT_EQ(tail_lines(f, 3), "line 19997\nline 19998\nline 19999\n");
  const std::string many = tail_lines(f, 10000);
  EXPECT_EQ(many.substr(0, 10), "line 10000");
  EXPECT_EQ(std::count(many.begin(), many.end(), '\n'), 10000);
}

// What `hil run` does for process faults and restarts: signal a child by name (stop it, let it
// go on, kill it), then start the name again appending to its log.
TEST_F(SupervisorTest, SignalsByNameAndRestartsAppendingToTheLog) {
  Supervisor sup;
  ChildSpec spec = sh("node", "echo life; exec sleep 30");
  const pid_t first = sup.start(spec);
  ASSERT_TRUE(wait_for_text(spec.log_file, "life\n"));
  EXPECT_EQ(sup.pid_of("node"), first);
  EXPECT_FALSE(sup.pid_of("other").has_value());
  EXPECT_FALSE(sup.signal("other", SIGKILL));
  ASSERT_TRUE(sup.signal("node", SIGSTOP));
  EXPECT_FALSE(sup.wait_any(100ms).has_value());  // a stopped child is not an ended one
  ASSERT_TRUE(sup.signal("node", SIGCONT));
  ASSERT_TRUE(sup.signal("node", SIGKILL));
  const auto st = sup.wait_any(5s);
  ASSERT_TRUE(st.has_value());
  EXPECT_EQ(st->signal, SIGKILL);
  EXPECT_FALSE(sup.pid_of("node").has_value());

  spec.append_log = true;
  const pid_t second = sup.start(spec);
  EXPECT_NE(second, first);
  EXPECT_EQ(sup.pid_of("node"), second);
  EXPECT_TRUE(wait_for_text(spec.log_file, "life\nlife\n"));
  ASSERT_EQ(sup.children().size(), 2u);
  EXPECT_EQ(sup.children()[0].state, ChildState::signaled);
  EXPECT_EQ(sup.children()[1].state, ChildState::running);
}

}  // namespace
