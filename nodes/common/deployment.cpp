#include "nodes/common/deployment.hpp"

#include <algorithm>
#include <map>
#include <set>

#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

const HostSpec* Deployment::host(const std::string& name) const {
  for (const auto& h : hosts) {
    if (h.name == name) return &h;
  }
  return nullptr;
}

const HostSpec* Deployment::host_of(const std::string& node) const {
  for (const auto& h : hosts) {
    if (std::find(h.nodes.begin(), h.nodes.end(), node) != h.nodes.end()) return &h;
  }
  return nullptr;
}

namespace {

bool valid_name(const std::string& s) {
  return !s.empty() && s.size() <= 31 && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
}

// XML attribute text: the characters that would end or break it.
bool xml_safe(const std::string& s) { return s.find_first_of("<>&\"'") == std::string::npos; }

}  // namespace

std::optional<Deployment> load_deployment(const std::filesystem::path& file, const Scenario& sc) {
  const YamlReader root = YamlReader::load_file(file);
  const auto hosts = root.find("hosts");
  if (!hosts) return std::nullopt;
  Deployment d;
  d.file = file;
  if (file != sc.file) root.check_keys({"hosts", "dds"});  // a hosts file holds nothing else
  if (const auto dds = root.find("dds")) {
    dds->check_keys({"discovery"});
    const std::string disc = dds->get_string("discovery", "multicast");
    if (disc == "multicast") d.discovery = Discovery::multicast;
    else if (disc == "unicast") d.discovery = Discovery::unicast;
    else throw dds->at("discovery").error("expected multicast or unicast, got '" + disc + "'");
  }
  std::set<std::string> scenario_nodes;
  for (const auto& n : sc.nodes) scenario_nodes.insert(n.name);
  std::map<std::string, std::string> placed;  // node -> host
  for (const auto& h : hosts->elements()) {
    h.check_keys({"name", "address", "interface", "nodes"});
    HostSpec spec;
    spec.name = h.get_string("name");
    if (!valid_name(spec.name)) throw h.at("name").error("host name: [a-z0-9_-], 1 to 31 characters");
    if (d.host(spec.name) != nullptr) throw h.at("name").error("host '" + spec.name + "' is listed twice");
    spec.address = h.get_string("address", "");
    spec.interface = h.get_string("interface", "");
    if (!xml_safe(spec.address)) throw h.at("address").error("not an address: '" + spec.address + "'");
    if (!xml_safe(spec.interface)) throw h.at("interface").error("not an interface name: '" + spec.interface + "'");
    if (d.discovery == Discovery::unicast && spec.address.empty()) {
      throw h.error("host '" + spec.name + "': unicast discovery needs its address");
    }
    for (const auto& n : h.at("nodes").elements()) {
      const std::string node = n.as_string();
      if (!scenario_nodes.count(node)) {
        throw n.error("scenario '" + sc.name + "' has no node '" + node + "'");
      }
      if (const auto it = placed.find(node); it != placed.end()) {
        throw n.error("node '" + node + "' is on host '" + it->second + "' already");
      }
      placed[node] = spec.name;
      spec.nodes.push_back(node);
    }
    d.hosts.push_back(std::move(spec));
  }
  std::string unplaced;
  for (const auto& n : sc.nodes) {
    if (!placed.count(n.name)) unplaced += (unplaced.empty() ? "" : ", ") + n.name;
  }
  if (!unplaced.empty()) throw hosts->error("no host runs node(s) " + unplaced + " of scenario '" + sc.name + "'");
  return d;
}

std::string dds_config(const Deployment& d, const HostSpec& host) {
  const bool multicast = d.discovery == Discovery::multicast;
  std::string x = "<CycloneDDS><Domain Id=\"any\"><General>";
  if (!host.interface.empty()) {
    x += "<Interfaces><NetworkInterface name=\"" + host.interface + "\" multicast=\"" +
         (multicast ? "true" : "false") + "\"/></Interfaces>";
  }
  x += multicast ? "<AllowMulticast>spdp</AllowMulticast>" : "<AllowMulticast>false</AllowMulticast>";
  x += "</General><Discovery>";
  if (multicast) {
    x += "<ParticipantIndex>none</ParticipantIndex>";
  } else {
    // Peers are probed at the unicast discovery ports of participant indices 0..Max: every
    // participant of a host (its nodes, the launcher, the recorder, tools) takes one.
    x += "<ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers>";
    std::set<std::string> seen;
    for (const auto& h : d.hosts) {
      if (seen.insert(h.address).second) x += "<Peer address=\"" + h.address + "\"/>";
    }
    x += "</Peers>";
  }
  x += "</Discovery></Domain></CycloneDDS>";
  return x;
}

}  // namespace hil::config
