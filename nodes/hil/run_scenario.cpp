#include "nodes/hil/run_scenario.hpp"

#include <spdlog/spdlog.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <set>
#include <thread>
#include <algorithm>
#include <cstdlib>

#include "bus/can/channel.hpp"
#include "bus/can/sim_bus.hpp"
#include "bus/dds/dds.hpp"
#include "bus/dds/security.hpp"
#include "nodes/common/deployment.hpp"
#include "bus/dds/topics.hpp"
#include "nodes/adcs/law_factory.hpp"
#include "nodes/common/yaml_reader.hpp"
#include "nodes/hil/report.hpp"
#include "nodes/hil/supervisor.hpp"
#include "nodes/recorder/csv_export.hpp"

namespace hil::launcher {

namespace {

// Whether process `pid` blocks signal `sig` (its SigBlk mask in /proc/PID/status). Any thread
// will do: the main thread's mask is the one /proc shows, and the node runtime sets it there
// before it starts any other thread.
// Sets a network interface up or down (SIOCSIFFLAGS, as `ip link set IFACE up|down` does; needs
// CAP_NET_ADMIN). Returns "" or what failed.
std::string set_link(const std::string& iface, bool up) {
  if (iface.size() >= IFNAMSIZ) return "interface name '" + iface + "' too long";
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return std::string("socket(AF_INET): ") + std::strerror(errno);
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, iface.c_str(), iface.size());
  std::string err;
  if (::ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) {
    err = "SIOCGIFFLAGS " + iface + ": " + std::strerror(errno);
  } else {
    ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
    if (::ioctl(fd, SIOCSIFFLAGS, &ifr) != 0) {
      err = "setting " + iface + (up ? " up: " : " down: ") + std::strerror(errno) +
            (errno == EPERM ? " (needs root or CAP_NET_ADMIN)" : "");
    }
  }
  ::close(fd);
  return err;
}

bool signal_blocked(pid_t pid, int sig) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("SigBlk:", 0) != 0) continue;
    const unsigned long long mask = std::stoull(line.substr(7), nullptr, 16);
    return ((mask >> (sig - 1)) & 1ULL) != 0;
  }
  return false;
}

std::atomic<int> g_interrupt{0};
/// The launcher's name in the FaultEvents it publishes (process faults, restarts).
constexpr const char* kLauncherNode = "hil run";
void on_interrupt(int sig) { g_interrupt.store(sig); }

std::string utc_stamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%dT%H%M%SZ", &tm);
  return buf;
}

struct Launch {
  std::string name;
  std::string type;
  std::filesystem::path exe;
  std::vector<std::string> args;
};

nlohmann::json read_json(const std::filesystem::path& f) {
  std::ifstream in(f);
  if (!in) return nullptr;
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nullptr;
  }
}

// Where a recording lost samples, from the recorder's counters: "TruthState 2 (sensors 2),
// can/A 1 dropped", so a failed no_lost_samples names the topic and the writer.
std::string lost_samples_where(const nlohmann::json& r) {
  if (!r.is_object()) return "see logs/recorder.log";
  std::string w;
  auto add = [&](const std::string& part) { w += (w.empty() ? "" : ", ") + part; };
  // Named copies: a range-for over value(...).items() would iterate a destroyed temporary.
  const nlohmann::json topics = r.value("topics", nlohmann::json::object());
  for (const auto& [topic, c] : topics.items()) {
    if (!c.is_object() || c.value("latest_value", false)) continue;  // superseded states are not lost
    const uint64_t n = c.value("missing", uint64_t{0}) + c.value("dds_lost", uint64_t{0});
    if (n == 0) continue;
    std::string by;
    const nlohmann::json writers = c.value("missing_by_writer", nlohmann::json::object());
    for (const auto& [writer, k] : writers.items()) {
      by += (by.empty() ? "" : ", ") + writer + " " + k.dump();
    }
    add(topic + " " + std::to_string(n) + (by.empty() ? "" : " (" + by + ")"));
  }
  const nlohmann::json buses = r.value("can", nlohmann::json::object());
  for (const auto& [bus, c] : buses.items()) {
    if (!c.is_object()) continue;
    if (const uint64_t n = c.value("rx_dropped", uint64_t{0}); n > 0) add(bus + " " + std::to_string(n) + " dropped");
    if (const uint64_t n = c.value("queue_dropped", uint64_t{0}); n > 0) {
      add(bus + " " + std::to_string(n) + " dropped by the recorder's full queue");
    }
  }
  return w.empty() ? "see logs/recorder.log" : w;
}

// True when the text file contains `what` (line by line: log lines are short).
bool file_contains(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.find(what) != std::string::npos) return true;
  }
  return false;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Runs scripts/plot-run on the out dir; returns the PNG files made (relative to out). A plot
// failure is a warning, never a failed run.
nlohmann::json make_plots(const RunOptions& opts, const std::filesystem::path& out) {
  nlohmann::json list = nlohmann::json::array();
  if (!opts.plots) return list;
  const auto script = std::filesystem::path(HIL_SOURCE_DIR) / "scripts" / "plot-run";
  if (access(script.c_str(), X_OK) != 0) {
    spdlog::warn("no plots: {} not found", script.string());
    return list;
  }
  const std::string cmd = shell_quote(script.string()) + " " + shell_quote(out.string()) + " > " +
                          shell_quote((out / "logs" / "plots.log").string()) + " 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    spdlog::warn("plotting failed: see {}", (out / "logs" / "plots.log").string());
  }
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(out / "plots", ec)) {
    if (e.path().extension() == ".png") list.push_back(("plots" / e.path().filename()).string());
  }
  std::sort(list.begin(), list.end());
  return list;
}

}  // namespace

std::filesystem::path self_dir() {
  std::error_code ec;
  auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::current_path() : p.parent_path();
}

nlohmann::json evaluate_criteria(const config::Scenario& s, const nlohmann::json& metrics,
                                 bool& all_passed) {
  nlohmann::json out = nlohmann::json::array();
  all_passed = true;
  for (const auto& c : s.criteria) {
    nlohmann::json row{{"name", c.name}, {"metric", c.metric}, {"op", c.op_text()},
                       {"limit", c.limit}};
    const auto it = metrics.find(c.metric);
    if (it == metrics.end() || !it->is_number()) {
      row["value"] = nullptr;
      row["passed"] = false;
      row["reason"] = "metric '" + c.metric + "' was not produced by any node";
    } else {
      const double v = it->get<double>();
      row["value"] = v;
      row["passed"] = c.passes(v);
    }
    all_passed = all_passed && row["passed"].get<bool>();
    out.push_back(row);
  }
  return out;
}

namespace {

// What run_scenario is doing, for the message of an unexpected error (it never aborts).
const char* g_stage = "starting";

int run_scenario_impl(const RunOptions& opts) {
  // 1. Validate everything before anything starts.
  config::Scenario sc;
  try {
    sc = config::load_scenario(opts.scenario);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "hil run: %s\n", e.what());
    return kExitBadInput;
  }
  // The flight software's law is built from configuration too: check it here, so a bad
  // parameter stops the run before any node starts.
  for (const auto* n : sc.nodes_of(config::NodeType::adcs)) {
    try {
      (void)adcs::make_law(sc, *n);
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "hil run: %s\n", e.what());
      return kExitBadInput;
    }
  }
  // Multi-host (deployment.hpp): with --host, this launcher runs that host's share of the nodes;
  // the others run on their hosts and meet this one's over DDS.
  std::optional<config::Deployment> deployment;
  try {
    deployment = config::load_deployment(opts.hosts.empty() ? opts.scenario : opts.hosts, sc);
  } catch (const config::ConfigError& e) {
    std::fprintf(stderr, "hil run: %s\n", e.what());
    return kExitBadInput;
  }
  if (!opts.hosts.empty() && !deployment) {
    std::fprintf(stderr, "hil run: --hosts %s: no 'hosts:' list in it\n", opts.hosts.c_str());
    return kExitBadInput;
  }
  const config::HostSpec* here = nullptr;
  if (!opts.host.empty()) {
    if (!deployment) {
      std::fprintf(stderr, "hil run: --host %s: the scenario names no hosts (give --hosts FILE)\n", opts.host.c_str());
      return kExitBadInput;
    }
    here = deployment->host(opts.host);
    if (here == nullptr) {
      std::string names;
      for (const auto& h : deployment->hosts) names += (names.empty() ? "" : ", ") + h.name;
      std::fprintf(stderr, "hil run: --host %s: not a host of %s (hosts: %s)\n", opts.host.c_str(),
                   deployment->file.c_str(), names.c_str());
      return kExitBadInput;
    }
  }
  auto runs_here = [&](const std::string& node) { return here == nullptr || deployment->host_of(node) == here; };
  const auto is_can_node = [](config::NodeType t) {
    return t == config::NodeType::can_gateway || t == config::NodeType::rw_driver ||
           t == config::NodeType::thruster_driver || t == config::NodeType::gimbal_driver;
  };
  bool can_here = false, plant_here = false;
  for (const auto& n : sc.nodes) {
    if (!runs_here(n.name)) continue;
    can_here = can_here || is_can_node(n.type);
    plant_here = plant_here || n.type == config::NodeType::dynamics;
  }
  // The recorder runs beside the plant (whose start waits for it); it records CAN where the
  // bus is on this host.
  const bool record = opts.record && plant_here;
  if (here != nullptr) {
    // This host's Cyclone configuration, for this launcher and every process it starts; a
    // CYCLONEDDS_URI of the user's comes after it (Cyclone merges in order: it wins).
    std::string uri = config::dds_config(*deployment, *here);
    if (const char* env = std::getenv("CYCLONEDDS_URI"); env != nullptr && env[0] != '\0') uri += std::string(",") + env;
    ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    std::string nodes;
    for (const auto& n : here->nodes) nodes += (nodes.empty() ? "" : ", ") + n;
    std::fprintf(stderr, "hil run: host '%s' of %s: nodes %s%s; DDS discovery %s%s\n", here->name.c_str(),
                 deployment->file.c_str(), nodes.c_str(), record ? ", recorder" : "",
                 deployment->discovery == config::Discovery::multicast ? "by multicast" : "by unicast peers",
                 here->interface.empty() ? "" : (" on " + here->interface).c_str());
  } else if (deployment) {
    std::fprintf(stderr, "hil run: every node runs on this host (%s names hosts: --host NAME runs one host's share)\n",
                 deployment->file.c_str());
  }

  // The buses: A from --can, B from --can-b (scenario can.redundant). The nominal one carries
  // the traffic; every CAN node gets it as --can and the other as --can-redundant.
  struct Bus {
    char letter = 'A';
    std::string spec;
    bool own = false;  // a userspace bus this run starts (unique name)
    bool sim = false;
    std::string name;  // userspace bus name
  };
  std::vector<Bus> buses;
  try {
    // resolve_spec explains its choice at info level; the launcher says it once itself below.
    const auto level = spdlog::get_level();
    spdlog::set_level(spdlog::level::warn);
    Bus a;
    a.letter = 'A';
    a.spec = can::resolve_spec(opts.can);
    // A launcher-owned userspace bus gets a name unique to this run, so parallel runs on one
    // host never share a bus by accident; `sim:NAME` given explicitly is taken as is.
    a.own = opts.can == "auto" && a.spec.rfind("sim:", 0) == 0;
    if (a.own) a.spec = "sim:hil-" + std::to_string(getpid());
    buses.push_back(a);
    if (sc.can.redundant) {
      Bus b;
      b.letter = 'B';
      if (opts.can_b == "auto") {
        // vcan1 beside vcan0, or a second userspace bus beside the first.
        b.spec = a.spec.rfind("socketcan:", 0) == 0 ? "socketcan:vcan1" : a.spec + "-b";
        b.own = a.own;
      } else {
        b.spec = can::resolve_spec(opts.can_b);
      }
      if (b.spec == a.spec) throw std::invalid_argument("bus B is the same bus as bus A (" + a.spec + ")");
      buses.push_back(b);
    }
    spdlog::set_level(level);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil run: --can: %s\n", e.what());
    return kExitBadInput;
  }
  for (auto& b : buses) {
    b.sim = b.spec.rfind("sim:", 0) == 0;
    b.name = b.sim ? b.spec.substr(4) : "";
  }
  const Bus& nominal = buses[sc.can.nominal == 'B' ? 1 : 0];
  const std::string can_spec = nominal.spec;
  const std::string redundant_spec = buses.size() > 1 ? buses[sc.can.nominal == 'B' ? 0 : 1].spec : "";
  const bool own_bus = buses[0].own;

  const auto bin = opts.bin_dir.empty() ? self_dir() : opts.bin_dir;
  std::vector<Launch> launches;
  auto common_args = [&](const std::string& name) {
    std::vector<std::string> a{"--scenario", std::filesystem::absolute(opts.scenario).string(),
                               "--name",     name,
                               "--domain",   std::to_string(opts.domain),
                               "--can",      can_spec};
    if (!redundant_spec.empty()) {
      a.push_back("--can-redundant");
      a.push_back(redundant_spec);
    }
    if (!opts.log_level.empty()) {
      a.push_back("--log-level");
      a.push_back(opts.log_level);
    }
    return a;
  };
  // Devices first, the clock master last (it waits for the others anyway).
  auto order = [](config::NodeType t) {
    switch (t) {
      case config::NodeType::rw_driver:
      case config::NodeType::thruster_driver:
      case config::NodeType::gimbal_driver: return 0;
      case config::NodeType::can_gateway: return 1;
      case config::NodeType::adcs: return 2;
      case config::NodeType::sensors: return 3;
      case config::NodeType::dynamics: return 4;
    }
    return 5;
  };
  std::vector<const config::NodeEntry*> entries;
  for (const auto& n : sc.nodes) {
    if (runs_here(n.name)) entries.push_back(&n);
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [&](auto* a, auto* b) { return order(a->type) < order(b->type); });
  for (const auto* n : entries) {
    launches.push_back({n->name, config::to_string(n->type), bin / config::executable_name(n->type),
                        common_args(n->name)});
    // The clock master starts tick 0 once the recorder is up too (its readers matched).
    if (record && n->type == config::NodeType::dynamics) {
      launches.back().args.push_back("--wait-for");
      launches.back().args.push_back("recorder");
    }
  }
  for (const auto& l : launches) {
    if (access(l.exe.c_str(), X_OK) != 0) {
      std::fprintf(stderr, "hil run: node '%s': executable %s not found (build the project first)\n",
                   l.name.c_str(), l.exe.c_str());
      return kExitBadInput;
    }
  }

  // Secure mode (docs/dds-security.md): every process joins the domain with its own identity
  // from opts.secure: each node by its name, the recorder as "recorder", and this launcher
  // (its fault events, and the dashboard it starts) as "hil".
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> dds_env;
  if (!opts.secure.empty()) {
    const std::string plain = dds::plain_config();
    std::vector<std::string> ids{"hil"};
    for (const auto& l : launches) ids.push_back(l.name);
    if (record) ids.push_back("recorder");
    std::string missing, all;
    for (const auto& id : ids) {
      all += (all.empty() ? "" : " ") + id;
      try {
        dds_env[id] = {{"CYCLONEDDS_URI", dds::secure_uri(opts.secure, id, plain)}};
      } catch (const std::runtime_error&) {
        missing += (missing.empty() ? "" : ", ") + id;
      }
    }
    if (!missing.empty()) {
      std::fprintf(stderr, "hil run: --secure %s: no certificate or permissions for %s (make them: "
                           "scripts/dds-security %s --nodes \"%s\")\n",
                   opts.secure.c_str(), missing.c_str(), opts.secure.c_str(), all.c_str());
      return kExitBadInput;
    }
    ::setenv("CYCLONEDDS_URI", dds_env["hil"].front().second.c_str(), 1);
  }

  const auto out = opts.out.empty() ? std::filesystem::path("out") / (sc.name + "-" + utc_stamp())
                                    : opts.out;
  std::error_code ec;
  std::filesystem::create_directories(out / "logs", ec);
  std::filesystem::remove_all(out / "nodes", ec);
  std::filesystem::create_directories(out / "nodes", ec);
  if (ec) {
    std::fprintf(stderr, "hil run: cannot create out dir %s: %s\n", out.c_str(), ec.message().c_str());
    return kExitBadInput;
  }
  for (auto& l : launches) {
    l.args.push_back("--out");
    l.args.push_back(std::filesystem::absolute(out).string());
  }

  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  g_interrupt = 0;

  const double timeout_s =
      opts.timeout_s > 0.0
          ? opts.timeout_s
          : 120.0 + 2.0 * sc.duration_s /
                        (sc.time.mode == config::TimeMode::realtime ? sc.time.time_scale : 1.0);
  const char* can_note = !own_bus ? ""
                         : can::kernel_has_socketcan()
                             ? " (userspace bus: no vcan0 on this host)"
                             : " (userspace bus: this kernel has no SocketCAN)";
  std::fprintf(stderr, "hil run: scenario '%s' (%s), %.1f s sim, %s mode, CAN %s%s, DDS domain %u\n",
               sc.name.c_str(), opts.scenario.c_str(), sc.duration_s,
               sc.time.mode == config::TimeMode::lockstep ? "lockstep" : "realtime",
               (can_spec + (redundant_spec.empty() ? "" : " (nominal; redundant " + redundant_spec + ")")).c_str(),
               can_note, opts.domain);
  std::fprintf(stderr, "hil run: out dir %s\n", out.c_str());

  // The run's DDS view: progress from SimClock, and every FaultEvent (a keep-all event stream:
  // the reader exists before any node starts, so none is missed).
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::Reader<msg::SimClock>> clock;
  std::unique_ptr<dds::Reader<msg::FaultEvent>> fault_reader;
  std::unique_ptr<dds::Reader<msg::NodeHealth>> health_reader;
  std::map<std::string, msg::NodeState> node_states;  // by NodeHealth (multi-host)
  std::vector<msg::FaultEvent> fault_log;
  try {
    participant = std::make_unique<dds::Participant>(opts.domain, dds::ParticipantOptions{.name = "hil run"});
    clock = std::make_unique<dds::Reader<msg::SimClock>>(*participant);
    fault_reader = std::make_unique<dds::Reader<msg::FaultEvent>>(*participant);
    // One host's share of a run: how many of the scenario's nodes are up is what NodeHealth
    // says, wherever they run.
    if (here != nullptr) health_reader = std::make_unique<dds::Reader<msg::NodeHealth>>(*participant);
  } catch (const std::exception& e) {
    spdlog::warn("no progress display and no fault table: {}", e.what());
  }
  std::vector<double> fault_wall_s;  // when the launcher received each event [s since start]
  const auto wall_start = std::chrono::steady_clock::now();
  auto take_faults = [&] {
    if (!fault_reader) return;
    msg::FaultEvent e{};
    while (fault_reader->take(e)) {
      fault_log.push_back(e);
      fault_wall_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count());
    }
  };
  // Process faults (nodes/common/faults_process.cpp) are the launcher's own: it kills or stops a
  // node at the first SimClock sample at or after at_s, answers the live FaultCommands of those
  // kinds, and restarts nodes that die as their restart policy says. Each step is a FaultEvent
  // from "hil run" (its own reader above receives them too, into the fault table).
  std::unique_ptr<dds::Writer<msg::FaultEvent>> event_writer;
  std::unique_ptr<dds::Reader<msg::FaultCommand>> command_reader;
  std::unique_ptr<dds::WaitSet> clock_ws;
  if (participant) {
    try {
      event_writer = std::make_unique<dds::Writer<msg::FaultEvent>>(*participant);
      command_reader = std::make_unique<dds::Reader<msg::FaultCommand>>(*participant);
      clock_ws = std::make_unique<dds::WaitSet>(*participant);
      clock_ws->attach(*clock);
    } catch (const std::exception& e) {
      spdlog::warn("no process faults and no restart events: {}", e.what());
      event_writer.reset();
      command_reader.reset();
      clock_ws.reset();
    }
  }
  const bool has_process_faults = std::any_of(sc.faults.begin(), sc.faults.end(), [](const config::FaultSpec& f) {
    return f.owner == config::FaultOwner::launcher;
  });
  if (has_process_faults && !clock_ws) {
    std::fprintf(stderr, "hil run: the scenario's process faults need the SimClock topic, and DDS is unavailable\n");
    return kExitBadInput;
  }

  // 2. Start. Infrastructure (the userspace CAN bus) has its own supervisor so that it is
  // stopped after the nodes that use it, never before.
  Supervisor infra;
  Supervisor sup;
  std::map<std::string, std::string> types;
  std::map<std::string, ChildSpec> child_specs;  // how each node was started: a restart repeats it
  std::string failure;
  const auto wall0 = std::chrono::steady_clock::now();
  std::size_t alive_max = 0;
  try {
    for (const Bus& b : buses) {
      if (!failure.empty()) break;
      if (!can_here) break;  // the CAN nodes run on another host, with their bus
      // The nominal bus's figures are can_bus_*; the redundant one's can_bus_redundant_*.
      const bool is_nominal = b.spec == can_spec;
      const std::string node = is_nominal ? "canbus" : "canbus-redundant";
      const std::string metrics = std::filesystem::absolute(out / "nodes" / (node + ".json")).string();
      std::vector<std::string> a;
      if (b.sim) {
        if (!b.own && can::sim_bus_running(b.name)) {
          spdlog::info("using the running userspace CAN bus '{}'", b.name);
          continue;
        }
        a = {"--bus", b.name, "--metrics", metrics};
      } else {
        // A SocketCAN bus: a monitor listens to every frame (as candump does) and reports the
        // bus's load and traffic as the userspace bus does.
        a = {"--monitor", b.spec, "--metrics", metrics};
      }
      if (!is_nominal) {
        a.push_back("--metric-prefix");
        a.push_back("can_bus_redundant_");
      }
      // In lockstep wall time means nothing to the bus: load is over the sim duration.
      if (sc.time.mode == config::TimeMode::lockstep) {
        a.push_back("--load-over-s");
        a.push_back(std::to_string(sc.duration_s));
      }
      if (!opts.log_level.empty()) {
        a.push_back("--log-level");
        a.push_back(opts.log_level);
      }
      const auto log = out / "logs" / (node + ".log");
      infra.start({node, bin / "hil-canbus", a, {}, log});
      types[node] = "canbus";
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      for (;;) {
        if (b.sim ? can::sim_bus_running(b.name) : file_contains(log, "monitoring CAN bus")) break;
        if (auto st = infra.wait_any(std::chrono::milliseconds(20))) {
          failure = "node '" + node + "' " + st->describe() + " before the bus came up";
          break;
        }
        if (std::chrono::steady_clock::now() > until) {
          failure = "CAN bus " + b.spec + " (node '" + node + "') did not come up within 10 s";
          break;
        }
      }
    }
    // The recorder: up, with its readers, before the first node writes anything.
    if (record && failure.empty()) {
      const std::string node = "recorder";
      std::vector<std::string> a{"--domain",  std::to_string(opts.domain),
                                 "--out",     std::filesystem::absolute(out / "recording.mcap").string(),
                                 "--metrics", std::filesystem::absolute(out / "nodes" / (node + ".json")).string()};
      for (const Bus& b : buses) {  // can/A, can/B
        if (!can_here) break;
        a.push_back("--can");
        a.push_back(b.spec);
      }
      if (!opts.log_level.empty()) {
        a.push_back("--log-level");
        a.push_back(opts.log_level);
      }
      const auto log = out / "logs" / (node + ".log");
      std::filesystem::remove_all(out / "csv", ec);
      infra.start({node, bin / "hil-recorder", a, dds_env[node], log});
      types[node] = "recorder";
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (failure.empty() && !file_contains(log, "recording to")) {
        if (auto st = infra.wait_any(std::chrono::milliseconds(20))) {
          failure = "node '" + node + "' " + st->describe() + " before it started recording";
        } else if (std::chrono::steady_clock::now() > until) {
          failure = "the recorder did not start within 10 s (see " + log.string() + ")";
        }
      }
    }
    // The live dashboard, up before tick 0 so the page shows the run from its start.
    if (!opts.dashboard.empty() && failure.empty()) {
      const std::string node = "dashboard";
      const auto log = out / "logs" / (node + ".log");
      infra.start({node, bin / "hil", {"monitor", "web", "--listen", opts.dashboard, "--domain", std::to_string(opts.domain)},
                   {}, log});
      types[node] = "dashboard";
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      for (;;) {
        std::string url;
        {
          std::ifstream f(log);
          for (std::string line; url.empty() && std::getline(f, line);) {
            if (line.rfind("dashboard: http", 0) == 0) url = line;
          }
        }
        if (!url.empty()) {
          std::fprintf(stderr, "hil run: %s\n", url.c_str());
          break;
        }
        if (auto st = infra.wait_any(std::chrono::milliseconds(20))) {
          failure = "the dashboard " + st->describe() + " (--dashboard " + opts.dashboard + "; see " + log.string() + ")";
          break;
        }
        if (std::chrono::steady_clock::now() > until) {
          failure = "the dashboard did not start within 10 s (see " + log.string() + ")";
          break;
        }
      }
    }
    for (const auto& l : launches) {
      if (!failure.empty()) break;
      child_specs[l.name] = {l.name, l.exe, l.args, dds_env[l.name], out / "logs" / (l.name + ".log")};
      sup.start(child_specs[l.name]);
      types[l.name] = l.type;
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }

  g_stage = "supervising the run";
  // 3. Supervise, with progress from the SimClock topic.
  const bool tty = isatty(STDERR_FILENO) != 0;
  auto last_print = std::chrono::steady_clock::now();
  msg::SimClock latest{};
  bool completed = false;
  int interrupted = 0;

  // Process faults and restarts.
  using SteadyClock = std::chrono::steady_clock;
  struct ProcessFault {
    config::FaultSpec spec;
    bool live = false;  // a FaultCommand's, injected when it came
    int state = 0;      // 0 pending, 1 stopped (a hang, until resume_at), 2 done, 3 bus down until until_tick
    SteadyClock::time_point resume_at{};
    bool bus_down = false;  // can_bus_loss: the medium is down now
  };
  std::vector<ProcessFault> process_faults;
  // A process fault is this launcher's when its node runs here (a bus fault: where the bus is).
  auto fault_here = [&](const std::string& target) {
    for (const auto& n : sc.nodes) {
      if (n.name == target) return runs_here(target);
    }
    return can_here;
  };
  for (const auto& f : sc.faults) {
    if (f.owner == config::FaultOwner::launcher && fault_here(f.target)) process_faults.push_back({f});
  }
  struct Life {  // a node's restarts
    int restarts = 0;
    std::optional<SteadyClock::time_point> restart_at;  // a restart is due then
    SteadyClock::time_point died{};
    std::string death;      // how its last life ended
    std::string killed_by;  // the process_kill fault that ended it, if one did
    nlohmann::json history = nlohmann::json::array();
  };
  std::map<std::string, Life> lives;
  int node_restarts = 0;
  bool clock_seen = false;
  const char* nl = opts.progress && tty ? "\n" : "";  // off the progress line
  auto sim_s = [&] { return static_cast<double>(latest.t_ns) * 1e-9; };
  auto launcher_event = [&](msg::FaultEventKind what, const std::string& fault, const std::string& target,
                            const std::string& kind, const std::string& message) {
    if (!event_writer) return;
    if (!event_writer->write(msg::make_fault_event(what, latest.t_ns, latest.tick, kLauncherNode, fault, target, kind, message))) spdlog::warn("fault event {} {} not published", kind, target);
    take_faults();  // delivered to our own reader at once: its wall time is the event's
  };
  // A bus's medium down or up again (can_bus_loss): the userspace bus server loses every frame
  // (SIGUSR1 / SIGUSR2), a SocketCAN interface goes down. Returns "" or why it could not.
  auto bus_medium = [&](const std::string& target, bool down) -> std::string {
    const char letter = target == "bus_a" ? 'A' : 'B';
    const Bus* b = nullptr;
    for (const auto& x : buses) {
      if (x.letter == letter) b = &x;
    }
    if (b == nullptr) return std::string("the run has no bus ") + letter;
    if (!b->sim) return set_link(b->spec.substr(std::string("socketcan:").size()), !down);
    const std::string node = b->spec == can_spec ? "canbus" : "canbus-redundant";
    if (!infra.pid_of(node)) return "bus " + b->spec + " is not served by this run (a userspace bus already running)";
    if (!infra.signal(node, down ? SIGUSR1 : SIGUSR2)) return "kill(2) failed: " + std::string(std::strerror(errno));
    return "";
  };
  auto inject = [&](ProcessFault& pf) {
    const auto& f = pf.spec;
    pf.state = 2;
    if (f.kind == "can_bus_loss") {
      if (const std::string err = bus_medium(f.target, true); !err.empty()) {
        launcher_event(msg::FaultEventKind::rejected, f.name, f.target, f.kind, err);
        return;
      }
      pf.bus_down = true;
      if (f.until_tick) pf.state = 3;
      std::fprintf(stderr, "%shil run: fault %s at t = %.2f s: %s\n", nl, f.name.c_str(), sim_s(), f.describe.c_str());
      launcher_event(msg::FaultEventKind::injected, f.name, f.target, f.kind, f.describe);
      return;
    }
    const auto pid = sup.pid_of(f.target);
    if (!pid || lives[f.target].restart_at) {
      launcher_event(msg::FaultEventKind::rejected, f.name, f.target, f.kind,
                     "node " + f.target + " is not running" + (lives[f.target].restart_at ? " (its restart is due)" : ""));
      return;
    }
    const bool kill = f.kind == "process_kill";
    if (f.kind == "dds_cutoff") {
      // Queued to the node's runtime, which cuts its own domain off (faults_process.cpp). Only
      // once the node blocks the signal: its default action would end the process.
      const int sig = config::dds_cutoff_signal();
      if (!signal_blocked(*pid, sig)) {
        launcher_event(msg::FaultEventKind::rejected, f.name, f.target, f.kind,
                       "node " + f.target + " is not ready for a DDS cut-off yet (still starting)");
        return;
      }
      sigval v{};
      v.sival_int = static_cast<int>(f.num.at("duration_s") * 1000.0 + 0.5);
      if (sigqueue(*pid, sig, v) != 0) {
        launcher_event(msg::FaultEventKind::rejected, f.name, f.target, f.kind,
                       "sigqueue(2) failed: " + std::string(std::strerror(errno)));
        return;
      }
    } else if (!sup.signal(f.target, kill ? SIGKILL : SIGSTOP)) {
      launcher_event(msg::FaultEventKind::rejected, f.name, f.target, f.kind, "kill(2) failed: " + std::string(std::strerror(errno)));
      return;
    }
    if (kill) {
      lives[f.target].killed_by = f.name;
    } else {
      pf.state = 1;
      pf.resume_at = SteadyClock::now() + std::chrono::duration_cast<SteadyClock::duration>(
                                              std::chrono::duration<double>(f.num.at("duration_s")));
    }
    std::fprintf(stderr, "%shil run: fault %s at t = %.2f s: %s (pid %d)\n", nl, f.name.c_str(), sim_s(),
                 f.describe.c_str(), static_cast<int>(*pid));
    launcher_event(msg::FaultEventKind::injected, f.name, f.target, f.kind, f.describe);
  };
  // A node died: the detection, then a restart if its policy covers it (true) or the run's end.
  auto restart_scheduled = [&](const ChildStatus& st) {
    auto& life = lives[st.name];
    const config::NodeEntry* entry = sc.node(st.name);
    const bool failed = !(st.state == ChildState::exited && st.exit_code == 0);
    launcher_event(msg::FaultEventKind::detected, "", st.name, "process_died",
                   "node " + st.name + " " + st.describe() + (life.killed_by.empty() ? "" : " (fault " + life.killed_by + ")"));
    life.killed_by.clear();
    if (entry == nullptr || !failed || entry->restart.policy != config::RestartPolicy::When::on_failure) return false;
    if (life.restarts >= entry->restart.max_restarts) {
      std::fprintf(stderr, "%shil run: node %s %s: no restart left (max_restarts %d)\n", nl, st.name.c_str(),
                   st.describe().c_str(), entry->restart.max_restarts);
      return false;
    }
    life.died = SteadyClock::now();
    life.death = st.describe();
    life.restart_at = life.died + std::chrono::duration_cast<SteadyClock::duration>(
                                      std::chrono::duration<double>(entry->restart.delay_s));
    std::fprintf(stderr, "%shil run: node %s %s at t = %.2f s: restarting it in %.1f s (restart %d of %d)\n", nl,
                 st.name.c_str(), st.describe().c_str(), sim_s(), entry->restart.delay_s, life.restarts + 1,
                 entry->restart.max_restarts);
    return true;
  };
  auto restart_due = [&] {
    for (auto& [name, life] : lives) {
      if (!life.restart_at || SteadyClock::now() < *life.restart_at) continue;
      life.restart_at.reset();
      ChildSpec spec = child_specs.at(name);
      spec.append_log = true;  // one log per node, every life in it
      // The node may want to know it joins a run in progress (the n-th restart).
      spec.env.emplace_back("HIL_RESTART", std::to_string(life.restarts + 1));
      std::ofstream(spec.log_file, std::ios::app) << "--- hil run: node " << name << " " << life.death
                                                  << "; started again (restart " << life.restarts + 1 << ") ---\n";
      pid_t pid = -1;
      try {
        pid = sup.start(spec);
      } catch (const std::exception& e) {
        failure = std::string("restarting: ") + e.what();
        return;
      }
      ++life.restarts;
      ++node_restarts;
      const double down_s = std::chrono::duration<double>(SteadyClock::now() - life.died).count();
      life.history.push_back({{"t_s", sim_s()}, {"died", life.death}, {"down_wall_s", down_s}, {"pid", pid}});
      launcher_event(msg::FaultEventKind::detected, "", name, "process_restarted",
                     fmt::format("{} started again (restart {}, pid {}) {:.0f} ms after: {}", name, life.restarts,
                                 pid, down_s * 1e3, life.death));
    }
  };
  // Live commands of the launcher's kinds (`hil fault inject NODE process_kill`), injected now.
  auto take_commands = [&] {
    if (!command_reader) return;
    msg::FaultCommand c{};
    while (command_reader->take(c)) {
      const std::string name = c.name.data(), target = c.target.data(), kind = c.kind.data();
      const auto owner = config::fault_owner(kind);
      // Another owner's kind is theirs; an unknown one is the gateway's to refuse, or ours without one.
      if (owner ? *owner != config::FaultOwner::launcher : !sc.nodes_of(config::NodeType::can_gateway).empty()) continue;
      if (!fault_here(target)) continue;  // another host's launcher answers it
      std::string why;
      for (const auto& f : sc.faults) {
        if (f.name == name) why = "fault name '" + name + "' already used in this run";
      }
      for (const auto& pf : process_faults) {
        if (pf.spec.name == name) why = "fault name '" + name + "' already used in this run";
      }
      if (why.empty()) {
        try {
          auto spec = config::parse_fault_command(sc, name, target, kind, c.params.data(), sim_s(), c.for_s);
          spdlog::info("fault command {} from {}: {} {}", name, c.sender.data(), kind, target);
          process_faults.push_back({std::move(spec), true});
          inject(process_faults.back());
        } catch (const config::ConfigError& e) {
          why = e.what();
        }
      }
      if (!why.empty()) {
        std::fprintf(stderr, "%shil run: fault command %s from %s rejected: %s\n", nl, name.c_str(), c.sender.data(),
                     why.c_str());
        launcher_event(msg::FaultEventKind::rejected, name, target, kind, why);
      }
    }
  };
  // Hangs that are over get SIGCONT; lost buses whose until_s came are back.
  auto resume_due = [&] {
    for (auto& pf : process_faults) {
      if (pf.state == 3 && clock_seen && latest.tick >= *pf.spec.until_tick) {
        pf.state = 2;
        const std::string err = bus_medium(pf.spec.target, false);
        pf.bus_down = !err.empty();
        std::fprintf(stderr, "%shil run: fault %s cleared at t = %.2f s: %s%s\n", nl, pf.spec.name.c_str(), sim_s(),
                     pf.spec.target.c_str(), err.empty() ? " back" : (" NOT back: " + err).c_str());
        launcher_event(msg::FaultEventKind::cleared, pf.spec.name, pf.spec.target, pf.spec.kind,
                       err.empty() ? std::string("the medium is back") : err);
      }
      if (pf.state != 1 || SteadyClock::now() < pf.resume_at) continue;
      pf.state = 2;
      const auto& f = pf.spec;
      if (f.kind == "dds_cutoff") {  // Cyclone lifts the cut by itself, in the node
        std::fprintf(stderr, "%shil run: fault %s cleared at t = %.2f s: %s back on the DDS domain\n", nl,
                     f.name.c_str(), sim_s(), f.target.c_str());
        launcher_event(msg::FaultEventKind::cleared, f.name, f.target, f.kind,
                       fmt::format("cut-off over after {:g} s", f.num.at("duration_s")));
        continue;
      }
      const bool ok = sup.signal(f.target, SIGCONT);
      std::fprintf(stderr, "%shil run: fault %s cleared at t = %.2f s: SIGCONT to %s\n", nl, f.name.c_str(), sim_s(),
                   f.target.c_str());
      launcher_event(msg::FaultEventKind::cleared, f.name, f.target, f.kind,
                     ok ? fmt::format("SIGCONT after {:g} s", f.num.at("duration_s"))
                        : std::string("the node is no longer running"));
    }
  };

  while (failure.empty()) {
    if (health_reader) {
      msg::NodeHealth h{};
      while (health_reader->take(h)) {
        if (sc.node(h.node.data()) != nullptr) node_states[h.node.data()] = h.state;
      }
      std::size_t active = 0;
      for (const auto& [n, st] : node_states) active += st == msg::NodeState::active ? 1 : 0;
      alive_max = std::max(alive_max, active + infra.running());
    } else {
      alive_max = std::max(alive_max, sup.running() + infra.running());
    }
    if (auto st = infra.wait_any(std::chrono::milliseconds(0))) {
      failure = "node '" + st->name + "' " + st->describe() + " during the run";
      break;
    }
    // Sleep until a node ends, at most 100 ms; less when a hang ends or a restart is due, and
    // from one SimClock sample to the next while a process fault waits for its time.
    auto wait = std::chrono::milliseconds(100);
    auto sooner = [&](SteadyClock::time_point t) {
      wait = std::min(wait, std::max(std::chrono::milliseconds(0),
                                     std::chrono::ceil<std::chrono::milliseconds>(t - SteadyClock::now())));
    };
    bool fault_pending = false;
    for (const auto& pf : process_faults) {
      if (pf.state == 1) sooner(pf.resume_at);
      fault_pending |= pf.state == 0 || pf.state == 3;
    }
    for (const auto& [name, life] : lives) {
      if (life.restart_at) sooner(*life.restart_at);
    }
    if (fault_pending && clock_ws) {
      (void)clock_ws->wait(std::min(wait, std::chrono::milliseconds(5)));
      wait = std::chrono::milliseconds(0);
    }
    std::optional<ChildStatus> ended = sup.wait_any(wait);
    if (ended && ended->name != "dynamics" && types[ended->name] != "dynamics" && restart_scheduled(*ended)) {
      ended.reset();
    }
    if (auto st = ended) {
      if (st->name == "dynamics" || types[st->name] == "dynamics") {
        if (st->state == ChildState::exited && st->exit_code == 0) {
          completed = true;
        } else {
          failure = "node '" + st->name + "' " + st->describe();
        }
      } else {
        failure = "node '" + st->name + "' " + st->describe() + " during the run";
      }
      if (!failure.empty()) {
        const auto tail = tail_lines(out / "logs" / (st->name + ".log"), 8);
        if (!tail.empty()) std::fprintf(stderr, "--- last lines of %s.log ---\n%s", st->name.c_str(), tail.c_str());
      }
      break;
    }
    if ((interrupted = g_interrupt.load()) != 0) {
      failure = "interrupted by signal " + std::to_string(interrupted);
      break;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    if (wall > timeout_s) {
      failure = "wall-clock limit of " + std::to_string(static_cast<int>(timeout_s)) + " s exceeded";
      break;
    }
    if (clock) {
      msg::SimClock c{};
      while (clock->take(c)) {
        latest = c;
        clock_seen = true;
      }
    }
    // A host without the plant: the run is over when the plant's clock says so (its last
    // SimClock sample), as it is over on the plant's host when the plant exits.
    if (!plant_here && clock_seen && latest.end) {
      completed = true;
      break;
    }
    for (auto& pf : process_faults) {
      if (pf.state == 0 && clock_seen && latest.tick >= pf.spec.at_tick) inject(pf);
    }
    resume_due();
    restart_due();
    if (!failure.empty()) break;
    take_commands();
    take_faults();
    if (opts.progress && std::chrono::steady_clock::now() - last_print > std::chrono::seconds(1)) {
      last_print = std::chrono::steady_clock::now();
      const double t = static_cast<double>(latest.t_ns) * 1e-9;
      std::fprintf(stderr, "%s[%3.0f%%] sim %7.1f / %.1f s  tick %llu  %5.1fx real time  %zu nodes%s",
                   tty ? "\r" : "", 100.0 * t / sc.duration_s, t, sc.duration_s,
                   static_cast<unsigned long long>(latest.tick), wall > 0 ? t / wall : 0.0,
                   sup.running() + infra.running(), tty ? "" : "\n");
      std::fflush(stderr);
    }
  }
  if (opts.progress && tty) std::fprintf(stderr, "\n");

  g_stage = "stopping the nodes";
  // 4. Stop everything; a node that needs SIGKILL is a failure. A SocketCAN bus a fault took
  // down comes back first: the interface outlives the run.
  for (auto& pf : process_faults) {
    if (!pf.bus_down) continue;
    pf.bus_down = false;
    if (const std::string err = bus_medium(pf.spec.target, false); !err.empty()) {
      std::fprintf(stderr, "hil run: %s could not be brought back after the run: %s\n", pf.spec.target.c_str(), err.c_str());
    }
  }
  auto finals = infra.children();
  {
    const auto nodes_final = sup.stop_all(std::chrono::seconds(5));
    const auto infra_final = infra.stop_all(std::chrono::seconds(5));
    finals = infra_final;
    finals.insert(finals.end(), nodes_final.begin(), nodes_final.end());
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  take_faults();

  g_stage = "collecting the nodes' results";
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json nodes = nlohmann::json::array();
  int bad_exits = 0;
  double rss_kB = 0.0, cpu_s = 0.0, heap_ours = 0.0, heap_dds = 0.0;
  // Every node's timed paths (loops, DDS and CAN hops, end to end): p50/p99/p99.9/max/count.
  nlohmann::json timing = nlohmann::json::object();
  for (const auto& st : finals) {
    // A restarted node's earlier lives (deaths its restart policy covered) are its "restarts";
    // its last life is its status.
    const auto later = static_cast<std::ptrdiff_t>(&st - finals.data()) + 1;
    if (std::any_of(finals.begin() + later, finals.end(), [&](const ChildStatus& o) { return o.name == st.name; })) continue;
    nlohmann::json n{{"name", st.name}, {"type", types[st.name]}, {"pid", st.pid}};
    if (lives.count(st.name) != 0 && !lives[st.name].history.empty()) n["restarts"] = lives[st.name].history;
    if (st.state == ChildState::exited) {
      n["exit_code"] = st.exit_code;
    } else {
      n["exit_code"] = nullptr;
      n["signal"] = st.signal;
    }
    n["status"] = st.describe();
    // The dashboard ends as `hil monitor web` does when stopped: 130.
    const int clean_exit = types[st.name] == "dashboard" ? 130 : 0;
    if (!(st.state == ChildState::exited && (st.exit_code == 0 || st.exit_code == clean_exit))) ++bad_exits;
    const auto j = read_json(out / "nodes" / (st.name + ".json"));
    if (j.is_object()) {
      if (j.contains("counters") && j["counters"].is_object()) {
        n["counters"] = j["counters"];
        heap_ours += j["counters"].value("loop_heap_allocations", 0.0);
        heap_dds += j["counters"].value("loop_heap_allocations_dds", 0.0);
      }
      if (j.contains("timing") && j["timing"].is_object()) timing[st.name] = j["timing"];
      if (j.contains("resources") && j["resources"].is_object()) {
        const auto& r = j["resources"];
        n["resources"] = r;
        rss_kB += r.value("max_rss_kB", 0.0);
        cpu_s += r.value("cpu_user_s", 0.0) + r.value("cpu_system_s", 0.0);
      }
      if (j.contains("metrics") && j["metrics"].is_object()) {
        for (const auto& [k, v] : j["metrics"].items()) {
          if (metrics.contains(k)) spdlog::warn("metric '{}' reported by two nodes; keeping the first", k);
          else metrics[k] = v;
        }
      }
    }
    nodes.push_back(n);
  }
  g_stage = "making the fault table";
  // The fault table: each scenario fault with its injection and the first detection on its
  // device after it (sim time); detections no fault explains are counted apart.
  nlohmann::json fault_table = nlohmann::json::array();
  nlohmann::json unexplained = nlohmann::json::array();  // detections no injected fault explains
  nlohmann::json fault_events = nlohmann::json::array();
  {
    auto text = [](const auto& a) { return std::string(a.data()); };
    static const char* kWhat[] = {"injected", "cleared", "detected", "rejected", "reaction"};
    std::vector<bool> explained(fault_log.size(), false);
    double latency_max = 0.0;
    int injected = 0, detected = 0;
    // The events as a CSV too, for the fault-timeline plot (scripts/plot-run).
    if (!fault_log.empty()) {
      std::ofstream csv(out / "fault_events.csv");
      csv << "t_s,what,target,kind,label\n";
      for (const auto& e : fault_log) {
        // The label: "target kind", or for a mode change the mode it went to.
        std::string label = text(e.target) + " " + text(e.kind);
        const std::string m = text(e.message);
        if (text(e.kind) == "mode" && m.find("-> ") != std::string::npos) {
          label = m.substr(m.find("-> ") + 3);
          label = label.substr(0, label.find(' '));
        }
        for (char& c : label) c = c == ',' ? ' ' : c;
        csv << fmt::format("{:.3f},{},{},{},{}\n", static_cast<double>(e.t_ns) * 1e-9,
                           kWhat[std::min(static_cast<int>(e.what), 4)], text(e.target), text(e.kind), label);
      }
    }
    for (const auto& e : fault_log) {
      fault_events.push_back({{"t_s", static_cast<double>(e.t_ns) * 1e-9}, {"tick", e.tick},
                              {"what", kWhat[std::min(static_cast<int>(e.what), 4)]}, {"node", text(e.node)},
                              {"fault", text(e.fault)}, {"target", text(e.target)}, {"kind", text(e.kind)},
                              {"message", text(e.message)}});
      // When the launcher had it, in wall time: how long a recovery took when sim time stood still.
      const auto i = static_cast<std::size_t>(&e - fault_log.data());
      if (i < fault_wall_s.size()) fault_events.back()["received_wall_s"] = fault_wall_s[i];
    }
    // The scenario's faults, then the live ones (`hil fault inject`) in the order they came.
    struct Planned {
      std::string name, kind, target, device;
      std::optional<double> at_s;
      std::string node;  // process faults: the node, which the launcher's own detections name
      bool whole_bus = false;  // can_bus_loss: every CAN device's detections are its own
    };
    std::vector<Planned> planned;
    auto node_of = [](const config::FaultSpec& f) {
      return f.owner == config::FaultOwner::launcher ? f.target : std::string();
    };
    for (const auto& f : sc.faults) {
      planned.push_back({f.name, f.kind, f.target, f.device, f.at_s, node_of(f), f.kind == "can_bus_loss"});
    }
    for (const auto& pf : process_faults) {
      if (pf.live) {
        planned.push_back({pf.spec.name, pf.spec.kind, pf.spec.target, pf.spec.device, std::nullopt, pf.spec.target,
                           pf.spec.kind == "can_bus_loss"});
      }
    }
    std::set<std::string> can_devices;
    for (const auto* g : sc.nodes_of(config::NodeType::can_gateway)) {
      for (const auto& d : g->gateway.devices) can_devices.insert(d.name());
    }
    for (const auto& e : fault_log) {
      if (e.what != msg::FaultEventKind::injected && e.what != msg::FaultEventKind::rejected) continue;
      const std::string n = text(e.fault);
      if (n.empty() || std::any_of(planned.begin(), planned.end(), [&](const Planned& p) { return p.name == n; })) continue;
      planned.push_back({n, text(e.kind), text(e.target), text(e.target), std::nullopt, {}});
    }
    for (const auto& f : planned) {
      nlohmann::json row{{"fault", f.name}, {"kind", f.kind}, {"target", f.target}, {"device", f.device},
                         {"planned_at_s", f.at_s ? nlohmann::json(*f.at_s) : nlohmann::json("live")}};
      const msg::FaultEvent* inj = nullptr;
      for (const auto& e : fault_log) {
        if (text(e.fault) != f.name) continue;
        if (e.what == msg::FaultEventKind::injected && !inj) inj = &e;
        if (e.what == msg::FaultEventKind::rejected) row["rejected"] = text(e.message);
        if (e.what == msg::FaultEventKind::cleared) row["cleared_at_s"] = static_cast<double>(e.t_ns) * 1e-9;
      }
      if (inj) {
        ++injected;
        row["injected_at_s"] = static_cast<double>(inj->t_ns) * 1e-9;
        std::vector<std::string> detectors;
        // The first detection by the stack; the launcher's own (a process it saw die) only when
        // no node of the stack noticed anything.
        const auto inj_i = static_cast<std::size_t>(inj - fault_log.data());
        auto first_detection = [&](std::size_t i) {
          const auto& e = fault_log[i];
          row["detected_at_s"] = static_cast<double>(e.t_ns) * 1e-9;
          row["detection_latency_s"] = static_cast<double>(e.t_ns - inj->t_ns) * 1e-9;
          // In lockstep a silent node stops sim time: wall time is then the telling latency.
          if (i < fault_wall_s.size() && inj_i < fault_wall_s.size()) {
            row["detection_latency_wall_s"] = fault_wall_s[i] - fault_wall_s[inj_i];
          }
          row["detected_by"] = text(e.node) + ": " + text(e.kind);
          row["detection"] = text(e.message);
          latency_max = std::max(latency_max, static_cast<double>(e.t_ns - inj->t_ns) * 1e-9);
        };
        std::optional<std::size_t> own;
        for (std::size_t i = 0; i < fault_log.size(); ++i) {
          const auto& e = fault_log[i];
          const bool on_it = text(e.target) == f.device || (!f.node.empty() && text(e.target) == f.node) ||
                             (f.whole_bus && can_devices.count(text(e.target)) != 0);
          if (e.what != msg::FaultEventKind::detected || !on_it || e.t_ns < inj->t_ns) continue;
          explained[i] = true;
          if (text(e.node) == kLauncherNode) {
            if (!own) own = i;
          } else if (!row.contains("detected_at_s")) {
            first_detection(i);
          }
          detectors.push_back(text(e.kind));
        }
        if (own && !row.contains("detected_at_s")) first_detection(*own);
        row["detections"] = detectors;
        // The flight software's reaction: its first one on the same device after the detection
        // (isolating it), then any mode change that followed.
        if (row.contains("detected_at_s")) {
          const auto t_det = static_cast<int64_t>(row["detected_at_s"].get<double>() * 1e9 + 0.5);
          std::string reaction;
          int64_t t_react = -1;
          for (const auto& e : fault_log) {
            if (e.what != msg::FaultEventKind::reaction || e.t_ns < t_det) continue;
            if (t_react < 0 && text(e.target) == f.device) {
              t_react = e.t_ns;
              reaction = text(e.message);
              row["reaction_at_s"] = static_cast<double>(e.t_ns) * 1e-9;
            } else if (t_react >= 0 && text(e.kind) == "mode" && e.t_ns - t_react <= 1'000'000'000) {
              reaction += "; " + text(e.message);  // the mode change it caused (within 1 s)
              break;
            }
          }
          if (!reaction.empty()) row["reaction"] = reaction;
        }
        if (row.contains("detected_at_s")) ++detected;
      }
      row["outcome"] = row.contains("rejected") ? "rejected" : !inj ? "not injected"
                       : row.contains("detected_at_s") ? "detected" : "not detected";
      fault_table.push_back(row);
    }
    // A detection stamped at the run's last tick or later comes from the stack going down (the
    // nodes stop one by one after the clock master's end: a device stopped before the gateway
    // looks silent): listed, but not a false alarm.
    int unexpected = 0, at_shutdown = 0;
    const auto end_ns = static_cast<int64_t>(sc.duration_s * 1e9) - sc.time.control_period_ns / 2;
    for (std::size_t i = 0; i < fault_log.size(); ++i) {
      if (fault_log[i].what != msg::FaultEventKind::detected || explained[i]) continue;
      if (fault_log[i].t_ns >= end_ns) {
        ++at_shutdown;
      } else {
        ++unexpected;
        const auto& e = fault_log[i];
        unexplained.push_back({{"t_s", static_cast<double>(e.t_ns) * 1e-9}, {"node", text(e.node)},
                               {"target", text(e.target)}, {"kind", text(e.kind)}, {"message", text(e.message)}});
      }
    }
    metrics["fault_detections_at_shutdown"] = at_shutdown;
    metrics["faults_injected"] = injected;
    metrics["faults_detected"] = detected;
    metrics["fault_detection_latency_max_s"] = latency_max;
    metrics["fault_detections_unexpected"] = unexpected;
  }
  metrics["nodes_alive_max"] = alive_max;
  metrics["node_restarts"] = node_restarts;
  metrics["nodes_failed"] = bad_exits;
  metrics["wall_time_s"] = wall_s;
  // The nodes' peak resident memory summed (an upper bound of the stack's: peaks need not
  // coincide) and their CPU time.
  metrics["stack_max_rss_MB"] = rss_kB / 1024.0;
  metrics["stack_cpu_s"] = cpu_s;
  // Heap allocations in the nodes' loops after warm-up (heap_watch.hpp): the testbed's own
  // code, and Cyclone DDS's (it allocates the serialised copy of most samples it writes).
  metrics["loop_heap_allocations"] = heap_ours;
  metrics["loop_heap_allocations_dds"] = heap_dds;

  g_stage = "judging the criteria";
  bool criteria_ok = false;
  nlohmann::json criteria = evaluate_criteria(sc, metrics, criteria_ok);
  // One host's share of a multi-host run: a criterion on a metric no node here produced is
  // another host's to judge (its summary has it), listed apart and not counted here.
  nlohmann::json elsewhere = nlohmann::json::array();
  if (here != nullptr) {
    nlohmann::json kept = nlohmann::json::array();
    criteria_ok = true;
    for (auto& c : criteria) {
      if (c["value"].is_null()) {
        c.erase("passed");
        c["reason"] = "metric '" + c["metric"].get<std::string>() + "' comes from a node on another host";
        elsewhere.push_back(c);
        continue;
      }
      criteria_ok = criteria_ok && c["passed"].get<bool>();
      kept.push_back(c);
    }
    criteria = kept;
  }
  nlohmann::json exits{{"name", "all_nodes_exit_0"}, {"metric", "nodes_failed"}, {"op", "<="},
                       {"limit", 0}, {"value", bad_exits}, {"passed", bad_exits == 0}};
  criteria.push_back(exits);
  // A recording loses nothing: every writer's sequence without a gap, nothing DDS or a CAN
  // channel dropped (nodes/recorder/main.cpp).
  bool recording_ok = true;
  if (record) {
    const bool have = metrics.contains("lost_samples") && metrics["lost_samples"].is_number();
    const double lost = have ? metrics["lost_samples"].get<double>() : 0.0;
    recording_ok = have && lost <= 0.0;
    nlohmann::json c{{"name", "no_lost_samples"}, {"metric", "lost_samples"}, {"op", "<="},
                     {"limit", 0}, {"passed", recording_ok}};
    if (have) c["value"] = lost;
    else c["reason"] = "the recorder reported no lost_samples (see logs/recorder.log)";
    if (have && lost > 0.0) c["where"] = lost_samples_where(read_json(out / "nodes" / "recorder.json"));
    criteria.push_back(c);
  }
  const bool passed = failure.empty() && completed && criteria_ok && bad_exits == 0 && recording_ok;

  nlohmann::json summary{{"scenario", sc.name},
                         {"file", opts.scenario.string()},
                         {"description", sc.description},
                         {"passed", passed},
                         {"criteria", criteria},
                         {"metrics", metrics},
                         {"nodes", nodes},
                         {"timing", timing},
                         {"faults", fault_table},
                         {"unexplained_detections", unexplained},
                         {"fault_events", fault_events},
                         {"can", can_spec},
                         {"can_redundant", redundant_spec.empty() ? nlohmann::json(nullptr) : nlohmann::json(redundant_spec)},
                         {"dds_domain", opts.domain},
                         {"time_mode", sc.time.mode == config::TimeMode::lockstep ? "lockstep" : "realtime"}};
  if (!failure.empty()) summary["failure"] = failure;
  if (here != nullptr) {
    summary["host"] = {{"name", here->name}, {"hosts_file", deployment->file.string()}, {"nodes", here->nodes},
                       {"discovery", deployment->discovery == config::Discovery::multicast ? "multicast" : "unicast"}};
    summary["criteria_elsewhere"] = elsewhere;
  }
  if (record) {
    // The CSV export, here rather than in the recorder: a long run's takes seconds, and the
    // recorder is stopped within the same 5 s as the bus.
    nlohmann::json csv = nullptr;
    try {
      const auto x = record::export_csv(out / "recording.mcap", out / "csv");
      csv = {{"dir", "csv"}, {"files", x.files.size()}, {"rows", x.rows}};
    } catch (const std::exception& e) {
      std::fprintf(stderr, "hil run: CSV export: %s\n", e.what());
      csv = {{"error", e.what()}};
    }
    // Where the recording is and what it holds per topic and bus (counts, gaps, drops).
    const auto r = read_json(out / "nodes" / "recorder.json");
    nlohmann::json rec{{"file", "recording.mcap"}, {"csv", csv}};
    if (r.is_object()) {
      for (const char* k : {"topics", "can"}) {
        if (r.contains(k)) rec[k] = r[k];
      }
    }
    summary["recording"] = rec;
  }
  g_stage = "writing the summary and the report";
  summary["plots"] = make_plots(opts, out);
  if (!opts.baseline.empty()) {
    auto f = opts.baseline;
    if (std::filesystem::is_directory(f)) f /= "summary.json";
    const auto b = read_json(f);
    if (!b.is_object() || !b.contains("metrics")) {
      spdlog::warn("baseline {} is not a summary.json: no comparison", f.string());
    } else {
      nlohmann::json ratios = nlohmann::json::object();
      for (const auto& [k, v] : metrics.items()) {
        const bool compared = k.find("error_deg") != std::string::npos || k == "jet_impulse_Nms";
        if (!compared || !v.is_number() || !b["metrics"].contains(k)) continue;
        const double mine = v.get<double>(), theirs = b["metrics"][k].get<double>();
        if (mine > 0.0) ratios[k] = theirs / mine;
      }
      summary["baseline"] = {{"scenario", b.value("scenario", "")}, {"file", f.string()},
                             {"ratio_baseline_over_this", ratios}};
    }
  }
  {
    std::ofstream f(out / "summary.json");
    f << summary.dump(2) << "\n";
    if (!f) std::fprintf(stderr, "hil run: cannot write %s/summary.json\n", out.c_str());
  }
  if (const std::string why = write_report(out, &summary); !why.empty()) {
    std::fprintf(stderr, "hil run: no report.html: %s\n", why.c_str());
  }

  g_stage = "printing the result";
  // 5. Report.
  std::printf("scenario %s: %s\n", sc.name.c_str(), passed ? "PASSED" : "FAILED");
  if (!failure.empty()) std::printf("  failure: %s\n", failure.c_str());
  for (const auto& c : criteria) {
    const std::string value = c["value"].is_null() ? "(missing)" : c["value"].dump();
    std::printf("  [%s] %-28s %14s %s %s\n", c["passed"].get<bool>() ? "pass" : "FAIL",
                c["name"].get<std::string>().c_str(), value.c_str(),
                c["op"].get<std::string>().c_str(), c["limit"].dump().c_str());
    if (c.contains("where")) std::printf("         lost: %s\n", c["where"].get<std::string>().c_str());
  }
  for (const auto& c : elsewhere) {
    std::printf("  [elsewhere] %-23s judged on the host that produces %s\n", c["name"].get<std::string>().c_str(),
                c["metric"].get<std::string>().c_str());
  }
  if (summary.contains("baseline")) {
    for (const auto& [k, v] : summary["baseline"]["ratio_baseline_over_this"].items()) {
      std::printf("  against %s: %s %.4g x\n", summary["baseline"]["scenario"].get<std::string>().c_str(),
                  k.c_str(), v.get<double>());
    }
  }
  if (!fault_table.empty()) {
    std::printf("  faults                 %-24s %-10s %9s %9s %9s  %s\n", "kind", "target", "injected", "detected",
                "latency", "detected by");
    for (const auto& r : fault_table) {
      auto num = [&](const char* k) { return r.contains(k) ? fmt::format("{:.2f}", r[k].get<double>()) : std::string("-"); };
      std::printf("    %-20s %-24s %-10s %9s %9s %9s  %s\n", r["fault"].get<std::string>().c_str(),
                  r["kind"].get<std::string>().c_str(), r["target"].get<std::string>().c_str(), num("injected_at_s").c_str(),
                  num("detected_at_s").c_str(), num("detection_latency_s").c_str(),
                  r.value("detected_by", r["outcome"].get<std::string>()).c_str());
      if (r.contains("reaction")) {
        std::printf("      reaction at %s s: %s\n", num("reaction_at_s").c_str(), r["reaction"].get<std::string>().c_str());
      }
      if (r.contains("detection_latency_wall_s") && r["kind"].get<std::string>().rfind("process_", 0) == 0) {
        std::printf("      detected %.3f s of wall time after the injection (%s)\n",
                    r["detection_latency_wall_s"].get<double>(), r.value("detected_by", std::string()).c_str());
      }
    }
  }
  // A false alarm is named, so a failed no_unexplained_alarm says which detector raised it.
  for (const auto& u : unexplained) {
    std::printf("  unexplained detection at %.3f s: %s: %s on %s (%s)\n", u["t_s"].get<double>(),
                u["node"].get<std::string>().c_str(), u["kind"].get<std::string>().c_str(),
                u["target"].get<std::string>().c_str(), u["message"].get<std::string>().c_str());
  }
  // Where the time went, per node and path (summary.json "timing" has p99.9 and the kinds).
  if (!timing.empty()) std::printf("  timing [us]            %-34s %9s %9s %9s %8s\n", "path", "p50", "p99", "max", "count");
  for (const auto& [node, paths] : timing.items()) {
    for (const auto& [path, t] : paths.items()) {
      if (!t.is_object()) continue;
      std::printf("    %-20s %-34s %9.1f %9.1f %9.1f %8.0f\n", node.c_str(), path.c_str(), t.value("p50_us", 0.0),
                  t.value("p99_us", 0.0), t.value("max_us", 0.0), t.value("count", 0.0));
    }
  }
  std::printf("  summary: %s\n", (out / "summary.json").c_str());
  std::printf("  report:  %s\n", (out / "report.html").c_str());
  if (interrupted) return kExitInterrupted;
  return passed ? kExitPassed : kExitFailed;
}

}  // namespace

int run_scenario(const RunOptions& opts) {
  g_stage = "starting";
  try {
    return run_scenario_impl(opts);
  } catch (const std::exception& e) {
    // A bug of the launcher's, not of the run: said with where it happened, never an abort
    // (the nodes it started are stopped by their supervisors' destructors).
    std::fflush(stdout);
    std::fprintf(stderr, "hil run: internal error while %s: %s\n", g_stage, e.what());
    return kExitFailed;
  }
}

}  // namespace hil::launcher
