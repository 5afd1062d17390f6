// hil-canbus --bus NAME [--bitrate BPS] [--wire-timing] [--load-over-s S] [--metrics FILE]
//            [--log-level LEVEL]
// hil-canbus --monitor socketcan:IFACE [--bitrate BPS] [--load-over-s S] [--metrics FILE]
// Serves the userspace CAN bus NAME until SIGTERM/SIGINT, then writes its counters and the
// modelled wire's load to FILE. SIGUSR1 takes the bus's medium down (every frame is lost, as on
// a SocketCAN interface set down: the fault can_bus_loss), SIGUSR2 brings it back. With --monitor it serves nothing: it listens to a SocketCAN
// interface (every frame, as candump does) and writes the same figures for that bus, so both
// backends report can_bus_load_pct the same way.
// Exit codes: 0 after a clean stop, 1 if the metrics file cannot be written, 2 for set-up
// errors (bus already running, invalid name), CLI11's codes for bad arguments.

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <exception>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "bus/can/bus_load.hpp"
#include "bus/can/channel.hpp"
#include "bus/can/sim_bus.hpp"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

extern "C" void on_stop_signal(int /*signo*/) { g_stop.store(true); }

// The medium's state as the signals ask for it (-1: no request since the last look).
std::atomic<int> g_medium_request{-1};
static_assert(std::atomic<int>::is_always_lock_free, "the medium request is set from a signal handler");
extern "C" void on_medium_signal(int signo) { g_medium_request.store(signo == SIGUSR1 ? 1 : 0); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: epoll_wait returns EINTR and the loop sees the flag at once
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
  struct sigaction sm {};
  sm.sa_handler = on_medium_signal;
  sigemptyset(&sm.sa_mask);
  sigaction(SIGUSR1, &sm, nullptr);
  sigaction(SIGUSR2, &sm, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Userspace CAN bus server (vcan semantics) for kernels without SocketCAN"};
  std::string bus;
  std::string metrics_path;
  std::string log_level;
  hil::can::SimBusOptions options;
  double load_over_s = 0.0;
  std::string monitor;
  auto* bus_opt = app.add_option("--bus", bus, "bus name; clients open the channel sim:NAME");
  auto* mon_opt = app.add_option("--monitor", monitor,
                                 "listen to this SocketCAN bus (socketcan:IFACE) instead of serving one");
  bus_opt->excludes(mon_opt);
  mon_opt->excludes(bus_opt);
  app.add_option("--bitrate", options.bitrate_bps, "bit rate of the modelled wire [bit/s]")
      ->check(CLI::Range(1000u, 1'000'000u))
      ->capture_default_str();
  app.add_flag("--wire-timing", options.wire_timing,
               "hold each frame for its wire time, arbitrate by identifier (adds latency; off: "
               "forward at once and only account the wire time)");
  std::string prefix = "can_bus_";
  app.add_option("--metric-prefix", prefix,
                 "prefix of the metric names (e.g. can_bus_redundant_ for the redundant bus)")
      ->capture_default_str();
  app.add_option("--load-over-s", load_over_s,
                 "report can_bus_load_pct over this much bus time [s] (e.g. a lockstep run's "
                 "simulated duration) instead of the span from the first to the last frame")
      ->check(CLI::PositiveNumber);
  app.add_option("--client-sndbuf", options.client_sndbuf_bytes,
                 "send buffer of each client's socket [bytes]: how far a client may fall behind "
                 "before the bus drops its frames (about 800 bytes a frame; 0: the system "
                 "default, some 270 frames)")
      ->check(CLI::Range(0, 1 << 30))
      ->capture_default_str();
  app.add_option("--metrics", metrics_path, "write counters as JSON to FILE on exit");
  app.add_option("--log-level", log_level, "trace|debug|info|warn|error|critical|off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  CLI11_PARSE(app, argc, argv);

  spdlog::set_default_logger(spdlog::stderr_color_mt("canbus"));
  spdlog::cfg::load_env_levels();
  if (!log_level.empty()) spdlog::set_level(spdlog::level::from_str(log_level));

  install_stop_handlers();
  if (bus.empty() && monitor.empty()) {
    spdlog::error("give --bus NAME (serve a userspace bus) or --monitor socketcan:IFACE");
    return 2;
  }
  auto write_doc = [&](const nlohmann::ordered_json& doc) {
    if (metrics_path.empty()) return 0;
    std::ofstream out(metrics_path, std::ios::trunc);
    out << doc.dump() << '\n';
    out.close();
    if (!out) {
      spdlog::error("cannot write metrics file '{}'", metrics_path);
      return 1;
    }
    return 0;
  };
  auto by_id_json = [](const std::array<std::uint64_t, 2048>& ids) {
    nlohmann::ordered_json by_id = nlohmann::ordered_json::object();
    for (std::size_t id = 0; id < ids.size(); ++id) {
      if (ids[id] == 0) continue;
      char key[8];
      std::snprintf(key, sizeof key, "0x%03zX", id);
      by_id[key] = ids[id];
    }
    return by_id;
  };
  if (!monitor.empty()) {
    std::unique_ptr<hil::can::Channel> ch;
    try {
      if (monitor.rfind("socketcan:", 0) != 0) throw std::invalid_argument("--monitor takes socketcan:IFACE");
      ch = hil::can::open_channel(monitor);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return 2;
    }
    hil::can::BusLoadMeter meter(options.bitrate_bps);
    std::array<std::uint64_t, 2048> ids{};
    std::uint64_t errors = 0;
    spdlog::info("monitoring CAN bus {} ({} bit/s)", ch->name(), options.bitrate_bps);
    hil::can::RxFrame rx{};
    while (!g_stop.load()) {
      const auto st = ch->receive(rx, 100);
      if (st == hil::can::Status::ok) {
        // The kernel stamps the frame when it is received: it started its bit time earlier.
        const std::int64_t dt = hil::can::bits_time_ns(hil::can::frame_bits(rx.frame), options.bitrate_bps);
        (void)meter.add(rx.frame, rx.t_ns - dt);
        if ((rx.frame.can_id & CAN_EFF_FLAG) == 0) ++ids[rx.frame.can_id & CAN_SFF_MASK];
      } else if (st == hil::can::Status::closed) {
        spdlog::error("CAN channel {} closed", ch->name());
        break;
      } else if (st != hil::can::Status::timeout) {
        ++errors;
      }
    }
    const double load = load_over_s > 0.0 ? meter.load_over(static_cast<std::int64_t>(load_over_s * 1e9))
                                          : meter.average_load();
    const auto cs = ch->stats();
    spdlog::info("CAN bus {} monitored: {} frames, load {:.2f} % (peak {:.1f} %)", ch->name(), meter.frames(),
                 100.0 * load, 100.0 * meter.peak_window_load());
    return write_doc({{"node", "canbus"},
                      {"metrics",
                       {{prefix + "frames", meter.frames()},
                        {prefix + "load_pct", 100.0 * load},
                        {prefix + "load_peak_pct", 100.0 * meter.peak_window_load()},
                        {prefix + "bits", meter.bits()},
                        {prefix + "busy_s", static_cast<double>(meter.busy_ns()) * 1e-9}}},
                      {"counters", {{"frames", meter.frames()}, {"rx_errors", errors}, {"rx_dropped", cs.rx_dropped}}},
                      {"frames_by_id", by_id_json(ids)},
                      {"wire",
                       {{"bitrate_bps", options.bitrate_bps},
                        {"monitored", monitor},
                        {"load_over_s", load_over_s > 0.0 ? nlohmann::ordered_json(load_over_s)
                                                          : nlohmann::ordered_json(nullptr)},
                        {"span_s", static_cast<double>(meter.span_ns()) * 1e-9}}}});
  }
  std::unique_ptr<hil::can::SimBusServer> server;
  try {
    server = std::make_unique<hil::can::SimBusServer>(bus, options);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  spdlog::info("userspace CAN bus '{}' ready ({} bit/s, {})", bus, options.bitrate_bps,
               options.wire_timing ? "wire timing" : "wire time accounted only");
  while (!g_stop.load()) {
    server->run_once(20);
    if (const int down = g_medium_request.exchange(-1); down >= 0 && (down == 1) != server->medium_down()) {
      server->set_medium_down(down == 1);
      if (down == 1) {
        spdlog::warn("userspace CAN bus '{}': medium down (SIGUSR1): every frame is lost until SIGUSR2", bus);
      } else {
        spdlog::info("userspace CAN bus '{}': medium up again (SIGUSR2); {} frames were lost", bus,
                     server->stats().lost_medium_down);
      }
    }
  }

  const hil::can::SimBusServer::Stats s = server->stats();
  const double load =
      load_over_s > 0.0 ? static_cast<double>(s.busy_ns) / (load_over_s * 1e9) : s.average_load;
  spdlog::info(
      "userspace CAN bus '{}' stopped: {} frames, {} rejected, {} dropped, {} clients, load "
      "{:.1f} % (peak {:.1f} %)",
      bus, s.frames, s.rejected, s.dropped, s.clients_connected, 100.0 * load, 100.0 * s.peak_load);
  {
    const auto by_id = by_id_json(server->frames_by_id());
    const nlohmann::ordered_json doc = {
        {"node", "canbus"},
        {"metrics",
         {{prefix + "frames", s.frames},
          {prefix + "load_pct", 100.0 * load},
          {prefix + "load_peak_pct", 100.0 * s.peak_load},
          {prefix + "bits", s.bits},
          {prefix + "busy_s", static_cast<double>(s.busy_ns) * 1e-9},
          {prefix + "max_wait_us", static_cast<double>(s.max_wait_ns) * 1e-3}}},
        {"counters",
         {{"frames", s.frames},
          {"rejected", s.rejected},
          {"dropped", s.dropped},
          {"lost_medium_down", s.lost_medium_down},
          {"clients_connected", s.clients_connected}}},
        {"frames_by_id", by_id},
        {"wire",
         {{"bitrate_bps", options.bitrate_bps},
          {"wire_timing", options.wire_timing},
          {"load_over_s", load_over_s > 0.0 ? nlohmann::ordered_json(load_over_s)
                                            : nlohmann::ordered_json(nullptr)},
          {"span_s", static_cast<double>(s.span_ns) * 1e-9}}}};
    return write_doc(doc);
  }
}
