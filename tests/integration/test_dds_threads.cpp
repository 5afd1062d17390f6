// Cyclone DDS's own threads under real time: the configuration that makes its receive,
// delivery-queue and timed-event threads SCHED_FIFO, the fall-back when the process may not use
// SCHED_FIFO, and a real `hil run` of a real-time scenario whose nodes' Cyclone threads run
// SCHED_FIFO while it goes.
#include <gtest/gtest.h>
#include <pwd.h>
#include <sched.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "bus/dds/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::test::TempDir;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

// Participant options asking SCHED_FIFO priority `p` for Cyclone's threads.
hil::dds::ParticipantOptions fifo(int p) {
  hil::dds::ParticipantOptions o;
  o.threads_fifo_priority = p;
  return o;
}

std::string slurp(const std::filesystem::path& f) { return hil::test::read_text(f); }

// Scheduling of one thread: policy (SCHED_OTHER, SCHED_FIFO, ...) and priority.
struct Sched {
  int tid = 0;
  int policy = -1;
  int priority = -1;
};

// The threads of process `pid` by name (comm), with their scheduling.
std::multimap<std::string, Sched> threads_of(pid_t pid) {
  std::multimap<std::string, Sched> out;
  const std::filesystem::path dir = "/proc/" + std::to_string(pid) + "/task";
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    std::string comm = slurp(e.path() / "comm");
    while (!comm.empty() && comm.back() == '\n') comm.pop_back();
    Sched s;
    s.tid = std::stoi(e.path().filename().string());
    s.policy = sched_getscheduler(s.tid);
    sched_param p{};
    if (sched_getparam(s.tid, &p) == 0) s.priority = p.sched_priority;
    out.emplace(comm, s);
  }
  return out;
}

// Cyclone names its threads from inside them, just after they start: wait until all of `names`
// appear in process `pid` (or `limit` passes), then return the threads.
std::multimap<std::string, Sched> wait_threads(pid_t pid, const std::vector<std::string>& names,
                                               std::chrono::milliseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (;;) {
    auto t = threads_of(pid);
    bool all = true;
    for (const auto& n : names) all = all && t.count(n) > 0;
    if (all || std::chrono::steady_clock::now() >= until) return t;
    std::this_thread::sleep_for(10ms);
  }
}

const std::vector<std::string> kCycloneRt(std::begin(hil::dds::kRealtimeThreadNames),
                                          std::end(hil::dds::kRealtimeThreadNames));

// A child that publishes SimClock ticks on `domain` with the plain configuration until it has
// seen a reader and then for `linger`; returns its pid. For use before this process touches DDS.
pid_t spawn_clock_writer(uint32_t domain, std::chrono::milliseconds linger) {
  const pid_t pid = fork();
  if (pid != 0) return pid;
  int rc = 1;
  try {
    hil::dds::Participant p(domain);
    hil::dds::Writer<hil::msg::SimClock> w(p);
    if (w.wait_matched(1, 20s)) {
      rc = 0;
      const auto until = std::chrono::steady_clock::now() + linger;
      for (uint64_t k = 0; std::chrono::steady_clock::now() < until; ++k) {
        hil::msg::SimClock c{};
        c.tick = k;
        if (!w.write(c)) rc = 2;
        std::this_thread::sleep_for(5ms);
      }
    }
  } catch (...) {
    rc = 3;
  }
  _exit(rc);
}

// Takes SimClock samples on `p` until `n` arrived or `limit` passed; returns how many.
int take_clocks(hil::dds::Participant& p, int n, std::chrono::seconds limit) {
  hil::dds::Reader<hil::msg::SimClock> r(p);
  hil::dds::WaitSet ws(p);
  ws.attach(r);
  int got = 0;
  const auto until = std::chrono::steady_clock::now() + limit;
  while (got < n && std::chrono::steady_clock::now() < until) {
    (void)ws.wait(100ms);
    hil::msg::SimClock c{};
    while (r.take(c)) ++got;
  }
  return got;
}

int wait_child(pid_t pid) {
  int st = 0;
  waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
}

}  // namespace

TEST(DdsThreads, ConfigurationSchedulesEachThreadAndOneReceiveThread) {
  const std::string xml = hil::dds::realtime_threads_config(75);
  for (const auto& name : kCycloneRt) {
    const std::string entry = "<Thread Name=\"" + name +
                              "\"><Scheduling><Class>realtime</Class><Priority>75</Priority>";
    EXPECT_NE(xml.find(entry), std::string::npos) << name << " in " << xml;
  }
  EXPECT_NE(xml.find("<MultipleReceiveThreads>false</MultipleReceiveThreads>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Domain Id=\"any\">"), std::string::npos) << xml;
  EXPECT_THROW((void)hil::dds::realtime_threads_config(0), std::invalid_argument);
  EXPECT_THROW((void)hil::dds::realtime_threads_config(100), std::invalid_argument);
  // Outside SCHED_FIFO's range: refused by the probe without creating anything.
  EXPECT_NE(hil::dds::fifo_threads_refusal(100).find("outside"), std::string::npos);
}

TEST(DdsThreads, PermittedProcessRunsCycloneThreadsFifoAtThePriority) {
  if (const std::string why = hil::dds::fifo_threads_refusal(70); !why.empty()) {
    GTEST_SKIP() << "this process may not use SCHED_FIFO: " << why;
  }
  ::unsetenv("CYCLONEDDS_URI");
  const uint32_t domain = 208;
  const pid_t writer = spawn_clock_writer(domain, 3s);
  {
    hil::dds::Participant p(domain, fifo(70));
    EXPECT_EQ(p.threads_fifo_priority(), 70);
    EXPECT_EQ(p.threads_refused(), "");
    const auto threads = wait_threads(getpid(), kCycloneRt, 3000ms);
    for (const auto& name : kCycloneRt) {
      const auto [b, e] = threads.equal_range(name);
      ASSERT_NE(b, e) << "no Cyclone thread '" << name << "' in this process";
      for (auto it = b; it != e; ++it) {
        EXPECT_EQ(it->second.policy, SCHED_FIFO) << name << " (tid " << it->second.tid << ")";
        EXPECT_EQ(it->second.priority, 70) << name << " (tid " << it->second.tid << ")";
      }
    }
    // One receive thread for everything: the dedicated ones (not configurable) are off.
    EXPECT_EQ(threads.count("recvUC"), 0u);
    EXPECT_EQ(threads.count("recvMC"), 0u);
    // The thread that is not scheduled keeps the default.
    for (auto [b, e] = threads.equal_range("gc"); b != e; ++b) EXPECT_EQ(b->second.policy, SCHED_OTHER);
    // And the domain carries data from another process through the SCHED_FIFO receive thread.
    EXPECT_GE(take_clocks(p, 10, 20s), 10);
  }
  EXPECT_EQ(wait_child(writer), 0);
}

TEST(DdsThreads, FirstParticipantFixesTheDomainsThreadsForTheProcess) {
  if (const std::string why = hil::dds::fifo_threads_refusal(60); !why.empty()) {
    GTEST_SKIP() << "this process may not use SCHED_FIFO: " << why;
  }
  ::unsetenv("CYCLONEDDS_URI");
  hil::dds::Participant a(207, fifo(60));
  hil::dds::Participant b(207);  // shares the domain: its threads are a's
  EXPECT_EQ(b.threads_fifo_priority(), 60);
  hil::dds::Participant c(207, fifo(50));
  EXPECT_EQ(c.threads_fifo_priority(), 60);
  EXPECT_EQ(c.threads_refused(), "domain 207 already existed in this process with SCHED_FIFO 60 threads");
}

TEST(DdsThreads, UserConfigurationIsCombinedWithTheThreads) {
  // CYCLONEDDS_URI set: its configuration (here a file with the loopback set-up and a trace
  // file) is used, followed by the thread configuration.
  if (const std::string why = hil::dds::fifo_threads_refusal(60); !why.empty()) {
    GTEST_SKIP() << "this process may not use SCHED_FIFO: " << why;
  }
  TempDir dir;
  const auto trace = dir.path() / "cdds.log";
  std::string user = hil::dds::kLoopbackConfig;
  const std::string tracing = "<Tracing><Verbosity>config</Verbosity><OutputFile>" + trace.string() +
                              "</OutputFile></Tracing>";
  user.insert(user.find("</Domain>"), tracing);
  const auto file = dir.write("user.xml", user);
  ::setenv("CYCLONEDDS_URI", ("file://" + file.string()).c_str(), 1);
  {
    hil::dds::Participant p(209, fifo(60));
    EXPECT_EQ(p.threads_fifo_priority(), 60);
    const auto threads = wait_threads(getpid(), {"recv"}, 3000ms);
    const auto it = threads.find("recv");
    ASSERT_NE(it, threads.end());
    EXPECT_EQ(it->second.policy, SCHED_FIFO);
    EXPECT_EQ(it->second.priority, 60);
  }
  ::unsetenv("CYCLONEDDS_URI");
  const std::string log = slurp(trace);
  EXPECT_NE(log.find("Threads/Thread[@Name]: recv"), std::string::npos) << "the user's tracing is in effect";
}

TEST(DdsThreads, UnprivilegedProcessFallsBackToTheDefaultAndStillWorks) {
  // As user nobody without a real-time limit SCHED_FIFO is refused: the participant is created
  // with the plain configuration (Cyclone would abort the process if asked for threads it may
  // not create) and says why. Needs root to switch user.
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr) GTEST_SKIP() << "no user 'nobody'";
  ::unsetenv("CYCLONEDDS_URI");
  int fds[2];
  ASSERT_EQ(pipe(fds), 0);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    const rlimit zero{0, 0};
    (void)setrlimit(RLIMIT_RTPRIO, &zero);
    if (setgid(nobody->pw_gid) != 0 || setuid(nobody->pw_uid) != 0) _exit(3);
    std::string report;
    int rc = 0;
    try {
      hil::dds::Participant p(210, fifo(70));
      report = p.threads_refused();
      if (p.threads_fifo_priority() != 0) rc |= 1;
      // Works: a sample through the domain.
      hil::dds::Writer<hil::msg::SimClock> w(p);
      hil::dds::Reader<hil::msg::SimClock> r(p);
      if (!w.wait_matched(1, 10s)) rc |= 2;
      hil::msg::SimClock c{};
      c.tick = 42;
      if (!w.write(c)) rc |= 4;
      hil::msg::SimClock got{};
      bool ok = false;
      for (int i = 0; i < 200 && !ok; ++i) {
        ok = r.take(got) && got.tick == 42;
        if (!ok) std::this_thread::sleep_for(10ms);
      }
      if (!ok) rc |= 8;
      // Cyclone's threads: default scheduling, with its usual dedicated receive thread.
      const auto threads = wait_threads(getpid(), {"recv", "recvUC"}, 3000ms);
      for (const auto& [name, s] : threads) {
        if (s.policy != SCHED_OTHER) rc |= 16;
      }
      if (threads.count("recvUC") == 0) rc |= 32;
    } catch (const std::exception& e) {
      report = e.what();
      rc = 64;
    }
    (void)!write(fds[1], report.data(), report.size());
    _exit(rc);
  }
  close(fds[1]);
  char buf[512] = {};
  const auto n = read(fds[0], buf, sizeof buf - 1);
  close(fds[0]);
  const int rc = wait_child(pid);
  const std::string why(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
  EXPECT_EQ(rc, 0) << "bits: 1 FIFO reported, 2 no match, 4 write, 8 no sample, 16 a thread not "
                      "SCHED_OTHER, 32 no recvUC, 64 threw; "
                   << why;
  EXPECT_NE(why.find("SCHED_FIFO priority 70 for new threads refused"), std::string::npos) << why;
}

// ---- a node and a whole run ------------------------------------------------------------------

namespace {

const std::string kBench = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/bench_realtime.yaml";

std::filesystem::path bin_dir() { return std::filesystem::path(HIL_EXE).parent_path(); }

using hil::test::Proc;
using hil::test::wait_exit;

// Starts `exe args...` with stdout and stderr into `output`; `as` (if set) drops to that user
// (and its group, without a real-time limit) first.
Proc spawn(const std::string& exe, const std::vector<std::string>& args, const std::filesystem::path& output,
           const passwd* as = nullptr) {
  return hil::test::spawn(exe, args, output, [as] {
    if (as == nullptr) return;
    const rlimit zero{0, 0};
    (void)setrlimit(RLIMIT_RTPRIO, &zero);
    if (setgid(as->pw_gid) != 0 || setuid(as->pw_uid) != 0) _exit(126);
  });
}

// Pid of a running node process whose command line names this out dir and node name.
pid_t find_node(const std::filesystem::path& out, const std::string& name) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    for (auto& c : cmd) c = c == '\0' ? ' ' : c;
    if (cmd.find("--name " + name + " ") != std::string::npos && cmd.find(out.string()) != std::string::npos) {
      return static_cast<pid_t>(std::stoi(pid));
    }
  }
  return -1;
}

bool wait_for_text(const std::filesystem::path& file, const std::string& text, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (slurp(file).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(50ms);
  }
  return false;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + 1)) ++n;
  return n;
}

}  // namespace

TEST(HilRunDdsThreads, RealtimeRunHasEveryNodesCycloneThreadsFifoWhileItGoes) {
  // bench_realtime: time.rt_priority 80, so Cyclone's threads run SCHED_FIFO 75 in every node.
  if (const std::string why = hil::dds::fifo_threads_refusal(75); !why.empty()) {
    GTEST_SKIP() << "this machine refuses SCHED_FIFO: " << why;
  }
  TempDir dir;
  const auto out = dir.path() / "run";
  auto p = spawn(HIL_EXE, {"run", kBench, "--out", out.string(), "--domain", "211", "--no-plots"},
                 dir.path() / "hil.txt");
  // While it runs: the nodes' Cyclone receive thread (and the others scheduled) are SCHED_FIFO.
  std::map<std::string, std::multimap<std::string, Sched>> seen;
  const auto until = std::chrono::steady_clock::now() + 60s;
  for (const std::string node : {"dynamics", "sensors", "adcs", "can-gateway", "rw-x"}) {
    pid_t pid = -1;
    while (pid < 0 && std::chrono::steady_clock::now() < until) {
      pid = find_node(out, node);
      if (pid < 0) std::this_thread::sleep_for(20ms);
    }
    ASSERT_GT(pid, 0) << node << " never started: " << slurp(dir.path() / "hil.txt");
    seen[node] = wait_threads(pid, kCycloneRt, 10000ms);
  }
  const int rc = wait_exit(p.pid, 240s);
  const std::string text = slurp(dir.path() / "hil.txt");
  ASSERT_EQ(rc, 0) << text;
  for (const auto& [node, threads] : seen) {
    for (const auto& name : kCycloneRt) {
      const auto [b, e] = threads.equal_range(name);
      ASSERT_NE(b, e) << node << ": no Cyclone thread '" << name << "'";
      EXPECT_EQ(b->second.policy, SCHED_FIFO) << node << " " << name;
      EXPECT_EQ(b->second.priority, 75) << node << " " << name;
    }
    EXPECT_EQ(threads.count("recvUC"), 0u) << node;
  }
  std::ifstream in(out / "summary.json");
  ASSERT_TRUE(in) << text;
  const json s = json::parse(in);
  EXPECT_TRUE(s["passed"].get<bool>()) << s.dump(2);
  for (const auto& n : s["nodes"]) {
    // The userspace CAN bus has no DDS participant; the recorder is no real-time node: it runs
    // at normal priority, so as not to take the CPU from the loops it records.
    if (n["name"] == "canbus" || n["name"] == "recorder") continue;
    EXPECT_EQ(n["counters"]["dds_threads_fifo"].get<double>(), 1) << n.dump();
    EXPECT_EQ(n["counters"]["dds_threads_priority"].get<double>(), 75) << n.dump();
  }
  EXPECT_NE(slurp(out / "logs" / "sensors.log").find("Cyclone DDS threads (recv, dq.user, dq.builtins, tev) SCHED_FIFO 75"),
            std::string::npos);
}

TEST(HilRunDdsThreads, UnprivilegedNodeWarnsOnceAndRunsWithDefaultScheduling) {
  // A node of the real-time scenario started as user nobody: one warning naming what was
  // refused, then it runs (active, stopped cleanly by SIGTERM) with Cyclone's default threads.
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop to an unprivileged user";
  const passwd* nobody = getpwnam("nobody");
  if (nobody == nullptr) GTEST_SKIP() << "no user 'nobody'";
  TempDir dir;
  const auto out = dir.path() / "run";
  std::filesystem::create_directories(out);
  std::filesystem::permissions(dir.path(), std::filesystem::perms::all);
  std::filesystem::permissions(out, std::filesystem::perms::all);
  const auto log = dir.path() / "sensors.txt";
  auto p = spawn((bin_dir() / "hil-sensors").string(),
                 {"--scenario", kBench, "--name", "sensors", "--domain", "212", "--out", out.string()}, log, nobody);
  ASSERT_TRUE(wait_for_text(log, "sensors active", 30s)) << slurp(log);
  const auto threads = wait_threads(p.pid, {"recv", "recvUC"}, 3000ms);
  for (const auto& [name, s] : threads) EXPECT_EQ(s.policy, SCHED_OTHER) << name;
  kill(p.pid, SIGTERM);
  EXPECT_EQ(wait_exit(p.pid, 30s), 0) << slurp(log);
  const std::string text = slurp(log);
  EXPECT_EQ(occurrences(text, "Cyclone DDS threads: SCHED_FIFO priority 75 for new threads refused"), 1u) << text;
  EXPECT_EQ(occurrences(text, "] warning "), 1u) << text;
  std::ifstream in(out / "nodes" / "sensors.json");
  ASSERT_TRUE(in) << text;
  const json m = json::parse(in);
  EXPECT_EQ(m["counters"]["dds_threads_fifo"].get<double>(), 0) << m.dump();
  EXPECT_EQ(m["counters"]["dds_threads_priority"].get<double>(), 0) << m.dump();
}
