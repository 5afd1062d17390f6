// The process family: faults of the testbed's own node processes, injected by the launcher
// (`hil run`), which started every node and supervises it (nodes/hil/supervisor.hpp).
//
// | kind | target | params | what the launcher does |
// |---|---|---|---|
// | `process_kill` | node name | — | SIGKILL; what follows is the node's `restart:` policy |
// | `process_hang` | node name | `duration_s` (0, 60] of wall time | SIGSTOP, then SIGCONT `duration_s` later |
// | `dds_cutoff` | node name | `duration_s` (0, 60] of wall time | dds_cutoff_signal() queued with the duration in ms: the node's runtime cuts its DDS domain off the network (Cyclone's deaf-mute) for that long |
//
// dds_cutoff is the catalogue's DDS line: the node keeps running, but nothing it writes leaves
// the process and nothing from the others reaches it, until Cyclone lifts the cut by itself. The
// node's readers and writers stay; what the others see is a silent node (deadlines missed,
// liveliness lost, then both back), which the flight software watches (nodes/common/stream_watch.hpp).
//
// Both are injected at the first SimClock sample the launcher sees at or after at_s (the
// launcher watches sim time from outside the tick loop, so the exact tick may vary by a few
// between runs). Neither takes until_s: a kill is instantaneous (the restart policy says what
// follows), and a hang lasts wall time, because a stopped node stops sim time in lockstep
// (everyone waits for it), so a sim-time end would never come.
//
// `dynamics` may be hung but not killed: it is the clock master, and a restarted one would
// start sim time again at 0 under nodes that are at tick k.
//
// spec.device, what the fault's detections are paired on: the CAN gateway's device name for a
// driver node (its detections, heartbeat_lost, telemetry_lost, device_rebooted, name the
// device, not the process), the node name for any other node. The launcher's own detections
// (process_died, process_restarted) name the node, which the pairing also accepts for process
// faults. spec.node_id is the driver's CAN node id (0 for other nodes); spec.num["duration_s"]
// the hang's wall time.
#include <cstdio>
#include <string>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

const std::vector<FaultKindInfo>& process_fault_kinds() {
  using O = FaultOwner;
  static const std::vector<FaultKindInfo> kinds{
      {"process_kill", O::launcher, "node process: SIGKILL (then its restart policy)"},
      {"process_hang", O::launcher, "node process: SIGSTOP for params.duration_s of wall time, then SIGCONT"},
      {"dds_cutoff", O::launcher, "node process: cut off from the DDS domain for params.duration_s of wall time"}};
  return kinds;
}

void resolve_process_fault(FaultSpec& spec, const FaultEntry& e) {
  const Scenario& s = e.scenario;
  const YamlReader target = e.entry.at("target");
  const NodeEntry* node = s.node(spec.target);
  if (node == nullptr) {
    std::string names;
    for (const auto& n : s.nodes) names += (names.empty() ? "" : ", ") + n.name;
    throw target.error("no node '" + spec.target + "' (nodes: " + names + ")");
  }
  if (spec.until_s) {
    throw e.entry.at("until_s").error(
        spec.kind == "process_kill"
            ? std::string("process_kill is instantaneous: no until_s (--for); the node's restart policy says what follows")
            : spec.kind + " lasts params.duration_s of wall time: no until_s (--for); a silent node "
                          "stops sim time in lockstep, so a sim-time end might never come");
  }
  if (spec.kind == "process_kill" && node->type == NodeType::dynamics) {
    throw target.error("process_kill of '" + spec.target + "' refused: the dynamics node is the clock master and "
                       "cannot rejoin a run (a restarted one would start sim time again at 0); process_hang it instead");
  }

  // What the stack's detections name: the gateway's device for a driver, else the node.
  spec.device = spec.target;
  uint8_t id = 0;
  if (node->type == NodeType::rw_driver) id = node->rw_driver.node_id;
  if (node->type == NodeType::thruster_driver) id = node->thruster_driver.node_id;
  if (node->type == NodeType::gimbal_driver) id = node->gimbal_driver.node_id;
  if (id != 0) {
    for (const auto* g : s.nodes_of(NodeType::can_gateway)) {
      for (const auto& d : g->gateway.devices) {
        if (d.node_id == id) spec.device = d.name();
      }
    }
    spec.node_id = id;
  }
  // One line that fits a FaultEvent's message (95 characters).
  const std::string what = spec.target + " (" + to_string(node->type) +
                           (id != 0 ? "; CAN device " + spec.device + ", node " + hex(id, 2) : std::string()) + ")";
  if (spec.kind == "process_kill") {
    e.allow({});
    spec.describe = "SIGKILL to " + what;
  } else {  // process_hang, dds_cutoff
    e.allow({"duration_s"});
    const double d = e.required(spec.kind, "duration_s", 0.0, 60.0, true, false, " s");
    spec.num["duration_s"] = d;
    char buf[48];
    if (spec.kind == "process_hang") {
      std::snprintf(buf, sizeof buf, " for %g s wall, then SIGCONT", d);
      spec.describe = "SIGSTOP to " + what + buf;
    } else {
      std::snprintf(buf, sizeof buf, " for %g s wall", d);
      spec.describe = "DDS cut-off of " + what + buf;
    }
  }
}

}  // namespace hil::config::faults_detail
