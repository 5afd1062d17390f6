// `hil run` end to end: real processes on a real Cyclone DDS domain and a real CAN bus (the
// userspace bus on kernels without CAN). Checks summary.json, failure handling and bad input.
#include <gtest/gtest.h>
#include <algorithm>
#include <set>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "bus/dds/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

using hil::test::TempDir;
using nlohmann::json;

namespace {

// Each test has its own offset (0..24): two tests never share a domain, and two processes of
// the same test only when their pids agree mod 4. Stays within 100..199.
uint32_t domain_for(int offset) { return static_cast<uint32_t>(100 + (getpid() % 4) * 25 + offset); }

using hil::test::Proc;
using hil::test::wait_exit;

Proc spawn_hil(const std::vector<std::string>& args, const std::filesystem::path& output) {
  return hil::test::spawn(HIL_EXE, args, output);
}

std::string slurp(const std::filesystem::path& f) { return hil::test::read_text(f); }

json read_summary(const std::filesystem::path& out) {
  std::ifstream in(out / "summary.json");
  EXPECT_TRUE(in) << "no summary.json in " << out;
  return in ? json::parse(in) : json();
}

// Pid of a running node process whose command line names this out dir and node name.
pid_t find_node(const std::filesystem::path& out, const std::string& name) {
  for (const auto& e : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = e.path().filename();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    for (auto& c : cmd) c = c == '\0' ? ' ' : c;
    if (cmd.find("--name " + name + " ") != std::string::npos &&
        cmd.find(out.string()) != std::string::npos) {
      return static_cast<pid_t>(std::stoi(pid));
    }
  }
  return -1;
}

const std::string kShort = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/short_damping.yaml";
const std::string kRealtime =
    std::string(HIL_SOURCE_DIR) + "/tests/integration/data/short_damping_realtime.yaml";

}  // namespace

TEST(HilRun, ShortScenarioPassesThroughTheWholeStack) {
  TempDir dir;
  const auto out = dir.path() / "run";
  auto p = spawn_hil({"run", kShort, "--out", out.string(), "--domain", std::to_string(domain_for(0))},
                     dir.path() / "hil.txt");
  const int rc = wait_exit(p.pid, std::chrono::seconds(240));
  const std::string text = slurp(dir.path() / "hil.txt");
  ASSERT_EQ(rc, 0) << text;
  const json s = read_summary(out);
  EXPECT_EQ(s["scenario"], "short_damping");
  EXPECT_TRUE(s["passed"].get<bool>()) << s.dump(2);
  const auto& m = s["metrics"];
  EXPECT_GT(m["can_frames"].get<double>(), 0);
  EXPECT_GT(m["dds_samples"].get<double>(), 0);
  EXPECT_GE(m["nodes_alive_max"].get<int>(), 5);
  EXPECT_LT(m["momentum_drift_rel"].get<double>(), 1e-6);
  EXPECT_GT(m["initial_rate_rad_s"].get<double>(), m["final_rate_rad_s"].get<double>());
  // Lockstep: every tick went through CAN — 2 RPDO + 1 SYNC sent and 2 TPDO received per tick,
  // for the 300 ticks and the final state (tick 300) the flight software still answers. Before
  // them the gateway booted each wheel: NMT reset communication, three SDO reads of the
  // identity (vendor, product, revision), two SDO writes of its profile (0x1019, 0x2000), NMT
  // start.
  for (const auto& n : s["nodes"]) {
    EXPECT_EQ(n["exit_code"], 0) << n.dump();
    if (n["name"] == "can-gateway") {
      EXPECT_EQ(n["counters"]["syncs_sent"].get<double>(), 301) << n.dump();
      EXPECT_EQ(n["counters"]["can_frames_tx"].get<double>(), 301 * 3 + 2 * (1 + 3 + 2 + 1)) << n.dump();
      EXPECT_EQ(n["counters"]["heartbeat_timeouts"].get<double>(), 0) << n.dump();
      // Every SYNC's telemetry reached DDS: one WheelTelemetry per wheel per tick.
      EXPECT_EQ(n["counters"]["dds_telemetry_out"].get<double>(), 301 * 2) << n.dump();
      EXPECT_EQ(n["counters"]["telemetry_sets_incomplete"].get<double>(), 0) << n.dump();
    }
    if (n["name"] == "rw-x") {
      EXPECT_EQ(n["counters"]["syncs"].get<double>(), 301) << n.dump();
    }
  }
  EXPECT_EQ(s["nodes"].size(), 8u);  // six scenario nodes, the userspace CAN bus and the recorder
  // Each criterion row carries name, value, limit, passed.
  for (const auto& c : s["criteria"]) {
    for (const char* k : {"name", "value", "limit", "passed"}) EXPECT_TRUE(c.contains(k)) << c.dump();
  }
  EXPECT_NE(text.find("PASSED"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(out / "logs" / "dynamics.log"));
  // Plots from the run's time series, listed in the summary.
  ASSERT_TRUE(s.contains("plots"));
  EXPECT_GE(s["plots"].size(), 2u) << s["plots"].dump();
  for (const auto& plot : s["plots"]) {
    EXPECT_GT(std::filesystem::file_size(out / plot.get<std::string>()), 1000u) << plot;
  }
  // truth.csv: a header and one row per tick plus the initial state.
  std::ifstream csv(out / "truth.csv");
  std::size_t lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  EXPECT_EQ(lines, 1u + 301u);
}

// No heap allocation in any node's loop after warm-up, in lockstep and in real time: each node
// process counts every malloc-family call its loop threads make (heap_watch.hpp). Cyclone
// DDS's own allocations (a serialised copy per sample written) are counted apart and reported.
TEST(HilRun, NodeLoopsDoNotTouchTheHeapAfterWarmUp) {
  for (const auto& [file, offset] : {std::pair{kShort, 20}, std::pair{kRealtime, 21}}) {
    TempDir dir;
    const auto out = dir.path() / "run";
    auto p = spawn_hil({"run", file, "--out", out.string(), "--domain", std::to_string(domain_for(offset)),
                        "--no-plots", "--no-progress"},
                       dir.path() / "hil.txt");
    ASSERT_EQ(wait_exit(p.pid, std::chrono::seconds(240)), 0) << slurp(dir.path() / "hil.txt");
    const json s = read_summary(out);
    int watched = 0;
    for (const auto& n : s["nodes"]) {
      if (!n.contains("counters") || !n["counters"].contains("loop_heap_allocations")) continue;
      ++watched;
      EXPECT_EQ(n["counters"]["loop_heap_allocations"].get<double>(), 0)
          << file << ": node " << n["name"] << " allocated in its loop; its log has the call stack:\n"
          << slurp(out / "logs" / (n["name"].get<std::string>() + ".log"));
      EXPECT_GE(n["counters"]["loop_heap_watched_threads"].get<double>(), 1) << n.dump();
    }
    EXPECT_EQ(watched, 6) << file << ": every scenario node reports its loop's heap use";
    EXPECT_EQ(s["metrics"]["loop_heap_allocations"].get<double>(), 0) << file;
    EXPECT_GT(s["metrics"]["loop_heap_allocations_dds"].get<double>(), 0) << file;
  }
}

// Timing, live and in the summary: every node publishes its timed paths on TimingStats about
// once a second while the run goes; summary.json has p50/p99/p99.9/max/count per node and path.
TEST(HilRun, TimingIsPublishedLiveAndSummarisedPerLoopAndLink) {
  TempDir dir;
  const auto out = dir.path() / "run";
  const uint32_t domain = domain_for(22);
  hil::dds::Participant participant(domain);
  hil::dds::Reader<hil::msg::TimingStats> reader(participant);
  auto p = spawn_hil({"run", kRealtime, "--out", out.string(), "--domain", std::to_string(domain), "--no-plots",
                      "--no-progress"},
                     dir.path() / "hil.txt");
  // (node, path) -> the counts seen while the run went.
  std::map<std::pair<std::string, std::string>, std::set<uint64_t>> live;
  int rc = -1;
  for (int i = 0; i < 3000 && rc < 0; ++i) {
    hil::msg::TimingStats t{};
    while (reader.take(t)) {
      live[{t.node.data(), t.path.data()}].insert(t.count);
      EXPECT_LE(t.p50_us, t.p99_us);
      EXPECT_LE(t.p99_us, t.p999_us);
      EXPECT_LE(t.p999_us, t.max_us);
    }
    int st = 0;
    if (waitpid(p.pid, &st, WNOHANG) == p.pid) rc = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(rc, 0) << slurp(dir.path() / "hil.txt");
  const std::vector<std::pair<std::string, std::string>> expected{
      {"dynamics", "tick_wake"},           {"dynamics", "tick_exec"},
      {"dynamics", "dds_hop_WheelEffect"}, {"sensors", "dds_hop_TruthState"},
      {"adcs", "dds_hop_GyroSample"},      {"adcs", "dds_hop_WheelTelemetry"},
      {"adcs", "e2e_command_to_telemetry"}, {"can-gateway", "dds_hop_WheelCommand"},
      {"can-gateway", "can_sync_to_telemetry_rw_x"}, {"can-gateway", "can_sync_to_telemetry_rw_y"}};
  for (const auto& key : expected) {
    ASSERT_TRUE(live.count(key)) << key.first << " " << key.second << " never published";
    // Live: seen mid-run (the run has 300 ticks, 3 s of wall time), not only at the end.
    const auto& counts = live[key];
    EXPECT_GE(counts.size(), 2u) << key.first << " " << key.second << ": only the final count was seen";
  }
  const json s = read_summary(out);
  ASSERT_TRUE(s.contains("timing")) << s.dump(2);
  for (const auto& [node, path] : expected) {
    ASSERT_TRUE(s["timing"].contains(node) && s["timing"][node].contains(path)) << node << " " << path;
    const auto& t = s["timing"][node][path];
    for (const char* k : {"p50_us", "p99_us", "p999_us", "max_us", "count", "kind"}) EXPECT_TRUE(t.contains(k)) << k;
    // Real time on a loaded machine may drop a late tick's commands: most ticks, not all.
    EXPECT_GE(t["count"].get<double>(), 150) << node << " " << path;
    EXPECT_GT(t["p50_us"].get<double>(), 0) << node << " " << path;
    EXPECT_LE(t["p50_us"].get<double>(), t["max_us"].get<double>()) << node << " " << path;
    // The live topic's last count is the summary's.
    const auto key = std::make_pair(node, path);
    EXPECT_EQ(*live[key].rbegin(), t["count"].get<uint64_t>()) << node << " " << path;
  }
  EXPECT_EQ(s["timing"]["dynamics"]["tick_wake"]["count"].get<double>(), 300);
  EXPECT_TRUE(s["timing"]["dynamics"]["tick_wake"].contains("deadline_misses"));
}

// Scaled real time: the clock master paces ticks on absolute deadlines at time_scale sim seconds
// per wall second, so a run can never be faster than its scale; slower only when the machine
// falls behind (loosely bounded here: this is pacing, not a performance figure).
TEST(HilRun, ScaledRealTimeKeepsItsScale) {
  for (const double scale : {0.5, 10.0}) {
    TempDir dir;
    std::string text = slurp(kRealtime);
    const auto replace = [&](const std::string& from, const std::string& to) {
      const auto at = text.find(from);
      ASSERT_NE(at, std::string::npos) << from;
      text.replace(at, from.size(), to);
    };
    replace("duration_s: 30", scale < 1 ? "duration_s: 3" : "duration_s: 30");
    replace("time_scale: 10", "time_scale: " + std::to_string(scale));
    replace("../../../config", std::string(HIL_SOURCE_DIR) + "/config");
    const auto file = dir.path() / "scaled.yaml";
    std::ofstream(file) << text;
    const auto out = dir.path() / "run";
    auto p = spawn_hil({"run", file.string(), "--out", out.string(), "--domain", std::to_string(domain_for(23)),
                        "--no-plots", "--no-progress"},
                       dir.path() / "hil.txt");
    // At 0.5x the 3 s run is too short for the damping criteria: only the pacing is judged.
    const int rc = wait_exit(p.pid, std::chrono::seconds(120));
    ASSERT_TRUE(rc == 0 || rc == 1) << slurp(dir.path() / "hil.txt");
    const json s = read_summary(out);
    ASSERT_EQ(s["metrics"]["nodes_failed"].get<int>(), 0) << slurp(dir.path() / "hil.txt");
    EXPECT_NEAR(s["metrics"]["sim_time_s"].get<double>(), scale < 1 ? 3.0 : 30.0, 1e-9);
    const double factor = s["metrics"]["realtime_factor"].get<double>();
    EXPECT_LE(factor, scale * 1.01) << "ran faster than its scale";
    EXPECT_GE(factor, scale * 0.5) << "fell far behind its scale";
  }
}

TEST(HilRun, CrashedNodeFailsTheRunWithItsName) {
  TempDir dir;
  const auto out = dir.path() / "run";
  auto p = spawn_hil({"run", kRealtime, "--out", out.string(), "--domain", std::to_string(domain_for(1))},
                     dir.path() / "hil.txt");
  pid_t victim = -1;
  for (int i = 0; i < 200 && victim < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    victim = find_node(out, "sensors");
  }
  ASSERT_GT(victim, 0) << "sensors node never appeared";
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  kill(victim, SIGKILL);
  const int rc = wait_exit(p.pid, std::chrono::seconds(60));
  EXPECT_EQ(rc, 1) << slurp(dir.path() / "hil.txt");
  const json s = read_summary(out);
  EXPECT_FALSE(s["passed"].get<bool>());
  EXPECT_NE(s["failure"].get<std::string>().find("node 'sensors' killed by signal 9"), std::string::npos)
      << s["failure"];
  // Every other node was stopped; none is left running.
  for (const auto& n : s["nodes"]) EXPECT_NE(kill(n["pid"].get<pid_t>(), 0), 0) << n.dump();
}

TEST(HilRun, InterruptStopsEveryNode) {
  TempDir dir;
  const auto out = dir.path() / "run";
  auto p = spawn_hil({"run", kRealtime, "--out", out.string(), "--domain", std::to_string(domain_for(2))},
                     dir.path() / "hil.txt");
  for (int i = 0; i < 200 && find_node(out, "dynamics") < 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  kill(p.pid, SIGINT);
  const int rc = wait_exit(p.pid, std::chrono::seconds(30));
  EXPECT_EQ(rc, 130) << slurp(dir.path() / "hil.txt");
  const json s = read_summary(out);
  EXPECT_FALSE(s["passed"].get<bool>());
  EXPECT_NE(s["failure"].get<std::string>().find("interrupted"), std::string::npos);
  for (const auto& n : s["nodes"]) {
    EXPECT_NE(kill(n["pid"].get<pid_t>(), 0), 0) << n.dump();
    EXPECT_EQ(n["exit_code"], 0) << "node did not stop cleanly on SIGTERM: " << n.dump();
  }
}

// Malformed scenarios: exit 2 with a one-line reason naming file and key; nothing started.
struct Bad {
  const char* label;
  const char* from;
  const char* to;
  const char* expect;
};
void PrintTo(const Bad& b, std::ostream* os) { *os << b.label; }
class HilRunBadInput : public ::testing::TestWithParam<Bad> {};

TEST_P(HilRunBadInput, ExitsBeforeAnyNodeStarts) {
  const auto& b = GetParam();
  TempDir dir;
  std::string text = slurp(kShort);
  const auto at = text.find(b.from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string(b.from).size(), b.to);
  // Keep the spacecraft path valid from the temp dir.
  const std::string sc_from = "../../../config/spacecraft/";
  text.replace(text.find(sc_from), sc_from.size(), std::string(HIL_SOURCE_DIR) + "/config/spacecraft/");
  const auto file = dir.write("bad.yaml", text);
  const auto out = dir.path() / "run";
  auto p = spawn_hil({"run", file.string(), "--out", out.string()}, dir.path() / "hil.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(20)), 2);
  const std::string msg = slurp(dir.path() / "hil.txt");
  EXPECT_NE(msg.find(b.expect), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << "not one line: " << msg;
  EXPECT_FALSE(std::filesystem::exists(out)) << "the run started anyway";
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, HilRunBadInput,
    ::testing::Values(Bad{"missing_key", "duration_s: 30\n", "", "missing required key 'duration_s'"},
                      Bad{"wrong_type", "duration_s: 30", "duration_s: [30]", "key 'duration_s': expected a number"},
                      Bad{"unknown_node", "type: sensors", "type: magnetometer", "unknown node type 'magnetometer'"},
                      Bad{"negative_duration", "duration_s: 30", "duration_s: -5", "key 'duration_s': must be > 0"}),
    [](const auto& p) { return std::string(p.param.label); });

TEST(HilRunCli, HelpAndBadArguments) {
  TempDir dir;
  auto p = spawn_hil({"run", "--help"}, dir.path() / "help.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(10)), 0);
  const std::string help = slurp(dir.path() / "help.txt");
  for (const char* k : {"--out", "--can", "--domain", "summary.json"}) EXPECT_NE(help.find(k), std::string::npos) << k;
  p = spawn_hil({"run", "/nonexistent.yaml"}, dir.path() / "bad.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(10)), 2);
  p = spawn_hil({"run", kShort, "--can", "serial:ttyS0", "--out", (dir.path() / "o").string()},
                dir.path() / "can.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(10)), 2);
  EXPECT_NE(slurp(dir.path() / "can.txt").find("--can"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "o"));
}

TEST(HilCompare, SideBySideWithFuelRatio) {
  TempDir dir;
  dir.write("a/summary.json", R"({"scenario":"single","passed":true,
    "criteria":[{"name":"damped","value":3e-5,"limit":4e-5,"passed":true}],
    "metrics":{"jet_impulse_Nms":1.33,"final_rate_rad_s":3e-5}})");
  dir.write("b/summary.json", R"({"scenario":"six","passed":false,
    "criteria":[{"name":"damped","value":5e-5,"limit":4e-5,"passed":false}],
    "metrics":{"jet_impulse_Nms":1.97}})");
  auto p = spawn_hil({"compare", (dir.path() / "a").string(), (dir.path() / "b/summary.json").string()},
                     dir.path() / "out.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(10)), 0);
  const std::string text = slurp(dir.path() / "out.txt");
  for (const char* k : {"single", "six", "PASSED", "FAILED", "damped", "jet_impulse_Nms", "1.33", "1.97",
                        "fuel ratio six / single: 1.481"}) {
    EXPECT_NE(text.find(k), std::string::npos) << k << "\n" << text;
  }
  dir.write("bad/summary.json", "{not json");
  p = spawn_hil({"compare", (dir.path() / "a").string(), (dir.path() / "bad").string()}, dir.path() / "bad.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(10)), 2);
  EXPECT_NE(slurp(dir.path() / "bad.txt").find("bad/summary.json: not a summary"), std::string::npos)
      << slurp(dir.path() / "bad.txt");
}

// Lockstep: two runs of one scenario record bit-identical telemetry, whatever the machine did
// meanwhile (the plant never integrates a tick with another tick's device effects).
TEST(HilRun, LockstepRunsAreBitIdentical) {
  TempDir dir;
  std::string csv[2];
  for (int i = 0; i < 2; ++i) {
    const auto out = dir.path() / ("run" + std::to_string(i));
    auto p = spawn_hil({"run", kShort, "--out", out.string(), "--domain", std::to_string(domain_for(3 + i)),
                        "--no-plots"},
                       dir.path() / "hil.txt");
    ASSERT_EQ(wait_exit(p.pid, std::chrono::seconds(240)), 0) << slurp(dir.path() / "hil.txt");
    csv[i] = slurp(out / "truth.csv");
  }
  ASSERT_GT(csv[0].size(), 10000u);
  EXPECT_TRUE(csv[0] == csv[1]) << "truth.csv differs between two lockstep runs";
}

// --- The CANopen side of a running bench -----------------------------------------------------

namespace {
const std::string kBench = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/bench_realtime.yaml";

// Waits until the gateway has booted every device (its log says so).
bool wait_gateway_active(const std::filesystem::path& out, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    if (slurp(out / "logs" / "can-gateway.log").find("CANopen devices operational") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

struct ToolResult {
  int rc;
  std::string text;
};
ToolResult run_tool(const TempDir& dir, const std::vector<std::string>& args) {
  static int n = 0;
  const auto f = dir.path() / ("tool" + std::to_string(n++) + ".txt");
  auto p = spawn_hil(args, f);
  const int rc = wait_exit(p.pid, std::chrono::seconds(20));
  return {rc, slurp(f)};
}
}  // namespace

TEST(HilCanSdo, ReadsAndWritesADeviceOfARunningBench) {
  TempDir dir;
  const auto out = dir.path() / "run";
  const std::string bus = "sim:hil-sdo-test-" + std::to_string(getpid());
  auto p = spawn_hil({"run", kBench, "--out", out.string(), "--can", bus, "--domain", "226"},
                     dir.path() / "hil.txt");
  ASSERT_TRUE(wait_gateway_active(out, std::chrono::seconds(30))) << slurp(dir.path() / "hil.txt");
  const std::string eds = std::string(HIL_SOURCE_DIR) + "/config/devices/reaction_wheel.eds";

  // The gateway's DeviceHealth (transient-local: a late joiner gets each device's latest).
  {
    hil::dds::Participant participant(226);
    hil::dds::Reader<hil::msg::DeviceHealth> health(participant);
    std::map<std::string, hil::msg::DeviceHealth> seen;
    for (int i = 0; i < 100 && seen.size() < 2; ++i) {
      hil::msg::DeviceHealth h{};
      while (health.take(h)) seen[h.device.data()] = h;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ASSERT_EQ(seen.size(), 2u);
    for (const auto& [name, h] : seen) {
      EXPECT_EQ(h.nmt_state, hil::msg::DeviceNmtState::operational) << name;
      EXPECT_TRUE(h.identity_ok) << name;
      EXPECT_TRUE(h.heartbeat_ok) << name;
    }
    EXPECT_EQ(seen.at("rw_x").node_id, 0x11);
  }

  auto r = run_tool(dir, {"can", "sdo", "read", "0x11", "0x1018", "2", "--can", bus});
  EXPECT_EQ(r.rc, 0) << r.text;
  EXPECT_NE(r.text.find("node 17 0x1018sub2 = 1 (0x00000001)"), std::string::npos) << r.text;
  // A segmented upload (the device name is longer than 4 bytes), named and typed from the EDS.
  r = run_tool(dir, {"can", "sdo", "read", "0x12", "0x1008", "0", "--can", bus, "--eds", eds});
  EXPECT_EQ(r.rc, 0) << r.text;
  EXPECT_NE(r.text.find("(Manufacturer device name) = \"HIL reaction wheel\""), std::string::npos) << r.text;
  // Write the torque limit, read it back.
  r = run_tool(dir, {"can", "sdo", "write", "0x11", "0x2200", "0", "50000", "--can", bus, "--eds", eds});
  EXPECT_EQ(r.rc, 0) << r.text;
  r = run_tool(dir, {"can", "sdo", "read", "0x11", "0x2200", "0", "--can", bus, "--eds", eds});
  EXPECT_NE(r.text.find("= 50000"), std::string::npos) << r.text;
  // The device refuses: a missing object, a read-only one, a value outside the EDS limits.
  r = run_tool(dir, {"can", "sdo", "read", "0x11", "0x2999", "0", "--can", bus});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("0x06020000: object does not exist"), std::string::npos) << r.text;
  r = run_tool(dir, {"can", "sdo", "write", "0x11", "0x2100", "0", "5", "--type", "i32", "--can", bus});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("0x06010002"), std::string::npos) << r.text;
  r = run_tool(dir, {"can", "sdo", "write", "0x11", "0x2000", "0", "7", "--type", "u8", "--can", bus});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("0x06090030"), std::string::npos) << r.text;
  // Nobody answers for node 0x55; bad input is exit 2 and nothing is sent.
  r = run_tool(dir, {"can", "sdo", "read", "0x55", "0x1018", "1", "--can", bus, "--timeout-ms", "200"});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("no SDO answer"), std::string::npos) << r.text;
  r = run_tool(dir, {"can", "sdo", "write", "0x11", "0x2200", "0", "5", "--can", bus});
  EXPECT_EQ(r.rc, 2) << r.text;
  EXPECT_NE(r.text.find("give --type"), std::string::npos) << r.text;
  r = run_tool(dir, {"can", "sdo", "read", "200", "0x1018", "1", "--can", bus});
  EXPECT_EQ(r.rc, 2) << r.text;

  // A device that stops answering is a missed heartbeat with its lateness, then it is back.
  const pid_t dev = find_node(out, "rw-y");
  ASSERT_GT(dev, 0);
  kill(dev, SIGSTOP);
  std::this_thread::sleep_for(std::chrono::milliseconds(1200));
  kill(dev, SIGCONT);
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(60)), 0) << slurp(dir.path() / "hil.txt");
  const std::string gw = slurp(out / "logs" / "can-gateway.log");
  EXPECT_NE(gw.find("device rw_y (node 18): heartbeat missed (500 ms consumer time"), std::string::npos) << gw;
  EXPECT_NE(gw.find("device rw_y (node 18): heartbeat back"), std::string::npos) << gw;
  const json s = read_summary(out);
  for (const auto& n : s["nodes"]) {
    if (n["name"] == "can-gateway") {
      EXPECT_GE(n["counters"]["heartbeat_timeouts"].get<double>(), 1) << n.dump();
    }
  }
  // The clock master ran its loop as the scenario asked (root here: nothing refused) and
  // reported the loop's timing: 800 ticks of wake-up latency and work.
  EXPECT_NE(slurp(out / "logs" / "dynamics.log").find("real time: memory locked, SCHED_FIFO 80, CPU 0"),
            std::string::npos);
  const auto& m = s["metrics"];
  EXPECT_EQ(m["tick_wake_count"].get<double>(), 800);
  EXPECT_GT(m["tick_wake_p999_us"].get<double>(), 0);
  EXPECT_GE(m["tick_wake_max_us"].get<double>(), m["tick_wake_p99_us"].get<double>());
  EXPECT_EQ(m["tick_exec_count"].get<double>(), 800);
}

// Live faults over DDS: a good command is injected at the next tick and cleared; bad ones
// (unknown target, kind, out-of-range parameter) are refused with the reason and the run goes
// on unharmed; the summary's fault table lists what happened.
TEST(HilFault, InjectsLiveAndRefusesBadCommands) {
  TempDir dir;
  const auto out = dir.path() / "run";
  const std::string domain = std::to_string(domain_for(24));
  // 30 s at 4x: 7.5 s wall for the five commands below, with 25 ms control periods. At 10x
  // (10 ms) a second heavy test beside it in CI made the stack late enough for false
  // wheel-residual alarms that failed the run's damping criterion.
  std::string text = slurp(kRealtime);
  text.replace(text.find("time_scale: 10"), 14, "time_scale: 4");
  text.replace(text.find("../../../config"), 15, std::string(HIL_SOURCE_DIR) + "/config");
  const auto file = dir.path() / "live.yaml";
  std::ofstream(file) << text;
  auto run = spawn_hil({"run", file.string(), "--out", out.string(), "--domain", domain, "--no-plots", "--no-progress"},
                       dir.path() / "hil.txt");
  ASSERT_TRUE(wait_gateway_active(out, std::chrono::seconds(30))) << slurp(dir.path() / "hil.txt");
  auto r = run_tool(dir, {"fault", "inject", "rw_x", "wheel_friction_rise", "--param", "factor=5", "--for", "2",
                          "--name", "rub", "--domain", domain});
  EXPECT_EQ(r.rc, 0) << r.text;
  EXPECT_NE(r.text.find("fault rub injected by can-gateway"), std::string::npos) << r.text;
  EXPECT_NE(r.text.find("0x2203.2 = 5000 on node 0x11"), std::string::npos) << r.text;
  r = run_tool(dir, {"fault", "inject", "rw_x", "wheel_friction_rise", "--param", "factor=500", "--name", "too-much",
                     "--domain", domain});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("too-much rejected by can-gateway: key 'params.factor': factor must be in (0, 60]"),
            std::string::npos) << r.text;
  r = run_tool(dir, {"fault", "inject", "rw_q", "wheel_seized", "--name", "nowhere", "--domain", domain});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("no CAN device drives 'rw_q' (devices: rw_x, rw_y)"), std::string::npos) << r.text;
  r = run_tool(dir, {"fault", "inject", "rw_x", "wheel_melted", "--domain", domain});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("unknown fault kind 'wheel_melted'"), std::string::npos) << r.text;
  // Bad input caught before anything is sent.
  r = run_tool(dir, {"fault", "inject", "rw_x", "wheel_seized", "--param", "oops", "--domain", domain});
  EXPECT_EQ(r.rc, 2) << r.text;

  const int rc = wait_exit(run.pid, std::chrono::seconds(120));
  ASSERT_EQ(rc, 0) << slurp(dir.path() / "hil.txt");
  const json s = read_summary(out);
  std::map<std::string, json> rows;
  for (const auto& row : s["faults"]) rows[row["fault"].get<std::string>()] = row;
  ASSERT_TRUE(rows.count("rub")) << s["faults"].dump(2);
  EXPECT_EQ(rows["rub"]["planned_at_s"], "live");
  EXPECT_TRUE(rows["rub"].contains("injected_at_s"));
  EXPECT_TRUE(rows["rub"].contains("cleared_at_s")) << rows["rub"].dump();
  EXPECT_NEAR(rows["rub"]["cleared_at_s"].get<double>() - rows["rub"]["injected_at_s"].get<double>(), 2.0, 0.11);
  ASSERT_TRUE(rows.count("too-much"));
  EXPECT_EQ(rows["too-much"]["outcome"], "rejected");
  EXPECT_EQ(s["metrics"]["faults_injected"].get<double>(), 1);
  for (const auto& n : s["nodes"]) {
    if (n["name"] == "can-gateway") {
      EXPECT_EQ(n["counters"]["fault_commands_rejected"].get<double>(), 3) << n.dump();
    }
  }
}

TEST(HilRun, DeviceWithAnotherIdentityFailsTheRunNamingIt) {
  TempDir dir;
  // A profile expecting product code 0x99 where the emulated wheel reports 1.
  std::string profile = slurp(std::string(HIL_SOURCE_DIR) + "/config/devices/reaction_wheel.yaml");
  const std::string from = "product_code: 0x00000001";
  ASSERT_NE(profile.find(from), std::string::npos);
  profile.replace(profile.find(from), from.size(), "product_code: 0x00000099");
  dir.write("wheel.yaml", profile);
  std::filesystem::copy_file(std::string(HIL_SOURCE_DIR) + "/config/devices/reaction_wheel.eds",
                             dir.path() / "reaction_wheel.eds");
  std::string text = slurp(kShort);
  const std::string dev = "{wheel: rw_y, node_id: 0x12}";
  text.replace(text.find(dev), dev.size(), "{wheel: rw_y, node_id: 0x12, profile: " + (dir.path() / "wheel.yaml").string() + "}");
  const std::string sc_from = "../../../config/spacecraft/";
  text.replace(text.find(sc_from), sc_from.size(), std::string(HIL_SOURCE_DIR) + "/config/spacecraft/");
  const auto file = dir.write("other_identity.yaml", text);
  const auto out = dir.path() / "run";
  auto p = spawn_hil({"run", file.string(), "--out", out.string(), "--domain", "227"},
                     dir.path() / "hil.txt");
  EXPECT_EQ(wait_exit(p.pid, std::chrono::seconds(60)), 1);
  const std::string msg = slurp(dir.path() / "hil.txt");
  EXPECT_NE(msg.find("device rw_y (node 18): identity 0x1018 vendor 0x00000000 product 0x00000001"), std::string::npos) << msg;
  EXPECT_NE(msg.find("does not match its profile"), std::string::npos) << msg;
  EXPECT_NE(msg.find("product 0x00000099"), std::string::npos) << msg;
}

TEST(HilRun, RedundantBusesCarryTrafficOnTheNominalOneHeartbeatsOnBoth) {
  TempDir dir;
  const auto out = dir.path() / "run";
  const std::string file = std::string(HIL_SOURCE_DIR) + "/tests/integration/data/short_damping_bus_b.yaml";
  auto p = spawn_hil({"run", file, "--out", out.string(), "--domain", "228"}, dir.path() / "hil.txt");
  ASSERT_EQ(wait_exit(p.pid, std::chrono::seconds(240)), 0) << slurp(dir.path() / "hil.txt");
  const json s = read_summary(out);
  EXPECT_EQ(s["can"].get<std::string>().substr(s["can"].get<std::string>().size() - 2), "-b") << "bus B is nominal";
  const auto nominal = json::parse(slurp(out / "nodes" / "canbus.json"));
  const auto other = json::parse(slurp(out / "nodes" / "canbus-redundant.json"));
  // Bus B: every tick's PDOs and SYNC. Bus A: heartbeats of both wheels, nothing else.
  EXPECT_EQ(nominal["frames_by_id"]["0x080"].get<int>(), 301);
  EXPECT_EQ(nominal["frames_by_id"]["0x211"].get<int>(), 301);
  ASSERT_FALSE(other["frames_by_id"].empty());
  for (const auto& [id, n] : other["frames_by_id"].items()) {
    const auto v = std::stoul(id, nullptr, 16);
    EXPECT_TRUE(v == 0x711 || v == 0x712) << "frame " << id << " on the redundant bus";
  }
  EXPECT_GT(s["metrics"]["can_bus_redundant_frames"].get<double>(), 0);
  for (const auto& n : s["nodes"]) {
    if (n["name"] == "can-gateway") {
      EXPECT_EQ(n["counters"]["devices_on_redundant_bus"].get<double>(), 2) << n.dump();
    }
  }
}

TEST(HilBench, OneRunWritesEveryFigureWithItsSource) {
  TempDir dir;
  const auto out = dir.path() / "bench";
  auto p = spawn_hil({"bench", "--out", out.string(), "--duration", "1", "--lockstep-sim", "5", "--domain", "225"}, dir.path() / "hil.txt");
  const int rc = wait_exit(p.pid, std::chrono::seconds(200));
  const std::string text = slurp(dir.path() / "hil.txt");
  ASSERT_EQ(rc, 0) << text;
  const json b = json::parse(slurp(out / "bench.json"));
  // The floor, measured in this run.
  for (const char* k : {"cyclictest", "ddsperf", "ddsperf_paced_100hz", "ddsperf_in_process", "can_round_trip"}) {
    ASSERT_TRUE(b["floor"].contains(k)) << k;
    EXPECT_FALSE(b["floor"][k].contains("error")) << b["floor"][k].dump();
  }
  EXPECT_GT(b["floor"]["cyclictest"]["count"].get<double>(), 500);
  // ddsperf between two processes (the end-to-end figure's denominator), paced, and in one.
  for (const char* k : {"ddsperf", "ddsperf_paced_100hz", "ddsperf_in_process"}) {
    const auto& d = b["floor"][k];
    for (const char* q : {"roundtrip_p50_us", "roundtrip_p99_us", "roundtrip_max_us", "one_way_p50_us", "count"}) {
      ASSERT_TRUE(d.contains(q) && d[q].is_number()) << k << "." << q << ": " << d.dump();
      EXPECT_GT(d[q].get<double>(), 0) << k << "." << q;
    }
    EXPECT_FALSE(d["seconds"].empty()) << k;
  }
  EXPECT_EQ(b["floor"]["ddsperf"]["mode"], "two processes on the loopback configuration");
  EXPECT_DOUBLE_EQ(b["figures"]["e2e_p50_vs_ddsperf"]["raw"]["ddsperf_two_processes"]["one_way_p50_us"].get<double>(),
                   b["floor"]["ddsperf"]["one_way_p50_us"].get<double>());
  EXPECT_GT(b["floor"]["can_round_trip"]["count"].get<double>(), 100);
  // The testbed's runs, each with its loop and end-to-end figures.
  EXPECT_EQ(b["testbed"]["realtime_1khz"]["tick_wake_count"].get<double>(), 1000);
  EXPECT_EQ(b["testbed"]["realtime_100hz"]["tick_wake_count"].get<double>(), 100);
  EXPECT_GT(b["testbed"]["lockstep_100hz"]["realtime_factor"].get<double>(), 1.0);
  EXPECT_GT(b["testbed"]["realtime_100hz"]["e2e_command_to_telemetry_count"].get<double>(), 50);
  // Every figure has a value (a ratio measured now), its target and where it came from.
  for (const char* k : {"lockstep_speedup", "wakeup_p999_vs_cyclictest", "e2e_p50_vs_ddsperf",
                        "e2e_p999_vs_control_period", "stack_rss_MB", "deadline_miss_rate_1khz"}) {
    ASSERT_TRUE(b["figures"].contains(k)) << k;
    EXPECT_TRUE(b["figures"][k]["value"].is_number()) << k << ": " << b["figures"][k].dump();
    EXPECT_FALSE(b["figures"][k]["from"].get<std::string>().empty()) << k;
    EXPECT_TRUE(b["figures"][k]["raw"].is_object()) << k;
  }
  // The raw percentiles behind the latency figures.
  for (const char* q : {"p50_us", "p99_us", "p999_us", "max_us"}) {
    EXPECT_TRUE(b["figures"]["wakeup_p999_vs_cyclictest"]["raw"]["testbed_tick_wake"][q].is_number()) << q;
    EXPECT_TRUE(b["figures"]["wakeup_p999_vs_cyclictest"]["raw"]["cyclictest"][q].is_number()) << q;
    EXPECT_TRUE(b["figures"]["e2e_p50_vs_ddsperf"]["raw"]["testbed_e2e_command_to_telemetry"][q].is_number()) << q;
  }
  // The histogram PNGs and the data they were drawn from.
  const auto& plots = b["plots"];
  EXPECT_FALSE(plots.contains("error")) << plots.dump();
  for (const char* k : {"wakeup_vs_cyclictest", "tick_exec", "e2e_latency"}) {
    ASSERT_TRUE(plots.contains(k) && plots[k].is_string()) << k << ": " << plots.dump();
    const std::string png = slurp(out / plots[k].get<std::string>());
    EXPECT_EQ(png.substr(0, 4), "\x89PNG") << k;
  }
  for (const char* dat : {"wakeup_1khz.dat", "wakeup_cyclictest.dat", "tick_exec_100hz.dat", "tick_exec_1khz.dat",
                          "e2e_100hz.dat"}) {
    // At least one data row (the comment lines start with '#').
    const std::string data = slurp(out / dat);
    bool row = false;
    for (std::size_t at = 0; !row && at < data.size();) {
      row = data[at] != '#' && data[at] != '\n';
      const auto nl = data.find('\n', at);
      if (nl == std::string::npos) break;
      at = nl + 1;
    }
    EXPECT_TRUE(row) << dat << ":\n" << data;
  }
}

// Process faults, live: `hil fault inject rw-x process_kill` during a real-time run whose rw-x has
// a restart policy. `hil run` kills the driver, sees it die, starts it again; the gateway sees the
// device boot, configures and starts it, and the run passes with every node's last life exiting
// 0. A command for a node the scenario does not have is refused with the reason.
TEST(HilFault, KilledDriverIsRestartedAndTheRunPasses) {
  TempDir dir;
  const auto out = dir.path() / "run";
  const std::string domain = std::to_string(domain_for(17));
  std::string text = slurp(kRealtime);
  text.replace(text.find("duration_s: 30"), 14, "duration_s: 100");  // 10 s wall at 10x
  text.replace(text.find("../../../config"), 15, std::string(HIL_SOURCE_DIR) + "/config");
  const std::string rw_x = "{name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}}";
  ASSERT_NE(text.find(rw_x), std::string::npos);
  text.replace(text.find(rw_x), rw_x.size(),
               "{name: rw-x, type: rw-driver, params: {wheel: rw_x, node_id: 0x11}, "
               "restart: {policy: on_failure, max_restarts: 1, delay_s: 0.2}}");
  const auto file = dir.path() / "kill.yaml";
  std::ofstream(file) << text;
  auto run = spawn_hil({"run", file.string(), "--out", out.string(), "--domain", domain, "--no-plots", "--no-progress"},
                       dir.path() / "hil.txt");
  ASSERT_TRUE(wait_gateway_active(out, std::chrono::seconds(30))) << slurp(dir.path() / "hil.txt");
  const pid_t first = find_node(out, "rw-x");
  ASSERT_GT(first, 0);
  auto r = run_tool(dir, {"fault", "inject", "rw-x", "process_kill", "--name", "kill-rw-x", "--domain", domain});
  EXPECT_EQ(r.rc, 0) << r.text;
  EXPECT_NE(r.text.find("fault kill-rw-x injected by hil run"), std::string::npos) << r.text;
  r = run_tool(dir, {"fault", "inject", "rw-q", "process_kill", "--name", "nowhere", "--domain", domain});
  EXPECT_EQ(r.rc, 1) << r.text;
  EXPECT_NE(r.text.find("nowhere rejected by hil run: key 'target': no node 'rw-q' (nodes: dynamics, "
                        "sensors, adcs, can-gateway, rw-x, rw-y)"),
            std::string::npos) << r.text;

  const int rc = wait_exit(run.pid, std::chrono::seconds(120));
  ASSERT_EQ(rc, 0) << slurp(dir.path() / "hil.txt");
  const json s = read_summary(out);
  EXPECT_TRUE(s["passed"].get<bool>());
  EXPECT_EQ(s["metrics"]["node_restarts"].get<double>(), 1);
  EXPECT_EQ(s["metrics"]["nodes_failed"].get<double>(), 0);
  int rw_x_rows = 0;
  for (const auto& n : s["nodes"]) {
    if (n["name"] != "rw-x") continue;
    ++rw_x_rows;
    EXPECT_EQ(n["exit_code"], 0) << n.dump();
    EXPECT_NE(n["pid"].get<pid_t>(), first) << "the row is the restarted life";
    ASSERT_TRUE(n.contains("restarts")) << n.dump();
    ASSERT_EQ(n["restarts"].size(), 1u);
    EXPECT_EQ(n["restarts"][0]["died"], "killed by signal 9 (SIGKILL)");
  }
  EXPECT_EQ(rw_x_rows, 1);
  std::map<std::string, json> rows;
  for (const auto& row : s["faults"]) rows[row["fault"].get<std::string>()] = row;
  ASSERT_TRUE(rows.count("kill-rw-x")) << s["faults"].dump(2);
  const auto& kill = rows["kill-rw-x"];
  EXPECT_EQ(kill["planned_at_s"], "live");
  EXPECT_EQ(kill["device"], "rw_x");
  EXPECT_EQ(kill["outcome"], "detected") << kill.dump();
  std::set<std::string> seen;
  for (const auto& d : kill["detections"]) seen.insert(d.get<std::string>());
  // The launcher saw it die and start again; the gateway saw the device go silent and boot.
  for (const char* k : {"process_died", "process_restarted", "telemetry_lost", "device_rebooted", "device_restarted"}) {
    EXPECT_TRUE(seen.count(k)) << k << " missing: " << kill.dump();
  }
  ASSERT_TRUE(rows.count("nowhere"));
  EXPECT_EQ(rows["nowhere"]["outcome"], "rejected");
}
