#include "nodes/hil/bench.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>
#include <utility>
#include <vector>

#include "bus/can/channel.hpp"
#include "bus/can/sim_bus.hpp"
#include "bus/dds/dds.hpp"
#include "bus/dds/security.hpp"
#include "nodes/common/loop_timing.hpp"

extern char** environ;

#ifndef HIL_SOURCE_DIR
#define HIL_SOURCE_DIR "."
#endif

namespace hil::launcher {

namespace {

using nlohmann::json;

struct Captured {
  int rc = -1;
  std::string text;
};

// Runs a shell command, returns its exit code and output (stdout + stderr).
Captured capture(const std::string& cmd) {
  Captured c;
  std::FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return c;
  char buf[4096];
  std::size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) c.text.append(buf, n);
  const int st = pclose(p);
  c.rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return c;
}

bool have(const std::string& tool) { return capture("command -v " + tool + " >/dev/null").rc == 0; }

json stats_us(const node::LatencyHistogram& h) {
  return {{"p50_us", static_cast<double>(h.percentile(0.5)) * 1e-3},
          {"p99_us", static_cast<double>(h.percentile(0.99)) * 1e-3},
          {"p999_us", static_cast<double>(h.percentile(0.999)) * 1e-3},
          {"max_us", static_cast<double>(h.max()) * 1e-3},
          {"count", h.count()}};
}

// A child process in its own process group, output to a file. The destructor ends it (SIGTERM
// to the group, SIGKILL after a grace period) and reaps it, so no early return leaves it behind.
class Child {
 public:
  Child() = default;
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() { stop(); }

  // Starts argv[0] (searched in PATH) with `env` set on top of this process's environment.
  // Returns an empty string, or why it could not start.
  std::string start(const std::vector<std::string>& argv, const std::vector<std::pair<std::string, std::string>>& env,
                    const std::filesystem::path& log) {
    std::vector<std::string> envs;
    for (char** e = environ; *e != nullptr; ++e) {
      const std::string kv = *e;
      const bool replaced = std::any_of(env.begin(), env.end(), [&](const auto& p) { return kv.rfind(p.first + "=", 0) == 0; });
      if (!replaced) envs.push_back(kv);
    }
    for (const auto& [k, v] : env) envs.push_back(k + "=" + v);
    std::vector<char*> av, ev;
    for (const auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    for (const auto& e : envs) ev.push_back(const_cast<char*>(e.c_str()));
    ev.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawnattr_t attr;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&attr, 0);
    const int rc = posix_spawnp(&pid_, av[0], &fa, &attr, av.data(), ev.data());
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    if (rc != 0) {
      pid_ = -1;
      return "cannot start " + argv[0] + ": " + std::strerror(rc);
    }
    return {};
  }
  [[nodiscard]] pid_t pid() const noexcept { return pid_; }

  // Its exit code (128 + signal when killed by one) once it ended within `timeout`; nullopt
  // while it still runs.
  std::optional<int> wait_for(std::chrono::milliseconds timeout) {
    if (pid_ <= 0) return exit_;
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      int st = 0;
      const pid_t r = waitpid(pid_, &st, WNOHANG);
      if (r == pid_ || (r < 0 && errno != EINTR)) {
        exit_ = r == pid_ ? (WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st)) : -1;
        pid_ = -1;
        return exit_;
      }
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  // Ends it (if it still runs) and reaps it.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGTERM);
    if (wait_for(std::chrono::seconds(2))) return;
    ::kill(-pid_, SIGKILL);
    (void)wait_for(std::chrono::seconds(5));
  }

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_;
};

std::string read_text(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::string text;
  char buf[4096];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) text.append(buf, static_cast<std::size_t>(in.gcount()));
  return text;
}

std::string tail(const std::string& s, std::size_t n = 400) { return s.size() <= n ? s : "..." + s.substr(s.size() - n); }

// Runs argv to its end with output to `log`; killed after `timeout`. Returns "" or the reason.
std::string run_to_end(const std::vector<std::string>& argv, const std::vector<std::pair<std::string, std::string>>& env,
                       const std::filesystem::path& log, std::chrono::milliseconds timeout) {
  Child c;
  if (auto err = c.start(argv, env, log); !err.empty()) return err;
  const auto rc = c.wait_for(timeout);
  if (!rc) {
    c.stop();
    return argv[0] + " did not end within " + std::to_string(timeout.count() / 1000) + " s (killed): " + tail(read_text(log));
  }
  if (*rc != 0) return argv[0] + " exited with " + std::to_string(*rc) + ": " + tail(read_text(log));
  return {};
}

// cyclictest's histogram: [us, samples] of the non-empty 1 us buckets.
using UsBuckets = std::vector<std::pair<unsigned long, unsigned long>>;

// cyclictest at a 1 ms period, one thread, SCHED_FIFO 80, memory locked; its histogram [us].
json cyclictest(double duration_s, const std::filesystem::path& log, UsBuckets& raw) {
  if (!have("cyclictest")) return {{"error", "cyclictest not found (apt-get install rt-tests)"}};
  const int secs = static_cast<int>(std::max(1.0, duration_s));
  if (auto err = run_to_end({"cyclictest", "-m", "-q", "-p", "80", "-i", "1000", "-t", "1", "-h", "20000", "-D",
                             std::to_string(secs) + "s"},
                            {}, log, std::chrono::seconds(secs + 30));
      !err.empty()) {
    return {{"error", "cyclictest: " + err}};
  }
  node::LatencyHistogram h;
  std::istringstream in(read_text(log));
  uint64_t overflows = 0;
  double max_reported_us = 0;
  for (std::string line; std::getline(in, line);) {
    unsigned long us = 0, n = 0;
    if (line.size() > 7 && line[0] != '#' && std::sscanf(line.c_str(), "%lu %lu", &us, &n) == 2) {
      if (n > 0) raw.emplace_back(us, n);
      for (unsigned long i = 0; i < n; ++i) h.add(static_cast<int64_t>(us) * 1000);
    } else if (line.rfind("# Histogram Overflows:", 0) == 0) {
      overflows = std::strtoull(line.c_str() + 22, nullptr, 10);
    } else if (line.rfind("# Max Latencies:", 0) == 0) {
      max_reported_us = std::strtod(line.c_str() + 16, nullptr);
    }
  }
  if (h.count() == 0) return {{"error", "no histogram from cyclictest: " + tail(read_text(log))}};
  json j = stats_us(h);
  // The histogram's 1 us buckets hold values above 20 ms as overflows; cyclictest's own maximum has them.
  j["max_us"] = std::max(j["max_us"].get<double>(), max_reported_us);
  // Its 1 us buckets go through the testbed's own histogram, so both sides of the wake-up figure
  // come from the same estimator (a percentile is the upper edge of its 6.25 % bucket).
  j["estimator"] = "cyclictest's 1 us histogram through LatencyHistogram (bucket upper edges), as the testbed's";
  j["period_us"] = 1000;
  j["overflows_above_20ms"] = overflows;
  j["command"] = "cyclictest -m -q -p 80 -i 1000 -t 1 -h 20000 -D <s>";
  j["output"] = log.filename().string();
  return j;
}

// One second of a ddsperf ping's report about one peer: round-trip statistics [us].
struct DdsperfSecond {
  double mean = 0, min = 0, p50 = 0, p90 = 0, p99 = 0, max = 0;
  uint64_t count = 0;
};

// The per-second latency lines a ddsperf ping printed about the peer with process id `peer`.
std::vector<DdsperfSecond> ddsperf_seconds(const std::string& text, pid_t peer) {
  const std::regex re(R"(\S+:(\d+) size \d+ mean ([0-9.]+)us min ([0-9.]+)us 50% ([0-9.]+)us 90% ([0-9.]+)us 99% ([0-9.]+)us max ([0-9.]+)us cnt (\d+))");
  std::vector<DdsperfSecond> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, re) || std::stol(m[1]) != peer) continue;
    rows.push_back({std::stod(m[2]), std::stod(m[3]), std::stod(m[4]), std::stod(m[5]), std::stod(m[6]),
                    std::stod(m[7]), std::stoull(m[8])});
  }
  return rows;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

// ddsperf prints its statistics once a second and starts afresh: the run's figures are the
// median over the seconds of each percentile (robust to one disturbed second), the largest
// maximum and the total count. The first second (discovery, cold caches) is left out when
// there are three or more. ddsperf reports 50 / 90 / 99 % and the maximum, no 99.9 %.
json ddsperf_summary(std::vector<DdsperfSecond> rows) {
  json j;
  json seconds = json::array();
  for (const auto& r : rows) {
    seconds.push_back({{"mean_us", r.mean}, {"min_us", r.min}, {"p50_us", r.p50}, {"p90_us", r.p90},
                       {"p99_us", r.p99}, {"max_us", r.max}, {"count", r.count}});
  }
  const bool drop_first = rows.size() >= 3;
  if (drop_first) rows.erase(rows.begin());
  std::vector<double> p50, p90, p99;
  double mx = 0;
  uint64_t n = 0;
  for (const auto& r : rows) {
    p50.push_back(r.p50);
    p90.push_back(r.p90);
    p99.push_back(r.p99);
    mx = std::max(mx, r.max);
    n += r.count;
  }
  j["roundtrip_p50_us"] = median(p50);
  j["roundtrip_p90_us"] = median(p90);
  j["roundtrip_p99_us"] = median(p99);
  j["roundtrip_p999_us"] = nullptr;
  j["roundtrip_max_us"] = mx;
  j["count"] = n;
  // One way = half the round trip (the two directions are symmetric on loopback).
  j["one_way_p50_us"] = median(p50) / 2.0;
  j["one_way_p90_us"] = median(p90) / 2.0;
  j["one_way_p99_us"] = median(p99) / 2.0;
  j["one_way_p999_us"] = nullptr;
  j["one_way_max_us"] = mx / 2.0;
  j["aggregation"] = std::string("median over ddsperf's per-second reports of each percentile, largest maximum, total count") +
                     (drop_first ? "; first second left out" : "") + "; ddsperf reports no 99.9 %";
  j["seconds"] = seconds;
  return j;
}

// The loopback configuration; in secure mode with `identity`'s DDS Security from `secure`.
std::vector<std::pair<std::string, std::string>> dds_env(const std::filesystem::path& secure = {},
                                                         const std::string& identity = {}) {
  if (secure.empty()) return {{"CYCLONEDDS_URI", dds::kLoopbackConfig}};
  return {{"CYCLONEDDS_URI", dds::secure_uri(secure, identity, dds::kLoopbackConfig)}};
}

// ddsperf ping-pong between two processes (`ddsperf pong` in the background, `ddsperf ping` in
// the foreground) on the loopback configuration and the bench's domain, like the testbed's
// hops; `rate` empty = a ping as soon as the pong is back, else e.g. "100Hz". The pong is always
// ended; neither process can hang the bench.
json ddsperf_cross_process(unsigned domain, double duration_s, const std::string& rate, const std::filesystem::path& dir,
                           const std::string& tag, const std::filesystem::path& secure = {}) {
  if (!have("ddsperf")) return {{"error", "ddsperf not found (apt-get install cyclonedds-tools)"}};
  const int secs = static_cast<int>(std::max(3.0, duration_s));
  const std::string d = std::to_string(domain);
  const auto pong_log = dir / ("ddsperf_" + tag + "_pong.txt");
  const auto ping_log = dir / ("ddsperf_" + tag + "_ping.txt");
  Child pong;
  // Secured: the pong as the sensors node, the ping as the plant (both may publish and read
  // ddsperf's topics).
  if (auto err = pong.start({"ddsperf", "-i", d, "-D", std::to_string(secs + 20), "pong"}, dds_env(secure, "sensors"),
                            pong_log);
      !err.empty()) {
    return {{"error", "ddsperf pong: " + err}};
  }
  std::vector<std::string> ping{"ddsperf", "-i", d, "-D", std::to_string(secs), "-Qminmatch:1", "-Qinitwait:10", "ping"};
  if (!rate.empty()) ping.push_back(rate);
  const std::string err = run_to_end(ping, dds_env(secure, "dynamics"), ping_log, std::chrono::seconds(secs + 20));
  const pid_t pong_pid = pong.pid();
  const bool pong_alive = !pong.wait_for(std::chrono::milliseconds(0));
  pong.stop();
  if (!err.empty()) return {{"error", "ddsperf ping: " + err}};
  if (!pong_alive) return {{"error", "ddsperf pong ended before the ping did: " + tail(read_text(pong_log))}};
  auto rows = ddsperf_seconds(read_text(ping_log), pong_pid);
  if (rows.empty()) return {{"error", "no latency line about the pong from ddsperf ping: " + tail(read_text(ping_log))}};
  json j = ddsperf_summary(std::move(rows));
  j["mode"] = secure.empty() ? "two processes on the loopback configuration"
                             : "two processes on the loopback configuration with DDS Security";
  j["command"] = "ddsperf -i <domain> -D <s+20> pong & ddsperf -i <domain> -D <s> -Qminmatch:1 -Qinitwait:10 ping" +
                 (rate.empty() ? std::string() : " " + rate);
  j["output"] = ping_log.filename().string();
  return j;
}

// ddsperf ping and pong in one process (-L): delivery without a process boundary, for reference.
json ddsperf_in_process(unsigned domain, double duration_s, const std::filesystem::path& dir) {
  if (!have("ddsperf")) return {{"error", "ddsperf not found (apt-get install cyclonedds-tools)"}};
  const int secs = static_cast<int>(std::max(3.0, duration_s));
  const auto log = dir / "ddsperf_in_process.txt";
  Child c;
  if (auto err = c.start({"ddsperf", "-L", "-i", std::to_string(domain), "-D", std::to_string(secs), "ping", "pong"},
                         dds_env(), log);
      !err.empty()) {
    return {{"error", "ddsperf: " + err}};
  }
  const pid_t self = c.pid();
  const auto rc = c.wait_for(std::chrono::seconds(secs + 20));
  if (!rc) {
    c.stop();
    return {{"error", "ddsperf -L did not end (killed): " + tail(read_text(log))}};
  }
  if (*rc != 0) return {{"error", "ddsperf -L exited with " + std::to_string(*rc) + ": " + tail(read_text(log))}};
  auto rows = ddsperf_seconds(read_text(log), self);
  if (rows.empty()) return {{"error", "no latency line from ddsperf -L: " + tail(read_text(log))}};
  json j = ddsperf_summary(std::move(rows));
  j["mode"] = "one process (-L), loopback configuration";
  j["command"] = "ddsperf -L -i <domain> -D <s> ping pong";
  j["output"] = log.filename().string();
  return j;
}

// A raw CAN frame round trip: one channel sends, another echoes, on the given backend.
json can_round_trip(const std::string& spec_in, double duration_s) {
  std::string spec = can::resolve_spec(spec_in);
  std::unique_ptr<can::SimBusServer> server;
  std::atomic<bool> stop{false};
  std::thread server_thread;
  if (spec.rfind("sim:", 0) == 0) {
    spec = "sim:hil-bench-" + std::to_string(getpid());
    server = std::make_unique<can::SimBusServer>(spec.substr(4));
    server_thread = std::thread([&] { server->run(stop); });
  }
  json j;
  try {
    auto a = can::open_channel(spec);
    auto b = can::open_channel(spec);
    const can_filter fa[] = {{0x101, CAN_SFF_MASK}};
    const can_filter fb[] = {{0x100, CAN_SFF_MASK}};
    a->set_filters(fa);
    b->set_filters(fb);
    std::thread echo([&] {
      can::RxFrame rx{};
      while (!stop) {
        if (b->receive(rx, 50) != can::Status::ok) continue;
        rx.frame.can_id = 0x101;
        (void)b->send(rx.frame);
      }
    });
    node::LatencyHistogram h;
    uint64_t lost = 0;
    const int64_t end = node::monotonic_ns() + static_cast<int64_t>(duration_s * 1e9);
    can_frame f{};
    f.can_id = 0x100;
    f.can_dlc = 8;
    while (node::monotonic_ns() < end) {
      const int64_t t0 = node::monotonic_ns();
      if (a->send(f) != can::Status::ok) {
        ++lost;
        continue;
      }
      can::RxFrame rx{};
      if (a->receive(rx, 100) == can::Status::ok) {
        h.add(node::monotonic_ns() - t0);
      } else {
        ++lost;
      }
    }
    stop = true;
    echo.join();
    j = stats_us(h);
    j["backend"] = spec_in == "auto" && server ? "userspace bus (in-process server)" : spec;
    j["lost"] = lost;
  } catch (const std::exception& e) {
    j = {{"error", std::string("CAN round trip: ") + e.what()}};
  }
  stop = true;
  if (server_thread.joinable()) server_thread.join();
  return j;
}

// A shipped scenario with another duration and time block, written into dir.
std::filesystem::path variant(const std::filesystem::path& src, const std::filesystem::path& dir,
                              const std::string& name, double duration_s, const std::string& time) {
  std::istringstream in(read_text(src));
  std::ostringstream out;
  bool in_time = false;
  for (std::string line; std::getline(in, line);) {
    if (in_time) {
      if (!line.empty() && (line[0] == ' ' || line[0] == '\t')) continue;
      in_time = false;
    }
    if (line.rfind("time:", 0) == 0) {
      in_time = line.find('{') == std::string::npos;
      continue;
    }
    if (line.rfind("duration_s:", 0) == 0) {
      out << "duration_s: " << duration_s << "\ntime: " << time << "\n";
      continue;
    }
    if (line.rfind("scenario:", 0) == 0) {
      out << "scenario: " << name << "\n";
      continue;
    }
    if (line.rfind("spacecraft:", 0) == 0) {
      const auto rel = line.substr(line.find(':') + 1);
      const auto start = rel.find_first_not_of(' ');
      out << "spacecraft: " << (src.parent_path() / rel.substr(start)).lexically_normal().string() << "\n";
      continue;
    }
    out << line << "\n";
  }
  const auto path = dir / (name + ".yaml");
  std::ofstream(path) << out.str();
  return path;
}

json run_hil(const std::filesystem::path& hil, const std::filesystem::path& scenario, const std::filesystem::path& out,
             const std::string& can, int domain, bool& ok, const std::filesystem::path& secure = {}) {
  const std::string cmd = "'" + hil.string() + "' run '" + scenario.string() + "' --out '" + out.string() +
                          "' --can '" + can + "' --domain " + std::to_string(domain) + " --no-progress --no-plots" +
                          (secure.empty() ? std::string() : " --secure '" + secure.string() + "'");
  const auto r = capture(cmd);
  std::ifstream in(out / "summary.json");
  json s = json::object();
  try {
    if (in) s = json::parse(in);
  } catch (const std::exception&) {
  }
  // A benchmark run counts when it ran to its end with every node exiting 0; its pass criteria
  // (written for the shipped rates) are reported, not required: at 1 kHz control the skeleton's
  // five frames per tick load the bus past its 50 % criterion, which is itself a finding.
  const auto& m = s.value("metrics", json::object());
  ok = s.is_object() && s.contains("metrics") && m.value("nodes_failed", 1) == 0 && !s.contains("failure");
  if (!ok) spdlog::error("bench run {} failed (exit {}):\n{}", scenario.filename().string(), r.rc, r.text);
  return s;
}

json loop_figures(const json& s) {
  const json m = s.value("metrics", json::object());
  json j = json::object();
  j["criteria_passed"] = s.value("passed", false);
  for (const auto& c : s.value("criteria", json::array())) {
    if (!c.value("passed", true)) j["criteria_failed"].push_back(c.value("name", "?"));
  }
  for (const char* k : {"tick_wake_p50_us", "tick_wake_p99_us", "tick_wake_p999_us", "tick_wake_max_us",
                        "tick_wake_count", "tick_exec_p50_us", "tick_exec_p99_us", "tick_exec_p999_us",
                        "tick_exec_max_us", "tick_exec_count", "tick_deadline_misses", "tick_overruns", "stack_max_rss_MB",
                        "stack_cpu_s", "realtime_factor", "wall_time_s", "sim_time_s",
                        "e2e_command_to_telemetry_p50_us", "e2e_command_to_telemetry_p99_us",
                        "e2e_command_to_telemetry_p999_us", "e2e_command_to_telemetry_max_us",
                        "e2e_command_to_telemetry_count", "can_bus_load_pct"}) {
    if (m.contains(k)) j[k] = m[k];
  }
  return j;
}

// A figure: its value (a ratio or a rate measured in this run), its target, whether it is met,
// the formula it came from and the raw numbers (p50 / p99 / p99.9 / max) behind it.
json figure(const json& value, const std::string& target, bool met, const std::string& from, json raw) {
  return {{"value", value},
          {"target", target},
          {"met", value.is_null() ? json(nullptr) : json(met)},
          {"from", from},
          {"raw", std::move(raw)}};
}

// <prefix>p50_us / p99_us / p999_us / max_us / count of a run's metrics (null when absent).
json pcts(const json& m, const std::string& prefix) {
  json j = json::object();
  for (const char* s : {"p50_us", "p99_us", "p999_us", "max_us", "count"}) {
    const std::string k = prefix + s;
    j[s] = m.contains(k) ? m[k] : json(nullptr);
  }
  return j;
}

// The one-way and round-trip percentiles of a ddsperf floor measurement.
json ddsperf_pcts(const json& d) {
  if (d.contains("error")) return {{"error", d["error"]}};
  json j = json::object();
  for (const char* s : {"one_way_p50_us", "one_way_p90_us", "one_way_p99_us", "one_way_p999_us", "one_way_max_us",
                        "roundtrip_p50_us", "roundtrip_p90_us", "roundtrip_p99_us", "roundtrip_p999_us",
                        "roundtrip_max_us", "count"}) {
    j[s] = d.contains(s) ? d[s] : json(nullptr);
  }
  return j;
}

double num(const json& j, const char* k) { return j.contains(k) && j[k].is_number() ? j[k].get<double>() : std::nan(""); }

// ---- Histogram plots ----

// A latency histogram as bins [us]: lower edge, upper edge, samples.
struct Bins {
  std::vector<std::array<double, 3>> rows;
  uint64_t count = 0;
  std::string source;
};

// A node's histogram ({"unit": "ns", "count": N, "buckets": [[upper_edge_ns, samples], ...]},
// LatencyHistogram's log-linear buckets) as bins.
Bins bins_of_node(const json& h, const std::string& source) {
  Bins b;
  b.source = source;
  for (const auto& e : h.at("buckets")) {
    const auto upper = e.at(0).get<uint64_t>();
    const auto n = e.at(1).get<double>();
    const std::size_t i = node::LatencyHistogram::index(upper);
    const uint64_t lower = i == 0 ? 0 : node::LatencyHistogram::upper_edge(i - 1) + 1;
    b.rows.push_back({static_cast<double>(lower) * 1e-3, static_cast<double>(upper + 1) * 1e-3, n});
    b.count += static_cast<uint64_t>(n);
  }
  return b;
}

// cyclictest's 1 us buckets as bins (bucket k holds latencies in [k, k+1) us).
Bins bins_of_cyclictest(const UsBuckets& raw) {
  Bins b;
  b.source = "floor/cyclictest.txt (histogram)";
  for (const auto& [us, n] : raw) {
    b.rows.push_back({static_cast<double>(us), static_cast<double>(us + 1), static_cast<double>(n)});
    b.count += n;
  }
  return b;
}

// The histogram `key` of the node of type `type` in RUN/nodes/*.json; nullopt with the reason.
std::optional<Bins> node_histogram(const std::filesystem::path& run, const std::string& type, const std::string& key,
                                   std::string& why) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(run / "nodes", ec)) {
    if (e.path().extension() == ".json") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  bool typed = false;
  for (const auto& f : files) {
    json j;
    try {
      j = json::parse(read_text(f));
    } catch (const std::exception&) {
      continue;
    }
    if (!j.is_object() || j.value("type", "") != type) continue;
    typed = true;
    const auto& hs = j.value("histograms", json::object());
    if (!hs.is_object() || !hs.contains(key)) continue;
    try {
      const auto src = run.filename().string() + "/nodes/" + f.filename().string() + ": histograms." + key;
      Bins b = bins_of_node(hs[key], src);
      if (b.count > 0) return b;
    } catch (const std::exception& e) {
      why = f.string() + ": histograms." + key + ": " + e.what();
      return std::nullopt;
    }
  }
  why = typed ? "no " + type + " node in " + (run / "nodes").string() + " has histograms." + key
              : "no " + type + " node file in " + (run / "nodes").string();
  return std::nullopt;
}

// DIR/NAME: the bins with their density and the fraction of samples at or above each lower edge.
void write_dat(const std::filesystem::path& file, const Bins& b, const std::string& what) {
  std::ofstream out(file);
  out << "# " << what << "\n# source: " << b.source << "\n# samples: " << b.count << "\n"
      << "# lower_us upper_us mid_us samples samples_per_us fraction_at_or_above_lower\n";
  double before = 0;
  for (const auto& [lo, hi, n] : b.rows) {
    const double mid = lo > 0 ? std::sqrt(lo * hi) : hi / 2.0;
    const double at_or_above = b.count ? (static_cast<double>(b.count) - before) / static_cast<double>(b.count) : 0.0;
    out << lo << " " << hi << " " << mid << " " << n << " " << n / (hi - lo) << " " << at_or_above << "\n";
    before += n;
  }
}

struct Series {
  std::string dat;    // data file (in DIR)
  std::string title;  // legend
  std::string color;  // "#rrggbb"
  const Bins* bins;
};
struct Marker {
  double x;  // [us]
  std::string label;
  std::string color;
};

std::string fmt_us(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 10 ? "%.1f" : "%.0f", v);
  return buf;
}

// Two panels side by side, both log-log: the histograms as density (samples per us, so bins
// of different widths compare) and the fraction of samples above x (the tail).
void gp_plot(std::ostream& gp, const std::string& png, const std::string& title, const std::string& xlabel,
             const std::vector<Series>& series, const std::vector<Marker>& markers) {
  double dens_min = 1e300, frac_min = 1.0, x_min = 1e300, x_max = 0;
  for (const auto& s : series) {
    for (const auto& [lo, hi, n] : s.bins->rows) {
      dens_min = std::min(dens_min, n / (hi - lo));
      x_min = std::min(x_min, lo > 0 ? lo : hi / 2);
      x_max = std::max(x_max, hi);
    }
    if (s.bins->count) frac_min = std::min(frac_min, 1.0 / static_cast<double>(s.bins->count));
  }
  for (const auto& m : markers) {
    if (m.x > 0) {
      x_min = std::min(x_min, m.x);
      x_max = std::max(x_max, m.x);
    }
  }
  const double ylo = dens_min / 2;
  gp << "\n# " << png << "\nset output '" << png << "'\n"
     << "set multiplot layout 1,2 title \"" << title << "\"\n"
     << "set xrange [" << x_min / 1.5 << ":" << x_max * 1.5 << "]\n"
     << "set xlabel \"" << xlabel << "\"\n";
  int id = 1;
  for (const auto& m : markers) {
    if (!(m.x > 0)) continue;
    gp << "set arrow " << id << " from " << m.x << ", graph 0 to " << m.x << ", graph 1 nohead dt 2 lw 1.5 lc rgb \""
       << m.color << "\"\n"
       << "set label " << id << " \"" << m.label << "\" at " << m.x << ", graph 0.02 left rotate by 90 offset -0.9,0 tc rgb \""
       << m.color << "\" font \",8\"\n";
    ++id;
  }
  gp << "set ylabel \"samples per us\"\nset yrange [" << ylo << ":*]\nplot ";
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    gp << (i ? ", \\\n     " : "") << "'" << s.dat << "' using 3:5:1:2:(" << ylo
       << "):5 with boxxyerror fc rgb \"" << s.color << "\" title \"" << s.title << "\"";
  }
  // The tail panel: a series with one bin is a single point, no line (gnuplot stops at a plot
  // with nothing to draw), so it is left out there.
  gp << "\nset ylabel \"fraction of samples at or above x\"\nset yrange [" << frac_min / 2 << ":1.5]\nplot ";
  bool first = true;
  for (const auto& s : series) {
    if (s.bins->rows.size() < 2) continue;
    gp << (first ? "" : ", \\\n     ") << "'" << s.dat << "' using ($1 > 0 ? $1 : 1/0):6 with steps lw 2 lc rgb \"" << s.color
       << "\" title \"" << s.title << "\"";
    first = false;
  }
  if (first) gp << "1 notitle lc rgb \"white\"";
  gp << "\nunset multiplot\nunset arrow\nunset label\n";
}

// The histogram PNGs (and their .dat files and plots.gp) in DIR. Returns bench.json's "plots":
// {name: png, ...}, with "error" when gnuplot is missing or failed or a histogram is missing.
json make_plots(const std::filesystem::path& dir, const json& bench, const UsBuckets& cyclictest_raw) {
  if (dir.string().find_first_of("'\"") != std::string::npos) {
    return {{"error", "output directory name has a quote; gnuplot paths cannot hold it"}};
  }
  json plots = json::object();
  std::vector<std::string> problems;
  std::vector<std::string> dats;
  auto hist = [&](const char* run, const char* type, const char* key, const char* dat,
                  const std::string& what) -> std::optional<Bins> {
    std::string why;
    auto b = node_histogram(dir / run, type, key, why);
    if (!b) {
      problems.push_back(why);
      return std::nullopt;
    }
    write_dat(dir / dat, *b, what);
    dats.emplace_back(dat);
    return b;
  };
  const auto wake1k = hist("realtime_1khz", "dynamics", "tick_wake", "wakeup_1khz.dat",
                           "wake-up latency of the 1 kHz real-time loop");
  std::optional<Bins> ct;
  if (!cyclictest_raw.empty()) {
    ct = bins_of_cyclictest(cyclictest_raw);
    write_dat(dir / "wakeup_cyclictest.dat", *ct, "cyclictest wake-up latency at a 1 ms period");
    dats.emplace_back("wakeup_cyclictest.dat");
  } else {
    problems.push_back("no cyclictest histogram");
  }
  const auto exec100 = hist("realtime_100hz", "dynamics", "tick_exec", "tick_exec_100hz.dat",
                            "tick execution time, 100 Hz control, 1 kHz physics");
  const auto exec1k = hist("realtime_1khz", "dynamics", "tick_exec", "tick_exec_1khz.dat",
                           "tick execution time, 1 kHz control, 1 kHz physics");
  const auto e2e = hist("realtime_100hz", "adcs", "e2e_command_to_telemetry", "e2e_100hz.dat",
                        "end-to-end wheel command -> wheel telemetry latency, 100 Hz control");

  const auto& tb = bench["testbed"];
  const auto& fl = bench["floor"];
  std::ostringstream gp;
  const bool cairo = capture("gnuplot -e 'set terminal pngcairo' </dev/null").rc == 0;
  gp << "# The histograms of hil bench: cd to this directory and run `gnuplot plots.gp`.\n"
     << (cairo ? "set terminal pngcairo size 1400,560 noenhanced font \",10\"\n"
               : "set terminal png size 1400,560 noenhanced\n")
     << "set grid\nset logscale xy\nset key top right font \",9\"\n"
     << "set style fill transparent solid 0.35 noborder\n";
  std::vector<std::pair<std::string, std::string>> made;  // name, png
  const std::string red = "#c0392b", blue = "#2471a3", green = "#1e8449", grey = "#555555";

  {
    std::vector<Series> s;
    std::vector<Marker> mk;
    if (wake1k) {
      const double p = num(tb["realtime_1khz"], "tick_wake_p999_us");
      s.push_back({"wakeup_1khz.dat", "testbed 1 kHz loop (" + std::to_string(wake1k->count) + " ticks)", red, &*wake1k});
      mk.push_back({p, "testbed p99.9 " + fmt_us(p) + " us", red});
    }
    if (ct) {
      const double p = num(fl["cyclictest"], "p999_us");
      s.push_back({"wakeup_cyclictest.dat", "cyclictest (" + std::to_string(ct->count) + " wake-ups)", blue, &*ct});
      mk.push_back({p, "cyclictest p99.9 " + fmt_us(p) + " us", blue});
    }
    if (!s.empty()) {
      gp_plot(gp, "wakeup_vs_cyclictest.png", "Wake-up latency at a 1 ms period: the testbed's 1 kHz loop and cyclictest",
              "wake-up latency [us]", s, mk);
      made.emplace_back("wakeup_vs_cyclictest", "wakeup_vs_cyclictest.png");
    }
  }
  {
    std::vector<Series> s;
    if (exec100) s.push_back({"tick_exec_100hz.dat", "100 Hz control (" + std::to_string(exec100->count) + " ticks)", green, &*exec100});
    if (exec1k) s.push_back({"tick_exec_1khz.dat", "1 kHz control (" + std::to_string(exec1k->count) + " ticks)", red, &*exec1k});
    if (!s.empty()) {
      gp_plot(gp, "tick_exec.png", "Tick execution time of the real-time loop (1 kHz physics)", "execution time [us]", s,
              {{1000.0, "1 kHz period", red}, {10000.0, "100 Hz period", green}});
      made.emplace_back("tick_exec", "tick_exec.png");
    }
  }
  if (e2e) {
    const double one_way = num(fl["ddsperf"], "one_way_p50_us");
    const double p50 = num(tb["realtime_100hz"], "e2e_command_to_telemetry_p50_us");
    const double p999 = num(tb["realtime_100hz"], "e2e_command_to_telemetry_p999_us");
    gp_plot(gp, "e2e_latency.png", "Wheel command -> wheel telemetry, 100 Hz control, against the DDS floor",
            "end-to-end latency [us]",
            {{"e2e_100hz.dat", "command -> telemetry (" + std::to_string(e2e->count) + " commands)", blue, &*e2e}},
            {{one_way, "ddsperf one-way p50 " + fmt_us(one_way) + " us", grey},
             {4 * one_way, "4 x ddsperf one-way p50 (p50 target)", grey},
             {1000.0, "1 ms = 10 % of the period (p99.9 target)", red},
             {p50, "e2e p50 " + fmt_us(p50) + " us", blue},
             {p999, "e2e p99.9 " + fmt_us(p999) + " us", blue}});
    made.emplace_back("e2e_latency", "e2e_latency.png");
  }
  std::ofstream(dir / "plots.gp") << gp.str();

  auto error = [&](std::string e) {
    for (const auto& p : problems) e += "; " + p;
    return e;
  };
  if (made.empty()) return {{"error", error("no histogram to plot")}};
  if (!have("gnuplot")) return {{"error", error("gnuplot not found (apt-get install gnuplot-nox)")}};
  for (const auto& [name, png] : made) std::filesystem::remove(dir / png);
  const auto log = dir / "plots.log";
  const std::string err = run_to_end({"gnuplot", "-e", "cd '" + dir.string() + "'", (dir / "plots.gp").string()}, {}, log,
                                     std::chrono::seconds(60));
  if (!err.empty()) return {{"error", error("gnuplot: " + err)}};
  for (const auto& [name, png] : made) {
    const std::string head = read_text(dir / png).substr(0, 8);
    if (head.rfind("\x89PNG", 0) != 0) {
      problems.push_back("gnuplot wrote no " + png);
      continue;
    }
    plots[name] = png;
  }
  if (!problems.empty()) {
    std::string e;
    for (const auto& p : problems) e += (e.empty() ? "" : "; ") + p;
    plots["error"] = e;
  }
  plots["data"] = dats;
  plots["script"] = "plots.gp";
  return plots;
}

}  // namespace

int run_bench(const BenchOptions& o) {
  if (o.out.empty()) {
    std::fprintf(stderr, "hil bench: --out DIR is required\n");
    return 2;
  }
  if (!(o.duration_s >= 1.0) || !(o.lockstep_sim_s >= 1.0)) {
    std::fprintf(stderr, "hil bench: --duration and --lockstep-sim must be at least 1 s\n");
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out / "scenarios", ec);
  if (!ec) std::filesystem::create_directories(o.out / "floor", ec);
  if (ec) {
    std::fprintf(stderr, "hil bench: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
    return 2;
  }
  const auto dir = std::filesystem::absolute(o.out).lexically_normal();
  const auto bin = o.bin_dir.empty() ? std::filesystem::read_symlink("/proc/self/exe").parent_path() : o.bin_dir;
  const auto hil = bin / "hil";
  const std::filesystem::path cfg = std::filesystem::path(HIL_SOURCE_DIR) / "config" / "scenarios";
  json bench{{"host_cpus", std::thread::hardware_concurrency()}, {"duration_s", o.duration_s}, {"domain", o.domain}};
  auto step = [](const char* what) { std::fprintf(stderr, "hil bench: %s\n", what); };

  step("floor: cyclictest at 1 kHz");
  UsBuckets ct_raw;
  bench["floor"]["cyclictest"] = cyclictest(o.duration_s, dir / "floor" / "cyclictest.txt", ct_raw);
  step("floor: ddsperf ping-pong between two processes");
  bench["floor"]["ddsperf"] = ddsperf_cross_process(o.domain, o.duration_s, "", dir / "floor", "cross_process");
  step("floor: ddsperf ping-pong between two processes, one ping every 10 ms");
  bench["floor"]["ddsperf_paced_100hz"] = ddsperf_cross_process(o.domain, o.duration_s, "100Hz", dir / "floor", "paced_100hz");
  step("floor: ddsperf ping-pong in one process");
  bench["floor"]["ddsperf_in_process"] = ddsperf_in_process(o.domain, o.duration_s, dir / "floor");
  step("floor: raw CAN frame round trip");
  bench["floor"]["can_round_trip"] = can_round_trip(o.can, std::min(o.duration_s, 5.0));

  bool all_ok = true;
  bool ok = false;
  step("testbed: zhang_hao_damping in lockstep, 1 kHz physics, 100 Hz control");
  const auto lock = variant(cfg / "zhang_hao_damping.yaml", dir / "scenarios", "bench_lockstep_100hz",
                            o.lockstep_sim_s, "{mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 100}");
  const json sl = run_hil(hil, lock, dir / "lockstep_100hz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["lockstep_100hz"] = loop_figures(sl);
  if (!o.secure.empty()) {
    // The cost of DDS Security, as ratios against the plain figures of this run: the same
    // lockstep run and the same ddsperf ping-pong, secured.
    step("security: zhang_hao_damping in lockstep again, every node with DDS Security");
    const json ss = run_hil(hil, lock, dir / "lockstep_100hz_secure", o.can, static_cast<int>(o.domain), ok, o.secure);
    all_ok &= ok;
    step("security: ddsperf ping-pong between two processes, secured");
    const json dsec = ddsperf_cross_process(o.domain, o.duration_s, "", dir / "floor", "cross_process_secure", o.secure);
    json sec{{"lockstep_100hz", loop_figures(ss)}, {"ddsperf", dsec}};
    const json plain_m = sl.value("metrics", json::object()), sec_m = ss.value("metrics", json::object());
    auto ratio = [](const json& a, const json& b, const char* k) {
      return a.contains(k) && b.contains(k) && a[k].is_number() && b[k].is_number() && a[k].get<double>() > 0
                 ? json(b[k].get<double>() / a[k].get<double>())
                 : json(nullptr);
    };
    sec["ratio_secure_over_plain"] = {
        {"lockstep_wall_time", ratio(plain_m, sec_m, "wall_time_s")},
        {"e2e_command_to_telemetry_p50", ratio(plain_m, sec_m, "e2e_command_to_telemetry_p50_us")},
        {"e2e_command_to_telemetry_p99", ratio(plain_m, sec_m, "e2e_command_to_telemetry_p99_us")},
        {"ddsperf_round_trip_p50", ratio(bench["floor"]["ddsperf"], dsec, "roundtrip_p50_us")},
        {"ddsperf_round_trip_p99", ratio(bench["floor"]["ddsperf"], dsec, "roundtrip_p99_us")}};
    bench["security"] = sec;
  }
  const std::string rt = "{mode: realtime, time_scale: 1, physics_rate_hz: 1000, control_rate_hz: ";
  step("testbed: skeleton in real time, 1 kHz physics, 100 Hz control");
  const auto rt100 = variant(cfg / "two_wheel_damping.yaml", dir / "scenarios", "bench_realtime_100hz",
                             o.duration_s, rt + "100, rt_priority: 80}");
  const json s100 = run_hil(hil, rt100, dir / "realtime_100hz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["realtime_100hz"] = loop_figures(s100);
  step("testbed: skeleton in real time, 1 kHz physics, 1 kHz control");
  const auto rt1k = variant(cfg / "two_wheel_damping.yaml", dir / "scenarios", "bench_realtime_1khz",
                            o.duration_s, rt + "1000, rt_priority: 80}");
  const json s1k = run_hil(hil, rt1k, dir / "realtime_1khz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["realtime_1khz"] = loop_figures(s1k);

  // The figures: ratios against the floor measured in this run, each with its raw numbers.
  json f = json::object();
  const auto& m1 = bench["testbed"]["realtime_1khz"];
  const auto& ml = bench["testbed"]["lockstep_100hz"];
  const auto& m100 = bench["testbed"]["realtime_100hz"];
  const auto& ct = bench["floor"]["cyclictest"];
  const auto& dd = bench["floor"]["ddsperf"];
  const auto& dd_in = bench["floor"]["ddsperf_in_process"];
  const auto& dd_paced = bench["floor"]["ddsperf_paced_100hz"];

  const json speed = ml.contains("realtime_factor") ? ml["realtime_factor"] : json(nullptr);
  f["lockstep_speedup"] =
      figure(speed, ">= 100", speed.is_number() && speed.get<double>() >= 100.0,
             "testbed.lockstep_100hz.realtime_factor (sim time / wall time)",
             {{"sim_time_s", ml.value("sim_time_s", json(nullptr))}, {"wall_time_s", ml.value("wall_time_s", json(nullptr))}});

  json wake = nullptr;
  if (num(ct, "p999_us") > 0 && num(m1, "tick_wake_p999_us") >= 0) wake = num(m1, "tick_wake_p999_us") / num(ct, "p999_us");
  f["wakeup_p999_vs_cyclictest"] =
      figure(wake, "<= 1.5", wake.is_number() && wake.get<double>() <= 1.5,
             "testbed.realtime_1khz.tick_wake_p999_us / floor.cyclictest.p999_us",
             {{"testbed_tick_wake", pcts(m1, "tick_wake_")}, {"cyclictest", pcts(ct, "")}});

  auto miss_rate = [&](const json& m, const char* run) {
    json v = nullptr;
    if (num(m, "tick_deadline_misses") >= 0 && num(m, "tick_wake_count") > 0) {
      v = num(m, "tick_deadline_misses") / num(m, "tick_wake_count");
    }
    return figure(v, "reported", true, std::string("testbed.") + run + ".tick_deadline_misses / tick_wake_count",
                  {{"tick_deadline_misses", m.value("tick_deadline_misses", json(nullptr))},
                   {"tick_overruns", m.value("tick_overruns", json(nullptr))},
                   {"ticks", m.value("tick_wake_count", json(nullptr))},
                   {"tick_exec", pcts(m, "tick_exec_")},
                   {"tick_wake", pcts(m, "tick_wake_")}});
  };
  f["deadline_miss_rate_1khz"] = miss_rate(m1, "realtime_1khz");
  f["deadline_miss_rate_100hz"] = miss_rate(m100, "realtime_100hz");

  const double e2e_p50 = num(m100, "e2e_command_to_telemetry_p50_us");
  json e2e = nullptr, e2e999 = nullptr;
  if (num(dd, "one_way_p50_us") > 0 && e2e_p50 >= 0) e2e = e2e_p50 / num(dd, "one_way_p50_us");
  if (num(m100, "e2e_command_to_telemetry_p999_us") >= 0) {
    e2e999 = num(m100, "e2e_command_to_telemetry_p999_us") / 10000.0;  // of a 10 ms period
  }
  json reference = json::object();
  if (num(dd_in, "one_way_p50_us") > 0 && e2e_p50 >= 0) reference["vs_in_process_one_way_p50"] = e2e_p50 / num(dd_in, "one_way_p50_us");
  if (num(dd_paced, "one_way_p50_us") > 0 && e2e_p50 >= 0) {
    reference["vs_paced_100hz_one_way_p50"] = e2e_p50 / num(dd_paced, "one_way_p50_us");
  }
  f["e2e_p50_vs_ddsperf"] =
      figure(e2e, "<= 4", e2e.is_number() && e2e.get<double>() <= 4.0,
             "testbed.realtime_100hz.e2e_command_to_telemetry_p50_us / floor.ddsperf.one_way_p50_us (two processes)",
             {{"testbed_e2e_command_to_telemetry", pcts(m100, "e2e_command_to_telemetry_")},
              {"ddsperf_two_processes", ddsperf_pcts(dd)},
              {"ddsperf_in_process", ddsperf_pcts(dd_in)},
              {"ddsperf_paced_100hz", ddsperf_pcts(dd_paced)},
              {"can_round_trip", pcts(bench["floor"]["can_round_trip"], "")},
              {"same_p50_against", reference}});
  f["e2e_p999_vs_control_period"] =
      figure(e2e999, "<= 0.1", e2e999.is_number() && e2e999.get<double>() <= 0.1,
             "testbed.realtime_100hz.e2e_command_to_telemetry_p999_us / 10 ms",
             {{"testbed_e2e_command_to_telemetry", pcts(m100, "e2e_command_to_telemetry_")}, {"control_period_us", 10000}});

  const json rss = m1.contains("stack_max_rss_MB") ? m1["stack_max_rss_MB"] : json(nullptr);
  json per_node = json::object();
  for (const auto& n : s1k.value("nodes", json::array())) {
    if (n.contains("resources") && n["resources"].contains("max_rss_kB")) {
      per_node[n.value("name", "?")] = n["resources"]["max_rss_kB"].get<double>() / 1024.0;
    }
  }
  f["stack_rss_MB"] = figure(rss, "<= 80", rss.is_number() && rss.get<double>() <= 80.0,
                             "testbed.realtime_1khz.stack_max_rss_MB (sum of the nodes' peaks)", {{"node_max_rss_MB", per_node}});
  bench["figures"] = f;

  step("plots: histograms with gnuplot");
  bench["plots"] = make_plots(dir, bench, ct_raw);

  std::ofstream(dir / "bench.json") << bench.dump(2) << "\n";
  std::printf("hil bench: %s\n", (dir / "bench.json").c_str());
  for (const auto& [k, v] : f.items()) {
    std::printf("  %-28s %-14s target %-8s %s\n", k.c_str(),
                v["value"].is_null() ? "(not measured)" : v["value"].dump().substr(0, 12).c_str(),
                v["target"].get<std::string>().c_str(),
                v["met"].is_null() ? "" : (v["met"].get<bool>() ? "met" : "not met"));
  }
  if (bench.contains("security")) {
    for (const auto& [k, v] : bench["security"]["ratio_secure_over_plain"].items()) {
      std::printf("  security: %-32s %s x plain\n", k.c_str(), v.is_null() ? "(not measured)" : v.dump().substr(0, 6).c_str());
    }
  }
  if (bench["plots"].contains("error")) std::printf("  plots: %s\n", bench["plots"]["error"].get<std::string>().c_str());
  for (const auto& [k, v] : bench["plots"].items()) {
    if (v.is_string() && k != "error" && k != "script") std::printf("  plot %s\n", (dir / v.get<std::string>()).c_str());
  }
  return all_ok ? 0 : 1;
}

}  // namespace hil::launcher
