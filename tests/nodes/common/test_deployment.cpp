// Deployments (nodes/common/deployment.hpp): which host runs which node, read from a hosts
// file or the scenario, with errors that name the file, line and key; and each host's Cyclone
// configuration.
#include <gtest/gtest.h>

#include <string>

#include "nodes/common/deployment.hpp"
#include "tests/support/temp_dir.hpp"

using hil::config::ConfigError;
using hil::config::Discovery;
using hil::config::load_deployment;
using hil::test::TempDir;

namespace {

const std::string kScenario = std::string(HIL_SOURCE_DIR) + "/config/scenarios/two_wheel_damping.yaml";

// The error text of loading `hosts` against the two-wheel scenario ("" if it loads).
std::string error_of(const TempDir& dir, const std::string& hosts) {
  const auto sc = hil::config::load_scenario(kScenario);
  try {
    (void)load_deployment(dir.write("hosts.yaml", hosts), sc);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const char* kHead = "hosts:\n  - {name: bench, address: 10.0.0.1, nodes: [adcs, can-gateway, rw-x, rw-y]}\n";

}  // namespace

TEST(Deployment, PlacesEveryNodeOnItsHost) {
  TempDir dir;
  const auto sc = hil::config::load_scenario(kScenario);
  const auto d = load_deployment(dir.write("hosts.yaml", std::string("dds: {discovery: unicast}\n") + kHead +
                                                             "  - {name: plant, address: 10.0.0.2, interface: eth0, "
                                                             "nodes: [dynamics, sensors]}\n"),
                                 sc);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->discovery, Discovery::unicast);
  ASSERT_EQ(d->hosts.size(), 2u);
  EXPECT_EQ(d->host_of("rw-y")->name, "bench");
  EXPECT_EQ(d->host_of("dynamics")->name, "plant");
  EXPECT_EQ(d->host_of("nobody"), nullptr);
  EXPECT_EQ(d->host("plant")->interface, "eth0");
  // A scenario without hosts: has no deployment.
  EXPECT_FALSE(load_deployment(kScenario, sc).has_value());
}

TEST(Deployment, RefusesWhatDoesNotAddUpNamingWhere) {
  TempDir dir;
  const std::string rest = "  - {name: plant, address: 10.0.0.2, nodes: [dynamics, sensors]}\n";
  EXPECT_NE(error_of(dir, std::string(kHead) + "  - {name: plant, nodes: [dynamics]}\n")
                .find("no host runs node(s) sensors of scenario 'two_wheel_damping'"),
            std::string::npos);
  const std::string twice = error_of(dir, std::string(kHead) + "  - {name: plant, nodes: [dynamics, sensors, adcs]}\n");
  EXPECT_NE(twice.find("hosts.yaml:3"), std::string::npos) << twice;
  EXPECT_NE(twice.find("node 'adcs' is on host 'bench' already"), std::string::npos) << twice;
  EXPECT_NE(error_of(dir, std::string(kHead) + "  - {name: plant, nodes: [dynamics, sensors, valves]}\n")
                .find("scenario 'two_wheel_damping' has no node 'valves'"),
            std::string::npos);
  EXPECT_NE(error_of(dir, std::string(kHead) + "  - {name: bench, nodes: [dynamics, sensors]}\n")
                .find("host 'bench' is listed twice"),
            std::string::npos);
  EXPECT_NE(error_of(dir, std::string(kHead) + "  - {name: Plant!, nodes: [dynamics, sensors]}\n").find("host name"),
            std::string::npos);
  EXPECT_NE(error_of(dir, std::string("dds: {discovery: broadcast}\n") + kHead + rest)
                .find("expected multicast or unicast, got 'broadcast'"),
            std::string::npos);
  EXPECT_NE(error_of(dir, std::string("dds: {discovery: unicast}\n") + kHead + "  - {name: plant, nodes: [dynamics, sensors]}\n")
                .find("host 'plant': unicast discovery needs its address"),
            std::string::npos);
  EXPECT_NE(error_of(dir, std::string(kHead) + rest + "nodes: []\n").find("nodes"), std::string::npos)
      << "a hosts file holds hosts and dds only";
  EXPECT_NE(error_of(dir, std::string(kHead) + "  - {name: plant, adress: x, nodes: [dynamics, sensors]}\n").find("adress"),
            std::string::npos);
  EXPECT_EQ(error_of(dir, std::string(kHead) + rest), "");
}

TEST(Deployment, EachHostsCycloneConfiguration) {
  TempDir dir;
  const auto sc = hil::config::load_scenario(kScenario);
  const auto uni = load_deployment(dir.write("u.yaml", std::string("dds: {discovery: unicast}\n") + kHead +
                                                           "  - {name: plant, address: 10.0.0.2, interface: eth0, "
                                                           "nodes: [dynamics]}\n  - {name: s, address: 10.0.0.2, "
                                                           "nodes: [sensors]}\n"),
                                   sc);
  const std::string u = hil::config::dds_config(*uni, *uni->host("plant"));
  EXPECT_NE(u.find("<NetworkInterface name=\"eth0\" multicast=\"false\"/>"), std::string::npos) << u;
  EXPECT_NE(u.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << u;
  EXPECT_NE(u.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos) << u;
  EXPECT_NE(u.find("<Peers><Peer address=\"10.0.0.1\"/><Peer address=\"10.0.0.2\"/></Peers>"), std::string::npos)
      << "each address once: " << u;
  const auto multi = load_deployment(dir.write("m.yaml", std::string(kHead) +
                                                             "  - {name: plant, nodes: [dynamics, sensors]}\n"),
                                     sc);
  const std::string m = hil::config::dds_config(*multi, *multi->host("plant"));
  EXPECT_EQ(m.find("<Interfaces>"), std::string::npos) << "no interface named: Cyclone's choice: " << m;
  EXPECT_EQ(m.find("<Peers>"), std::string::npos) << m;
  EXPECT_NE(m.find("<AllowMulticast>spdp</AllowMulticast>"), std::string::npos) << m;
}

TEST(Deployment, TheComposeStacksHostsFilePlacesTheScenario) {
  const auto sc = hil::config::load_scenario(kScenario);
  const auto d = load_deployment(std::string(HIL_SOURCE_DIR) + "/docker/hosts.yaml", sc);
  ASSERT_TRUE(d.has_value());
  for (const auto& n : sc.nodes) EXPECT_EQ(d->host_of(n.name)->name, n.name) << "one host per node";
}

TEST(Deployment, AScenarioMayNameItsHostsItself) {
  TempDir dir;
  std::string text = hil::test::read_text(kScenario);
  const auto at = text.find("spacecraft: ../spacecraft/");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, std::string("spacecraft: ../spacecraft/").size(),
               "spacecraft: " + std::string(HIL_SOURCE_DIR) + "/config/spacecraft/");
  text += "dds: {discovery: multicast}\nhosts:\n  - {name: bench, nodes: [adcs, can-gateway, rw-x, rw-y]}\n"
          "  - {name: plant, nodes: [dynamics, sensors]}\n";
  const auto file = dir.write("split.yaml", text);
  const auto sc = hil::config::load_scenario(file);  // the nodes accept the keys and ignore them
  const auto d = load_deployment(file, sc);
  ASSERT_TRUE(d.has_value());
  EXPECT_EQ(d->host_of("sensors")->name, "plant");
  EXPECT_EQ(d->file, file);
}
