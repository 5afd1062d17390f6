#include "bus/can/channel.hpp"

#include <net/if.h>
#include <spdlog/spdlog.h>
#include <sys/socket.h>

#include <stdexcept>

#include "bus/can/sim_bus.hpp"
#include "bus/can/socketcan_channel.hpp"
#include "bus/can/unique_fd.hpp"

namespace hil::can {
namespace {

constexpr std::string_view kSocketCanPrefix = "socketcan:";
constexpr std::string_view kSimPrefix = "sim:";

enum class Kind { socketcan, sim };

struct Spec {
  Kind kind;
  std::string_view name;
};

[[noreturn]] void bad_spec(std::string_view spec, std::string_view why) {
  throw std::invalid_argument("invalid CAN channel spec '" + std::string(spec) +
                              "': " + std::string(why) +
                              "; expected 'auto', 'socketcan:IFACE' or 'sim:NAME'");
}

bool iface_name_valid(std::string_view iface) noexcept {
  if (iface.empty() || iface.size() >= IFNAMSIZ || iface == "." || iface == "..") return false;
  for (const char c : iface) {
    if (c == '/' || c == ':' || c <= ' ' || c > '~') return false;
  }
  return true;
}

Spec parse_spec(std::string_view spec) {
  if (spec.starts_with(kSocketCanPrefix)) {
    const std::string_view iface = spec.substr(kSocketCanPrefix.size());
    if (iface.empty()) bad_spec(spec, "empty interface name");
    if (!iface_name_valid(iface)) {
      bad_spec(spec, "interface name must be 1..15 characters without '/', ':' or spaces");
    }
    return {Kind::socketcan, iface};
  }
  if (spec.starts_with(kSimPrefix)) {
    const std::string_view bus = spec.substr(kSimPrefix.size());
    if (bus.empty()) bad_spec(spec, "empty bus name");
    if (!sim_bus_name_valid(bus))
      bad_spec(spec, "bus name must be 1..64 characters of [A-Za-z0-9._-]");
    return {Kind::sim, bus};
  }
  bad_spec(spec, "unknown form");
}

}  // namespace

Channel::~Channel() = default;

bool kernel_has_socketcan() noexcept {
  const UniqueFd fd(::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW));
  return fd.valid();
}

std::string resolve_spec(std::string_view spec) {
  if (spec == "auto") {
    if (!kernel_has_socketcan()) {
      spdlog::info(
          "CAN channel 'auto' -> sim:hil0 (kernel has no AF_CAN; using the userspace bus)");
      return "sim:hil0";
    }
    if (::if_nametoindex("vcan0") == 0) {
      spdlog::info("CAN channel 'auto' -> sim:hil0 (kernel has SocketCAN but no vcan0 interface)");
      return "sim:hil0";
    }
    spdlog::info("CAN channel 'auto' -> socketcan:vcan0 (kernel has SocketCAN and vcan0 exists)");
    return "socketcan:vcan0";
  }
  (void)parse_spec(spec);
  return std::string(spec);
}

std::unique_ptr<Channel> open_channel(std::string_view spec) {
  const std::string resolved = resolve_spec(spec);
  const Spec s = parse_spec(resolved);
  if (s.kind == Kind::socketcan) return std::make_unique<SocketCanChannel>(std::string(s.name));
  return std::make_unique<SimChannel>(std::string(s.name));
}

}  // namespace hil::can
