#include "nodes/common/node_runtime.hpp"

#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <csignal>
#include <ctime>
#include <fstream>
#include <map>
#include <thread>

#include "nodes/common/faults.hpp"
#include "nodes/common/heap_watch.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::node {

namespace {

std::atomic<bool> g_stop{false};

void on_signal(int) { g_stop.store(true); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

void setup_logging(const std::string& name, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(name);
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e [%n] %^%l%$ %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();
  if (!level.empty()) spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace

bool stop_requested() noexcept { return g_stop.load(std::memory_order_relaxed); }
const std::atomic<bool>& stop_flag() noexcept { return g_stop; }

int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

HealthReporter::HealthReporter(dds::Participant& participant, std::string name)
    : name_(std::move(name)), writer_(participant) {}

void HealthReporter::publish(msg::NodeState state, int64_t t_ns, std::string_view message) noexcept {
  state_ = state;
  msg::NodeHealth h{};
  msg::set_text(h.node, name_);
  h.t_ns = t_ns;
  h.state = state;
  h.errors = errors_;
  h.warnings = warnings_;
  msg::set_text(h.message, message);
  if (!writer_.write(h)) ++errors_;
}

void MetricsFile::write(const NodeOptions& opts, const char* type) const {
  if (opts.out.empty()) return;
  const auto dir = opts.out / "nodes";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  const auto file = dir / (opts.name + ".json");
  std::ofstream out(file);
  // What the process cost: peak resident memory and CPU time (user + system) so far.
  rusage ru{};
  nlohmann::json resources = nlohmann::json::object();
  if (getrusage(RUSAGE_SELF, &ru) == 0) {
    resources["max_rss_kB"] = ru.ru_maxrss;
    resources["cpu_user_s"] = static_cast<double>(ru.ru_utime.tv_sec) + static_cast<double>(ru.ru_utime.tv_usec) * 1e-6;
    resources["cpu_system_s"] = static_cast<double>(ru.ru_stime.tv_sec) + static_cast<double>(ru.ru_stime.tv_usec) * 1e-6;
  }
  nlohmann::json j{{"node", opts.name}, {"type", type}, {"metrics", metrics_}, {"counters", counters_},
                   {"resources", resources}};
  if (!histograms_.empty()) j["histograms"] = histograms_;
  if (!timing_.empty()) j["timing"] = timing_;
  out << j.dump(2) << "\n";
  if (!out) spdlog::error("cannot write metrics file {}", file.string());
}

namespace {

// The DDS cut-off fault (faults_process.cpp): `hil run` queues dds_cutoff_signal() with the
// cut's duration in ms. The signal is blocked in every thread (the mask is set before Cyclone
// starts its threads, which inherit it) and taken here, where it is safe to call into Cyclone.
void block_cutoff_signal() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, config::dds_cutoff_signal());
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

class CutOffListener {
 public:
  explicit CutOffListener(const dds::Participant& p) : thread_([this, &p] { run(p); }) {}
  ~CutOffListener() {
    done_.store(true);
    thread_.join();
  }
  CutOffListener(const CutOffListener&) = delete;
  CutOffListener& operator=(const CutOffListener&) = delete;

 private:
  void run(const dds::Participant& p) {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, config::dds_cutoff_signal());
    const timespec poll{0, 100'000'000};
    while (!done_.load()) {
      siginfo_t info{};
      if (sigtimedwait(&set, &info, &poll) < 0) continue;
      const int ms = info.si_code == SI_QUEUE ? info.si_value.sival_int : 0;
      if (ms <= 0 || ms > 600'000) {
        spdlog::warn("DDS cut-off signal from pid {} without a valid duration ({} ms): ignored", info.si_pid, ms);
        continue;
      }
      const dds_return_t rc = p.cut_off(std::chrono::milliseconds(ms));
      if (rc < 0) {
        spdlog::error("DDS cut-off for {} ms failed: {}", ms, dds_strretcode(rc));
      } else {
        spdlog::warn("cut off from the DDS domain for {} ms (fault injected by pid {})", ms, info.si_pid);
      }
    }
  }
  std::atomic<bool> done_{false};
  std::thread thread_;
};

}  // namespace

int run_node(int argc, char** argv, config::NodeType type,
             const std::function<int(NodeContext&)>& body) {
  NodeContext ctx;
  const std::string type_name = config::to_string(type);
  CLI::App app{std::string("hil ") + type_name + " node (normally started by `hil run`)",
               config::executable_name(type)};
  app.add_option("--scenario", ctx.opts.scenario, "Scenario file (YAML)")->required();
  app.add_option("--name", ctx.opts.name, "Node instance name, as in the scenario's nodes list")
      ->required();
  app.add_option("--domain", ctx.opts.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--out", ctx.opts.out, "Run directory: metrics go to OUT/nodes/NAME.json");
  app.add_option("--can", ctx.opts.can, "CAN channel: auto | socketcan:IFACE | sim:NAME (the nominal bus)")
      ->capture_default_str();
  app.add_option("--can-redundant", ctx.opts.can_redundant,
                 "The redundant CAN bus (heartbeats only), for scenarios with can.redundant");
  app.add_option("--log-level", ctx.opts.log_level,
                 "trace|debug|info|warn|error|critical|off (default: SPDLOG_LEVEL or info)");
  app.add_option("--wait-for", ctx.opts.wait_for,
                 "Clock master: also wait for this participant's NodeHealth active before tick 0 (repeatable; "
                 "hil run's recorder)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  setup_logging(ctx.opts.name, ctx.opts.log_level);
  install_stop_handlers();
  block_cutoff_signal();

  try {
    ctx.scenario = config::load_scenario(ctx.opts.scenario);
    ctx.entry = ctx.scenario.node(ctx.opts.name);
    if (ctx.entry == nullptr) {
      throw config::ConfigError(ctx.opts.scenario.string() + ": no node named '" + ctx.opts.name +
                                "' in the scenario's nodes");
    }
    if (ctx.entry->type != type) {
      throw config::ConfigError(ctx.opts.scenario.string() + ": node '" + ctx.opts.name +
                                "' has type '" + config::to_string(ctx.entry->type) +
                                "', not '" + type_name + "'");
    }
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }

  int rc = 1;
  try {
    // Real time with a SCHED_FIFO loop: Cyclone's own threads (receive, delivery queues, timed
    // events) run SCHED_FIFO too, a few levels below the loop (time.rt_priority - 5, at least
    // 1), in every node; refused -> one warning and Cyclone's default scheduling.
    dds::ParticipantOptions dds_options;
    dds_options.name = ctx.opts.name;  // discovery names the node (hil monitor topics)
    const auto& tc = ctx.scenario.time;
    if (tc.mode == config::TimeMode::realtime && tc.rt_priority > 0) {
      dds_options.threads_fifo_priority = std::max(1, tc.rt_priority - 5);
    }
    ctx.participant = std::make_unique<dds::Participant>(ctx.opts.domain, dds_options);
    if (dds_options.threads_fifo_priority > 0) {
      if (ctx.participant->threads_fifo_priority() > 0) {
        spdlog::info("real time: Cyclone DDS threads (recv, dq.user, dq.builtins, tev) SCHED_FIFO {}",
                     ctx.participant->threads_fifo_priority());
      } else {
        spdlog::warn("real time: Cyclone DDS threads: {}: going on with Cyclone's default scheduling",
                     ctx.participant->threads_refused());
      }
    }
    ctx.metrics.counter("dds_threads_fifo", ctx.participant->threads_fifo_priority() > 0 ? 1 : 0);
    ctx.metrics.counter("dds_threads_priority", ctx.participant->threads_fifo_priority());
    ctx.health = std::make_unique<HealthReporter>(*ctx.participant, ctx.opts.name);
    ctx.health->publish(msg::NodeState::inactive, 0, "configured");
    const CutOffListener cut_off(*ctx.participant);  // joined before the participant goes
    rc = body(ctx);
  } catch (const config::ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    if (ctx.health) ctx.health->publish(msg::NodeState::error, 0, e.what());
    rc = 1;
  }
  // The loop's heap use after warm-up (heap_watch.hpp): 0 is the requirement.
  ctx.metrics.counter("loop_heap_allocations", static_cast<double>(heap::allocations()));
  ctx.metrics.counter("loop_heap_allocations_dds", static_cast<double>(heap::dds_allocations()));
  ctx.metrics.counter("loop_heap_watched_threads", static_cast<double>(heap::watched_threads()));
  if (heap::allocations() > 0) {
    spdlog::warn("{} heap allocations in the node's loop after warm-up", heap::allocations());
    heap::print_first_allocation_stack();
  }
  if (ctx.health) {
    ctx.metrics.counter("errors", ctx.health->errors());
    ctx.health->publish(rc == 0 ? msg::NodeState::finalized : msg::NodeState::error, 0,
                        rc == 0 ? "finished" : "failed");
  }
  ctx.metrics.write(ctx.opts, type_name.c_str());
  spdlog::info("exiting with code {}", rc);
  return rc;
}

std::vector<std::string> wait_for_active(dds::Participant& participant,
                                         const std::vector<std::string>& names,
                                         std::chrono::milliseconds timeout) {
  dds::Reader<msg::NodeHealth> reader(participant);
  dds::WaitSet ws(participant);
  ws.attach(reader);
  std::map<std::string, bool> active;
  for (const auto& n : names) active[n] = false;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  auto missing = [&] {
    std::vector<std::string> out;
    for (const auto& [n, a] : active) {
      if (!a) out.push_back(n);
    }
    return out;
  };
  while (!stop_requested()) {
    msg::NodeHealth h{};
    while (reader.take(h)) {
      const std::string n(msg::get_text(h.node));
      auto it = active.find(n);
      if (it != active.end() && h.state != msg::NodeState::unconfigured &&
          h.state != msg::NodeState::inactive) {
        it->second = true;
      }
    }
    if (missing().empty()) return {};
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) break;
    (void)ws.wait(std::min<std::chrono::nanoseconds>(deadline - now, std::chrono::milliseconds(100)));
  }
  return missing();
}

}  // namespace hil::node
