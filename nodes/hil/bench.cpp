#include "nodes/hil/bench.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>
#include <vector>

#include "bus/can/channel.hpp"
#include "bus/can/sim_bus.hpp"
#include "bus/dds/dds.hpp"
#include "nodes/common/loop_timing.hpp"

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

// cyclictest at a 1 ms period, one thread, SCHED_FIFO 80, memory locked; its histogram [us].
json cyclictest(double duration_s) {
  if (!have("cyclictest")) return {{"error", "cyclictest not found (apt-get install rt-tests)"}};
  const auto r = capture("cyclictest -m -q -p 80 -i 1000 -t 1 -h 20000 -D " +
                         std::to_string(static_cast<int>(std::max(1.0, duration_s))) + "s");
  if (r.rc != 0) return {{"error", "cyclictest failed: " + r.text.substr(0, 300)}};
  node::LatencyHistogram h;
  std::istringstream in(r.text);
  uint64_t overflows = 0;
  for (std::string line; std::getline(in, line);) {
    unsigned long us = 0, n = 0;
    if (line.size() > 7 && line[0] != '#' && std::sscanf(line.c_str(), "%lu %lu", &us, &n) == 2) {
      for (unsigned long i = 0; i < n; ++i) h.add(static_cast<int64_t>(us) * 1000);
    } else if (line.rfind("# Histogram Overflows:", 0) == 0) {
      overflows = std::strtoull(line.c_str() + 22, nullptr, 10);
    }
  }
  json j = stats_us(h);
  j["period_us"] = 1000;
  j["overflows_above_20ms"] = overflows;
  j["command"] = "cyclictest -m -q -p 80 -i 1000 -t 1 -h 20000 -D <s>";
  return j;
}

// ddsperf ping-pong in one process on the loopback configuration; ddsperf reports round trips.
json ddsperf(double duration_s) {
  if (!have("ddsperf")) return {{"error", "ddsperf not found (apt-get install cyclonedds-tools)"}};
  const std::string cmd = "CYCLONEDDS_URI='" + std::string(dds::kLoopbackConfig) + "' ddsperf -L -D " +
                          std::to_string(static_cast<int>(std::max(2.0, duration_s))) + " ping pong";
  const auto r = capture(cmd);
  const std::regex re(R"(size \d+ mean ([0-9.]+)us min ([0-9.]+)us 50% ([0-9.]+)us 90% ([0-9.]+)us 99% ([0-9.]+)us max ([0-9.]+)us cnt (\d+))");
  json last;
  std::istringstream in(r.text);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      last = {{"roundtrip_mean_us", std::stod(m[1])}, {"roundtrip_p50_us", std::stod(m[3])},
              {"roundtrip_p90_us", std::stod(m[4])},  {"roundtrip_p99_us", std::stod(m[5])},
              {"roundtrip_max_us", std::stod(m[6])},  {"count_last_second", std::stoull(m[7])}};
    }
  }
  if (last.is_null()) return {{"error", "no latency line from ddsperf: " + r.text.substr(0, 300)}};
  // One way = half the round trip (the two directions are symmetric on loopback).
  last["one_way_p50_us"] = last["roundtrip_p50_us"].get<double>() / 2.0;
  last["command"] = "ddsperf -L -D <s> ping pong (loopback configuration)";
  return last;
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

std::string read_text(const std::filesystem::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::string text;
  char buf[4096];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) text.append(buf, static_cast<std::size_t>(in.gcount()));
  return text;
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
             const std::string& can, int domain, bool& ok) {
  const std::string cmd = "'" + hil.string() + "' run '" + scenario.string() + "' --out '" + out.string() +
                          "' --can '" + can + "' --domain " + std::to_string(domain) + " --no-progress --no-plots";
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
                        "tick_exec_max_us", "tick_deadline_misses", "tick_overruns", "stack_max_rss_MB",
                        "stack_cpu_s", "realtime_factor", "wall_time_s", "sim_time_s",
                        "e2e_command_to_telemetry_p50_us", "e2e_command_to_telemetry_p99_us",
                        "e2e_command_to_telemetry_p999_us", "e2e_command_to_telemetry_max_us",
                        "e2e_command_to_telemetry_count", "can_bus_load_pct"}) {
    if (m.contains(k)) j[k] = m[k];
  }
  return j;
}

json figure(const json& value, const std::string& target, bool met, const std::string& from) {
  return {{"value", value}, {"target", target}, {"met", value.is_null() ? json(nullptr) : json(met)}, {"from", from}};
}

}  // namespace

int run_bench(const BenchOptions& o) {
  if (o.out.empty()) {
    std::fprintf(stderr, "hil bench: --out DIR is required\n");
    return 2;
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out / "scenarios", ec);
  if (ec) {
    std::fprintf(stderr, "hil bench: cannot create %s: %s\n", o.out.c_str(), ec.message().c_str());
    return 2;
  }
  const auto bin = o.bin_dir.empty() ? std::filesystem::read_symlink("/proc/self/exe").parent_path() : o.bin_dir;
  const auto hil = bin / "hil";
  const std::filesystem::path cfg = std::filesystem::path(HIL_SOURCE_DIR) / "config" / "scenarios";
  json bench{{"host_cpus", std::thread::hardware_concurrency()}, {"duration_s", o.duration_s}};
  auto step = [](const char* what) { std::fprintf(stderr, "hil bench: %s\n", what); };

  step("floor: cyclictest at 1 kHz");
  bench["floor"]["cyclictest"] = cyclictest(o.duration_s);
  step("floor: ddsperf ping-pong");
  bench["floor"]["ddsperf"] = ddsperf(o.duration_s);
  step("floor: raw CAN frame round trip");
  bench["floor"]["can_round_trip"] = can_round_trip(o.can, std::min(o.duration_s, 5.0));

  bool all_ok = true;
  bool ok = false;
  step("testbed: zhang_hao_damping in lockstep, 1 kHz physics, 100 Hz control");
  const auto lock = variant(cfg / "zhang_hao_damping.yaml", o.out / "scenarios", "bench_lockstep_100hz",
                            o.lockstep_sim_s, "{mode: lockstep, physics_rate_hz: 1000, control_rate_hz: 100}");
  const json sl = run_hil(hil, lock, o.out / "lockstep_100hz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["lockstep_100hz"] = loop_figures(sl);
  const std::string rt = "{mode: realtime, time_scale: 1, physics_rate_hz: 1000, control_rate_hz: ";
  step("testbed: skeleton in real time, 1 kHz physics, 100 Hz control");
  const auto rt100 = variant(cfg / "two_wheel_damping.yaml", o.out / "scenarios", "bench_realtime_100hz",
                             o.duration_s, rt + "100, rt_priority: 80}");
  const json s100 = run_hil(hil, rt100, o.out / "realtime_100hz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["realtime_100hz"] = loop_figures(s100);
  step("testbed: skeleton in real time, 1 kHz physics, 1 kHz control");
  const auto rt1k = variant(cfg / "two_wheel_damping.yaml", o.out / "scenarios", "bench_realtime_1khz",
                            o.duration_s, rt + "1000, rt_priority: 80}");
  const json s1k = run_hil(hil, rt1k, o.out / "realtime_1khz", o.can, static_cast<int>(o.domain), ok);
  all_ok &= ok;
  bench["testbed"]["realtime_1khz"] = loop_figures(s1k);

  // The figures: ratios against the floor measured in this run.
  json f = json::object();
  const auto& m1 = bench["testbed"]["realtime_1khz"];
  const auto& ml = bench["testbed"]["lockstep_100hz"];
  const auto& m100 = bench["testbed"]["realtime_100hz"];
  const json speed = ml.contains("realtime_factor") ? ml["realtime_factor"] : json(nullptr);
  f["lockstep_speedup"] = figure(speed, ">= 100", speed.is_number() && speed.get<double>() >= 100.0,
                                 "testbed.lockstep_100hz.realtime_factor (sim time / wall time)");
  const auto& ct = bench["floor"]["cyclictest"];
  json wake = nullptr;
  if (ct.contains("p999_us") && m1.contains("tick_wake_p999_us") && ct["p999_us"].get<double>() > 0) {
    wake = m1["tick_wake_p999_us"].get<double>() / ct["p999_us"].get<double>();
  }
  f["wakeup_p999_vs_cyclictest"] = figure(wake, "<= 1.5", wake.is_number() && wake.get<double>() <= 1.5,
                                          "testbed.realtime_1khz.tick_wake_p999_us / floor.cyclictest.p999_us");
  json miss = nullptr;
  if (m1.contains("tick_deadline_misses") && m1.contains("tick_wake_count") && m1["tick_wake_count"].get<double>() > 0) {
    miss = m1["tick_deadline_misses"].get<double>() / m1["tick_wake_count"].get<double>();
  }
  f["deadline_miss_rate_1khz"] = figure(miss, "reported", true, "testbed.realtime_1khz deadline misses / ticks");
  const auto& dd = bench["floor"]["ddsperf"];
  json e2e = nullptr, e2e999 = nullptr;
  if (dd.contains("one_way_p50_us") && m100.contains("e2e_command_to_telemetry_p50_us")) {
    e2e = m100["e2e_command_to_telemetry_p50_us"].get<double>() / dd["one_way_p50_us"].get<double>();
  }
  if (m100.contains("e2e_command_to_telemetry_p999_us")) {
    e2e999 = m100["e2e_command_to_telemetry_p999_us"].get<double>() / 10000.0;  // of a 10 ms period
  }
  f["e2e_p50_vs_ddsperf"] = figure(e2e, "<= 4", e2e.is_number() && e2e.get<double>() <= 4.0,
                                   "testbed.realtime_100hz.e2e_command_to_telemetry_p50_us / floor.ddsperf.one_way_p50_us");
  f["e2e_p999_vs_control_period"] = figure(e2e999, "<= 0.1", e2e999.is_number() && e2e999.get<double>() <= 0.1,
                                           "testbed.realtime_100hz.e2e_command_to_telemetry_p999_us / 10 ms");
  const json rss = m1.contains("stack_max_rss_MB") ? m1["stack_max_rss_MB"] : json(nullptr);
  f["stack_rss_MB"] = figure(rss, "<= 80", rss.is_number() && rss.get<double>() <= 80.0,
                             "testbed.realtime_1khz.stack_max_rss_MB (sum of the nodes' peaks)");
  bench["figures"] = f;

  std::ofstream(o.out / "bench.json") << bench.dump(2) << "\n";
  std::printf("hil bench: %s\n", (o.out / "bench.json").c_str());
  for (const auto& [k, v] : f.items()) {
    std::printf("  %-28s %-14s target %-8s %s\n", k.c_str(),
                v["value"].is_null() ? "(not measured)" : v["value"].dump().substr(0, 12).c_str(),
                v["target"].get<std::string>().c_str(),
                v["met"].is_null() ? "" : (v["met"].get<bool>() ? "met" : "not met"));
  }
  return all_ok ? 0 : 1;
}

}  // namespace hil::launcher
