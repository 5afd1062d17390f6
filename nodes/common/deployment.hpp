#pragma once
/// @file deployment.hpp
/// Which host runs which node of a scenario, and how DDS finds the other hosts.
///
/// A deployment is the `hosts:` list (and optional `dds:` mapping) of a hosts file given to
/// `hil run --hosts FILE`, or of the scenario itself:
///
///     dds:
///       discovery: multicast          # default; or unicast: every host's address is a peer
///     hosts:
///       - name: bench                 # what `hil run --host` names: [a-z0-9_-], <= 31 chars
///         address: 10.213.0.1         # how the other hosts reach it (IP or DNS name)
///         interface: eth0             # optional: the interface DDS uses (default: Cyclone's choice)
///         nodes: [can-gateway, rw-x, rw-y]
///
/// Every node of the scenario is on exactly one host. Each host runs `hil run SCENARIO --hosts
/// FILE --host NAME`, which starts that host's nodes only; the plant's start barrier waits for
/// every node of the scenario to be active over DDS, wherever it runs. DDS does the rest: the
/// launcher only writes each host's Cyclone configuration (dds_config).

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "nodes/common/scenario.hpp"

namespace hil::config {

enum class Discovery { multicast, unicast };

struct HostSpec {
  std::string name;
  std::string address;    ///< "" allowed with multicast discovery
  std::string interface;  ///< "" = Cyclone chooses
  std::vector<std::string> nodes;
};

struct Deployment {
  std::filesystem::path file;  ///< where it was read (the hosts file or the scenario)
  Discovery discovery = Discovery::multicast;
  std::vector<HostSpec> hosts;

  [[nodiscard]] const HostSpec* host(const std::string& name) const;
  /// The host that runs `node`, or nullptr.
  [[nodiscard]] const HostSpec* host_of(const std::string& node) const;
};

/// Reads the deployment of `file` (a hosts file, or a scenario with a `hosts:` list) against
/// the scenario's nodes. std::nullopt when the file has no `hosts:` key. Throws ConfigError
/// naming the file, line and key for: an unknown key, a bad or repeated host name, a node
/// the scenario does not have, a node on two hosts or on none, unicast discovery without a
/// host's address.
[[nodiscard]] std::optional<Deployment> load_deployment(const std::filesystem::path& file, const Scenario& sc);

/// The Cyclone DDS configuration of `host`: its interface (multicast on it unless unicast
/// discovery), and with unicast discovery every host's address as a peer (duplicates once)
/// and participant indices assigned automatically (the ports peers are probed at).
[[nodiscard]] std::string dds_config(const Deployment& d, const HostSpec& host);

}  // namespace hil::config
