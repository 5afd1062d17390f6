#include "nodes/hil/fault_tool.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "bus/dds/topics.hpp"
#include "nodes/common/faults.hpp"
#include "nodes/common/scenario.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::launcher {

int run_fault_inject(const FaultInjectOptions& o) {
  const std::string name = o.name.empty() ? "live-" + std::to_string(getpid()) : o.name;
  // KEY=VALUE pairs into a YAML flow mapping.
  std::string params;
  for (const auto& kv : o.params) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "hil fault inject: --param '%s': expected KEY=VALUE\n", kv.c_str());
      return 2;
    }
    params += (params.empty() ? "{" : ", ") + kv.substr(0, eq) + ": " + kv.substr(eq + 1);
  }
  if (!params.empty()) params += "}";
  if (name.size() > 31 || params.size() > 95) {
    std::fprintf(stderr, "hil fault inject: --name at most 31 characters, parameters at most 95\n");
    return 2;
  }
  if (!o.scenario.empty()) {
    try {
      const auto sc = config::load_scenario(o.scenario);
      (void)config::parse_fault_command(sc, name, o.target, o.kind, params, 0.0, o.for_s);
    } catch (const config::ConfigError& e) {
      std::fprintf(stderr, "hil fault inject: %s\n", e.what());
      return 2;
    }
  }
  try {
    dds::Participant p(o.domain, dds::ParticipantOptions{.name = "hil fault inject"});
    dds::Reader<msg::FaultEvent> events(p);
    dds::Writer<msg::FaultCommand> commands(p);
    if (!commands.wait_matched(1, std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000)))) {
      std::fprintf(stderr, "hil fault inject: nothing on DDS domain %u takes fault commands (no bench "
                           "running there?)\n", o.domain);
      return 1;
    }
    // Each owner of fault kinds reads commands (the gateway, the sensors node, `hil run`) and
    // discovery matches them one at a time; a command written before one of them is matched
    // never reaches it (the topic is volatile). Write once no new reader has come for 300 ms
    // (secured: 1.5 s, each match waits for a handshake), at most 3 s (secured: 10 s).
    const auto gap = std::chrono::milliseconds(o.secure ? 1500 : 300);
    const auto settle_limit = std::chrono::steady_clock::now() + std::chrono::seconds(o.secure ? 10 : 3);
    for (auto quiet = std::chrono::steady_clock::now() + gap; std::chrono::steady_clock::now() < std::min(quiet, settle_limit);) {
      const uint32_t seen = commands.matched();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      if (commands.matched() != seen) quiet = std::chrono::steady_clock::now() + gap;
    }
    msg::FaultCommand c{};
    msg::set_text(c.name, name);
    msg::set_text(c.target, o.target);
    msg::set_text(c.kind, o.kind);
    msg::set_text(c.params, params);
    c.for_s = o.for_s;
    msg::set_text(c.sender, "hil fault inject");
    if (!commands.write(c)) {
      std::fprintf(stderr, "hil fault inject: could not publish the command on domain %u\n", o.domain);
      return 1;
    }
    dds::WaitSet ws(p);
    ws.attach(events);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int64_t>(o.timeout_s * 1000));
    while (std::chrono::steady_clock::now() < deadline) {
      msg::FaultEvent e{};
      while (events.take(e)) {
        if (name != e.fault.data()) continue;
        if (e.what == msg::FaultEventKind::injected) {
          std::printf("fault %s injected by %s at t = %.3f s (tick %llu): %s %s, %s\n", name.c_str(), e.node.data(),
                      static_cast<double>(e.t_ns) * 1e-9, static_cast<unsigned long long>(e.tick), e.kind.data(),
                      e.target.data(), e.message.data());
          return 0;
        }
        if (e.what == msg::FaultEventKind::rejected) {
          std::fprintf(stderr, "hil fault inject: %s rejected by %s: %s\n", name.c_str(), e.node.data(), e.message.data());
          return 1;
        }
      }
      (void)ws.wait(std::chrono::milliseconds(50));
    }
    std::fprintf(stderr, "hil fault inject: no answer to %s within %.1f s (is the run still going?)\n", name.c_str(),
                 o.timeout_s);
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hil fault inject: %s\n", e.what());
    return 1;
  }
}

}  // namespace hil::launcher
