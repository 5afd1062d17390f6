// Judges the files the vcan tier's bench left behind (tests/vcan/bench_in_vm.sh, run in the VM
// by the ctest entry vcan.bench) against a run of the same scenario on the userspace bus on the
// host (vcan.bench_userspace_reference). Directory: $HIL_VCAN_RESULTS
//   bench/run/summary.json        hil run --can socketcan:vcan0 (in the VM)
//   bench/vcan0.log               candump -L of vcan0 during that run
//   bench/canbusload.txt          canbusload vcan0@1000000 during that run
//   bench/injected.txt            cansend lines injected during that run
//   userspace/summary.json        hil run --can sim:NAME (on the host)
//   userspace/nodes/canbus.json   the userspace bus's own metrics

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bus/can/bus_load.hpp"
#include "bus/can/frame.hpp"

namespace hil::can {
namespace {

namespace fs = std::filesystem;

// Lockstep runs are deterministic: every tick's inputs are that tick's, whatever the transport
// and however fast the machine (the counters stale_truth / stale_effects prove it per run), and
// both runs execute the same binaries; so their physics agree bit for bit. The tolerance only
// leaves room for a libm that picks another code path on another CPU (the VM's TCG CPU model
// differs from the host's).
constexpr double kRelTol = 1e-9;

// Metrics that describe the machine or the transport, not the physics.
// Not compared: wall-clock figures, and what depends on them - the gateway's can_frames count the
// heartbeats it heard (one per device every 100 ms of wall time), device_boot_ms is a duration.
// The bus figures differ by the injected frames and the wall-clock traffic: compared per COB-ID
// in BusLoadAgreesWithCanbusloadAndTheUserspaceBus instead.
const std::set<std::string> kNotPhysics = {"wall_time_s", "realtime_factor", "nodes_alive_max",
                                           "can_frames", "device_boot_ms", "can_bus_frames",
                                           "can_bus_bits", "can_bus_load_pct", "can_bus_load_peak_pct",
                                           "can_bus_busy_s", "can_bus_max_wait_us", "stack_max_rss_MB",
                                           "stack_cpu_s",
                                           // Cyclone DDS's own heap use follows its wall-clock
                                           // traffic (heartbeats, acknowledgements).
                                           "loop_heap_allocations_dds",
                                           // The bench's injected RPDOs are detections on vcan0
                                           // only (checked by the bench run's own criteria).
                                           "fault_detections_unexpected",
                                           // Detections while the stack goes down follow the
                                           // order the nodes stop in.
                                           "fault_detections_at_shutdown",
                                           // The recording holds the wall-clock traffic too
                                           // (heartbeats, health and timing reports), and what
                                           // a writer wrote before the recorder matched it
                                           // depends on discovery's timing. lost_samples is
                                           // compared: 0 on both buses.
                                           "recorded_can_frames", "recorded_samples",
                                           "samples_before_join", "states_superseded",
                                           // How much of its sensors' history a restarted
                                           // flight software is handed depends on what the
                                           // dead reader had acknowledged.
                                           "history_samples_skipped"};

// Timing and resource figures (e2e_*, tick_*, stack_*) are wall-clock measurements too.
bool not_physics(const std::string& key) {
  return kNotPhysics.count(key) != 0 || key.rfind("e2e_", 0) == 0 || key.rfind("tick_", 0) == 0 ||
         key.rfind("stack_", 0) == 0;
}

// COB-IDs whose frame count depends on wall time or on the injected faults, not on the
// scenario: heartbeats (0x701..0x77F), the wheels' event-driven TPDO2 (0x281..0x2FF: status on
// change and a 1 s event timer) and EMCYs (0x081..0x0FF, the devices' answers to the injected
// RPDOs).
bool wall_clock_traffic(canid_t id) {
  return (id >= 0x701 && id <= 0x77F) || (id >= 0x281 && id <= 0x2FF) || (id >= 0x081 && id <= 0x0FF);
}

fs::path results_dir() {
  const char* d = std::getenv("HIL_VCAN_RESULTS");
  return d != nullptr ? fs::path(d) : fs::path();
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  return nlohmann::json::parse(in);
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

const nlohmann::json* node(const nlohmann::json& summary, const std::string& name) {
  for (const auto& n : summary.at("nodes")) {
    if (n.at("name") == name) return &n;
  }
  return nullptr;
}

class VcanResults : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = results_dir();
    ASSERT_FALSE(dir_.empty()) << "HIL_VCAN_RESULTS is not set (ctest sets it)";
  }
  fs::path need(const fs::path& rel) const {
    const fs::path p = dir_ / rel;
    EXPECT_TRUE(fs::exists(p)) << p << " is missing: run the whole vcan tier (ctest -L vcan)";
    return p;
  }
  fs::path dir_;
};

TEST_F(VcanResults, BenchPassedOnSocketCan) {
  const fs::path p = need("bench/run/summary.json");
  if (!fs::exists(p)) return;
  const auto s = read_json(p);
  EXPECT_EQ(s.at("can"), "socketcan:vcan0");
  EXPECT_TRUE(s.at("passed").get<bool>()) << s.dump(2);
  EXPECT_EQ(s.at("time_mode"), "lockstep");
  // The SocketCAN backend reports its bus load too (hil-canbus --monitor).
  ASSERT_TRUE(s.at("metrics").contains("can_bus_load_pct")) << s.at("metrics").dump();
  EXPECT_GT(s.at("metrics").at("can_bus_load_pct").get<double>(), 0.0);
  EXPECT_LT(s.at("metrics").at("can_bus_load_pct").get<double>(), 50.0);
}

TEST_F(VcanResults, BenchMetricsMatchTheUserspaceBusRun) {
  const fs::path pv = need("bench/run/summary.json");
  const fs::path pu = need("userspace/summary.json");
  if (!fs::exists(pv) || !fs::exists(pu)) return;
  const auto vm = read_json(pv);
  const auto us = read_json(pu);
  EXPECT_TRUE(us.at("passed").get<bool>());
  EXPECT_EQ(us.at("can").get<std::string>().rfind("sim:", 0), 0u);
  const auto& mv = vm.at("metrics");
  const auto& mu = us.at("metrics");
  int compared = 0;
  int exact = 0;
  for (const auto& [key, value] : mv.items()) {
    if (not_physics(key) || !value.is_number()) continue;
    ASSERT_TRUE(mu.contains(key)) << "metric " << key << " missing from the userspace run";
    const double a = value.get<double>();
    const double b = mu.at(key).get<double>();
    const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
    EXPECT_LE(std::abs(a - b) / scale, kRelTol)
        << key << ": socketcan " << a << ", userspace " << b;
    ++compared;
    if (a == b) ++exact;
  }
  EXPECT_GE(compared, 8);
  std::printf("compared %d physics metrics: %d bit-identical, tolerance %.0e relative\n", compared,
              exact, kRelTol);
  // Per tick, the same work: lockstep never went stale on either transport.
  for (const char* n : {"rw-x", "rw-y"}) {
    ASSERT_NE(node(vm, n), nullptr) << n;
    ASSERT_NE(node(us, n), nullptr) << n;
    const auto& cv = node(vm, n)->at("counters");
    const auto& cu = node(us, n)->at("counters");
    for (const char* c : {"syncs", "rpdo_applied", "stale_truth", "sync_counter_mismatches"}) {
      EXPECT_EQ(cv.at(c), cu.at(c)) << n << " " << c;
    }
    EXPECT_EQ(cv.at("stale_truth"), 0) << n;
  }
  const auto& dv = node(vm, "dynamics")->at("counters");
  EXPECT_EQ(dv.at("stale_effects"), 0);
  EXPECT_EQ(dv.at("ticks"), node(us, "dynamics")->at("counters").at("ticks"));
}

TEST_F(VcanResults, MalformedRpdosAreRejectedAndTheDevicesKeepRunning) {
  const fs::path ps = need("bench/run/summary.json");
  const fs::path pi = need("bench/injected.txt");
  if (!fs::exists(ps) || !fs::exists(pi)) return;
  const auto s = read_json(ps);
  std::map<canid_t, int> injected;  // per RPDO COB-ID
  for (const std::string& l : read_lines(pi)) {
    if (!l.empty()) ++injected[parse_frame(l).can_id];
  }
  ASSERT_FALSE(injected.empty());
  const std::map<std::string, canid_t> devices = {{"rw-x", 0x211}, {"rw-y", 0x212}};
  for (const auto& [name, cob] : devices) {
    const nlohmann::json* n = node(s, name);
    ASSERT_NE(n, nullptr) << name;
    EXPECT_EQ(n->at("exit_code"), 0) << name;
    const auto& c = n->at("counters");
    EXPECT_EQ(c.at("rejected_frames"), injected[cob]) << name << " counts each injected frame";
    // It kept running: every SYNC of the run was served.
    EXPECT_EQ(c.at("syncs"), node(s, "dynamics")->at("counters").at("ticks").get<int>() + 1)
        << name;
    // CiA 301: an RPDO shorter than its mapping is dropped and answered by EMCY 0x8210.
    EXPECT_EQ(c.at("rpdo_errors"), injected[cob]) << name;
    std::ifstream log(dir_ / "bench/run/logs" / (name + ".log"));
    std::stringstream text;
    text << log.rdbuf();
    char want[64];
    std::snprintf(want, sizeof want, "rejected malformed frame id 0x%03x", cob);
    EXPECT_NE(text.str().find(want), std::string::npos) << name << ".log lacks '" << want << "'";
  }
  // The gateway heard those EMCYs (and their error resets).
  const nlohmann::json* gw = node(s, "can-gateway");
  ASSERT_NE(gw, nullptr);
  EXPECT_GE(gw->at("counters").at("emcy_received").get<double>(), static_cast<double>(injected.size()));
  EXPECT_TRUE(s.at("passed").get<bool>());
}

// The load of the SocketCAN bus, computed by BusLoadMeter from the frames candump saw, against
// can-utils' canbusload watching the same interface, and against the userspace bus's own
// accounting of the same scenario (which saw everything but the injected frames).
double need_summary_sim_s(const fs::path& p) {
  return read_json(p).at("metrics").at("sim_time_s").get<double>();
}

TEST_F(VcanResults, BusLoadAgreesWithCanbusloadAndTheUserspaceBus) {
  const fs::path pl = need("bench/vcan0.log");
  const fs::path pc = need("bench/canbusload.txt");
  const fs::path pi = need("bench/injected.txt");
  const fs::path pb = need("userspace/nodes/canbus.json");
  if (!fs::exists(pl) || !fs::exists(pc) || !fs::exists(pi) || !fs::exists(pb)) return;

  BusLoadMeter meter(kDefaultBitrate);
  for (const std::string& l : read_lines(pl)) {  // "(1700000000.123456) vcan0 211#0102..."
    std::istringstream row(l);
    std::string stamp, iface, text;
    if (!(row >> stamp >> iface >> text)) continue;
    const double t = std::stod(stamp.substr(1));
    const auto t_ns = static_cast<std::int64_t>(t * 1e9);
    (void)meter.add(parse_frame(text), t_ns);
  }
  ASSERT_GT(meter.frames(), 0u);

  std::uint64_t cbl_frames = 0;
  std::uint64_t cbl_bits = 0;
  for (const std::string& l : read_lines(pc)) {  // " vcan0@1000000   425  47635  36224   4%"
    std::istringstream row(l);
    std::string iface;
    std::uint64_t frames = 0, bits = 0;
    if (!(row >> iface >> frames >> bits) || iface.rfind("vcan0@", 0) != 0) continue;
    cbl_frames += frames;
    cbl_bits += bits;
  }
  EXPECT_EQ(meter.frames(), cbl_frames) << "candump and canbusload saw different frames";
  // The run's own bus monitor (hil-canbus --monitor, the SocketCAN backend's can_bus_load_pct in
  // summary.json) saw the same frames as candump, per COB-ID, and the same load.
  {
    const auto mon = read_json(need("bench/run/nodes/canbus.json"));
    std::map<canid_t, std::uint64_t> dump_ids, mon_ids;
    for (const std::string& l : read_lines(pl)) {
      std::istringstream row(l);
      std::string stamp, iface, text;
      if (row >> stamp >> iface >> text) ++dump_ids[parse_frame(text).can_id];
    }
    for (const auto& [k, v] : mon.at("frames_by_id").items()) {
      mon_ids[static_cast<canid_t>(std::stoul(k, nullptr, 16))] = v.get<std::uint64_t>();
    }
    EXPECT_EQ(mon_ids, dump_ids) << "the bus monitor and candump saw different frames";
    EXPECT_EQ(mon.at("metrics").at("can_bus_frames").get<std::uint64_t>(), meter.frames());
    const double sim = need_summary_sim_s(need("bench/run/summary.json"));
    EXPECT_NEAR(mon.at("metrics").at("can_bus_load_pct").get<double>(),
                100.0 * meter.load_over(static_cast<std::int64_t>(sim * 1e9)), 1e-9);
  }
  EXPECT_EQ(meter.bits(), cbl_bits) << "frame_bits() disagrees with canbusload (worst case)";

  // The scenario's own traffic, frame for frame per COB-ID, against the userspace bus's count of
  // the same scenario: every SYNC, PDO, SDO and NMT frame; not the injected frames, heartbeats
  // and EMCYs (see wall_clock_traffic).
  std::map<canid_t, std::uint64_t> vcan_by_id;
  for (const std::string& l : read_lines(pl)) {
    std::istringstream row(l);
    std::string stamp, iface, text;
    if (!(row >> stamp >> iface >> text)) continue;
    ++vcan_by_id[parse_frame(text).can_id];
  }
  for (const std::string& l : read_lines(pi)) {
    if (!l.empty()) --vcan_by_id[parse_frame(l).can_id];
  }
  std::map<canid_t, std::uint64_t> sim_by_id;
  const auto bus_doc = read_json(pb);
  for (const auto& [k, v] : bus_doc.at("frames_by_id").items()) {
    sim_by_id[static_cast<canid_t>(std::stoul(k, nullptr, 16))] = v.get<std::uint64_t>();
  }
  std::uint64_t compared = 0;
  for (auto* m : {&vcan_by_id, &sim_by_id}) {
    for (auto it = m->begin(); it != m->end();) it = wall_clock_traffic(it->first) || it->second == 0 ? m->erase(it) : std::next(it);
  }
  for (const auto& [id, n] : vcan_by_id) {
    EXPECT_EQ(n, sim_by_id.count(id) != 0 ? sim_by_id.at(id) : 0u) << "COB-ID 0x" << std::hex << id;
    compared += n;
  }
  EXPECT_EQ(vcan_by_id.size(), sim_by_id.size()) << "identifiers seen on one bus only";
  EXPECT_GT(compared, 10000u);

  const auto s = read_json(need("bench/run/summary.json"));
  const double sim_s = s.at("metrics").at("sim_time_s").get<double>();
  std::printf(
      "vcan0: %llu frames, %llu bits (canbusload: %llu, %llu); %.3f s of wire time at 1 Mbit/s;\n"
      "load over the %.0f s simulated: %.3f %%; over the run's wall span %.1f s: %.2f %%\n",
      static_cast<unsigned long long>(meter.frames()),
      static_cast<unsigned long long>(meter.bits()), static_cast<unsigned long long>(cbl_frames),
      static_cast<unsigned long long>(cbl_bits), static_cast<double>(meter.busy_ns()) * 1e-9, sim_s,
      100.0 * meter.load_over(static_cast<std::int64_t>(sim_s * 1e9)),
      static_cast<double>(meter.span_ns()) * 1e-9, 100.0 * meter.average_load());
}

// The papers' scenarios on vcan0 against the same scenarios on the userspace bus: both pass,
// and every physics metric agrees (lockstep makes them deterministic: the transport must not
// change a bit of the physics).
TEST_F(VcanResults, PapersOnSocketCanMatchTheUserspaceBusRuns) {
  const char* env = std::getenv("HIL_VCAN_PAPERS");
  ASSERT_NE(env, nullptr) << "HIL_VCAN_PAPERS is not set (ctest sets it)";
  std::stringstream list(env);
  int scenarios = 0;
  for (std::string name; std::getline(list, name, ',');) {
    const fs::path pv = need("papers/" + name + "/summary.json");
    const fs::path pu = need("papers-userspace/" + name + "/summary.json");
    if (!fs::exists(pv) || !fs::exists(pu)) continue;
    const auto vm = read_json(pv);
    const auto us = read_json(pu);
    EXPECT_TRUE(vm.at("passed").get<bool>()) << name;
    EXPECT_TRUE(us.at("passed").get<bool>()) << name;
    EXPECT_EQ(vm.at("can"), "socketcan:vcan0") << name;
    int compared = 0;
    for (const auto& [key, value] : vm.at("metrics").items()) {
      if (not_physics(key) || !value.is_number()) continue;
      ASSERT_TRUE(us.at("metrics").contains(key)) << name << ": " << key;
      const double a = value.get<double>();
      const double b = us.at("metrics").at(key).get<double>();
      const double scale = std::max({std::abs(a), std::abs(b), 1e-300});
      EXPECT_LE(std::abs(a - b) / scale, kRelTol) << name << " " << key << ": socketcan " << a << ", userspace " << b;
      ++compared;
    }
    EXPECT_GT(compared, 5) << name;
    EXPECT_LT(vm.at("metrics").at("can_bus_load_pct").get<double>(), 50.0) << name;
    std::printf("%s: %d metrics agree; bus load %.2f %% on vcan0, %.2f %% on the userspace bus\n", name.c_str(),
                compared, vm.at("metrics").at("can_bus_load_pct").get<double>(),
                us.at("metrics").at("can_bus_load_pct").get<double>());
    ++scenarios;
  }
  EXPECT_GT(scenarios, 0);
}

// Redundant buses with bus B nominal: candump on vcan1 sees every tick's SYNC and PDOs, on vcan0
// only the devices' heartbeats; the gateway hears both devices on the redundant bus.
TEST_F(VcanResults, BusBNominalCarriesTheTrafficBusAHeartbeats) {
  const fs::path ps = need("papers/bus_b/summary.json");
  const fs::path l0 = need("papers/bus_b.vcan0.log");
  const fs::path l1 = need("papers/bus_b.vcan1.log");
  if (!fs::exists(ps) || !fs::exists(l0) || !fs::exists(l1)) return;
  const auto s = read_json(ps);
  EXPECT_TRUE(s.at("passed").get<bool>());
  EXPECT_EQ(s.at("can"), "socketcan:vcan1");
  EXPECT_EQ(s.at("can_redundant"), "socketcan:vcan0");
  auto count = [&](const fs::path& log) {
    std::map<canid_t, int> ids;
    for (const std::string& l : read_lines(log)) {
      std::istringstream row(l);
      std::string stamp, iface, text;
      if (row >> stamp >> iface >> text) ++ids[parse_frame(text).can_id];
    }
    return ids;
  };
  const auto a = count(l0);
  const auto b = count(l1);
  const int ticks = node(s, "dynamics")->at("counters").at("ticks").get<int>() + 1;
  EXPECT_EQ(b.count(0x080) ? b.at(0x080) : 0, ticks);
  EXPECT_EQ(b.count(0x211) ? b.at(0x211) : 0, ticks);
  EXPECT_EQ(b.count(0x192) ? b.at(0x192) : 0, ticks);
  ASSERT_FALSE(a.empty());
  // Only heartbeats on vcan0 — except where the master itself stalled (the emulated VM can stop
  // the gateway for a second): a device that misses the master's heartbeat does what CiA 302-6
  // asks, toggles to the other bus with an EMCY (0x8130, heartbeat error) and back once it hears
  // the master again. Such an EMCY is accepted only from a device whose log says both toggles,
  // with the gateway's own stall counted.
  const double stalls = node(s, "can-gateway")->at("counters").value("heartbeat_stalls", 0.0);
  auto toggled_and_back = [&](int node_id) {
    const char* name = node_id == 0x11 ? "rw-x" : node_id == 0x12 ? "rw-y" : nullptr;
    if (name == nullptr) return false;
    bool away = false, back = false;
    for (const std::string& l : read_lines(need(std::string("papers/bus_b/logs/") + name + ".log"))) {
      away = away || l.find("toggled to the redundant bus") != std::string::npos;
      back = back || (away && l.find("toggled to the nominal bus") != std::string::npos);
    }
    return away && back;
  };
  for (const auto& [id, n] : a) {
    if (id == 0x711 || id == 0x712) continue;
    const bool emcy = id > 0x080 && id < 0x100;
    EXPECT_TRUE(emcy && stalls > 0 && toggled_and_back(static_cast<int>(id - 0x080)))
        << "0x" << std::hex << id << " on vcan0 (" << std::dec << n << " frames; gateway stalls " << stalls << ")";
  }
  EXPECT_EQ(node(s, "can-gateway")->at("counters").at("devices_on_redundant_bus"), 2);
}

}  // namespace
}  // namespace hil::can
