#include "nodes/common/scenario.hpp"

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

const char* to_string(NodeType t) {
  switch (t) {
    case NodeType::dynamics: return "dynamics";
    case NodeType::sensors: return "sensors";
    case NodeType::adcs: return "adcs";
    case NodeType::can_gateway: return "can-gateway";
    case NodeType::rw_driver: return "rw-driver";
    case NodeType::thruster_driver: return "thruster-driver";
    case NodeType::gimbal_driver: return "gimbal-driver";
  }
  return "?";
}

const char* executable_name(NodeType t) {
  switch (t) {
    case NodeType::dynamics: return "hil-dynamics";
    case NodeType::sensors: return "hil-sensors";
    case NodeType::adcs: return "hil-adcs";
    case NodeType::can_gateway: return "hil-can-gateway";
    case NodeType::rw_driver: return "hil-rw-driver";
    case NodeType::thruster_driver: return "hil-thruster-driver";
    case NodeType::gimbal_driver: return "hil-gimbal-driver";
  }
  return "?";
}

bool Criterion::passes(double value) const {
  if (!std::isfinite(value)) return false;
  switch (op) {
    case CompareOp::le: return value <= limit;
    case CompareOp::lt: return value < limit;
    case CompareOp::ge: return value >= limit;
    case CompareOp::gt: return value > limit;
  }
  return false;
}

const char* Criterion::op_text() const {
  switch (op) {
    case CompareOp::le: return "<=";
    case CompareOp::lt: return "<";
    case CompareOp::ge: return ">=";
    case CompareOp::gt: return ">";
  }
  return "?";
}

const NodeEntry* Scenario::node(const std::string& node_name) const {
  for (const auto& n : nodes) {
    if (n.name == node_name) return &n;
  }
  return nullptr;
}

std::vector<const NodeEntry*> Scenario::nodes_of(NodeType t) const {
  std::vector<const NodeEntry*> out;
  for (const auto& n : nodes) {
    if (n.type == t) out.push_back(&n);
  }
  return out;
}

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

double positive(const YamlReader& v) {
  const double x = v.as_double();
  if (!(x > 0.0)) throw v.error("must be > 0, got " + v.as_string());
  return x;
}

NodeType parse_node_type(const YamlReader& v) {
  static const std::map<std::string, NodeType> kTypes = {
      {"dynamics", NodeType::dynamics},       {"sensors", NodeType::sensors},
      {"adcs", NodeType::adcs},               {"can-gateway", NodeType::can_gateway},
      {"rw-driver", NodeType::rw_driver},     {"thruster-driver", NodeType::thruster_driver},
      {"gimbal-driver", NodeType::gimbal_driver}};
  const std::string s = v.as_string();
  auto it = kTypes.find(s);
  if (it == kTypes.end()) {
    throw v.error("unknown node type '" + s +
                  "' (known: dynamics, sensors, adcs, can-gateway, rw-driver, thruster-driver, "
                  "gimbal-driver)");
  }
  return it->second;
}

uint8_t parse_node_id(const YamlReader& v) {
  const int64_t id = v.as_int();
  if (id < 1 || id > 127) throw v.error("CAN node id must be 1..127, got " + v.as_string());
  return static_cast<uint8_t>(id);
}

int parse_wheel(const YamlReader& v, const SpacecraftModel& sc) {
  const std::string w = v.as_string();
  const int idx = sc.wheel_index(w);
  if (idx < 0) {
    std::string list;
    for (const auto& s : sc.wheels) list += (list.empty() ? "" : ", ") + s.name;
    throw v.error("no wheel '" + w + "' in spacecraft '" + sc.name + "' (wheels: " + list + ")");
  }
  return idx;
}

std::vector<int> parse_thrusters(const YamlReader& v, const SpacecraftModel& sc,
                                 std::vector<std::string>& names) {
  std::vector<int> idx;
  const auto list = v.elements();
  if (list.empty() || list.size() > msg::kMaxThrusters) {
    throw v.error("a valve device drives 1.." + std::to_string(msg::kMaxThrusters) + " thrusters");
  }
  for (const auto& e : list) {
    const std::string t = e.as_string();
    int found = -1;
    for (std::size_t i = 0; i < sc.thrusters.size(); ++i) {
      if (sc.thrusters[i].name == t) found = static_cast<int>(i);
    }
    if (found < 0) {
      std::string known;
      for (const auto& th : sc.thrusters) known += (known.empty() ? "" : ", ") + th.name;
      throw e.error("no thruster '" + t + "' in spacecraft '" + sc.name + "' (thrusters: " +
                    (known.empty() ? "none" : known) + ")");
    }
    for (int i : idx) {
      if (i == found) throw e.error("thruster '" + t + "' listed twice");
    }
    if (static_cast<std::size_t>(found) >= msg::kMaxThrusters) {
      throw e.error("thruster '" + t + "' is number " + std::to_string(found + 1) +
                    " of the spacecraft; the bus carries the first " +
                    std::to_string(msg::kMaxThrusters));
    }
    idx.push_back(found);
    names.push_back(t);
  }
  return idx;
}

std::vector<int> parse_joints(const YamlReader& v, const SpacecraftModel& sc,
                              std::vector<std::string>& names) {
  std::vector<int> idx;
  const auto list = v.elements();
  if (list.empty() || list.size() > 2) throw v.error("a gimbal motor drives 1 or 2 joints");
  for (const auto& e : list) {
    const std::string j = e.as_string();
    const int found = sc.joint_index(j);
    if (found < 0) throw e.error("no joint '" + j + "' in spacecraft '" + sc.name + "'");
    if (static_cast<std::size_t>(found) >= msg::kMaxJoints) {
      throw e.error("joint '" + j + "' is beyond the " + std::to_string(msg::kMaxJoints) +
                    " joints the bus carries");
    }
    for (int i : idx) {
      if (i == found) throw e.error("joint '" + j + "' listed twice");
    }
    idx.push_back(found);
    names.push_back(j);
  }
  return idx;
}

// `profile:` of a device entry (relative to the scenario file), or the standard one.
std::filesystem::path profile_path(const YamlReader& params, DeviceKind kind,
                                   const std::filesystem::path& scenario_file) {
  if (!params.has("profile")) return default_profile_path(kind);
  std::filesystem::path p = params.get_string("profile");
  if (p.is_relative()) p = scenario_file.parent_path() / p;
  return p;
}

DeviceProfile load_profile(const YamlReader& at, const std::filesystem::path& file, DeviceKind kind,
                           uint8_t node_id, std::size_t channels) {
  try {
    return load_device_profile(file, kind, node_id, channels);
  } catch (const ConfigError& e) {
    throw at.error(std::string("in the device profile: ") + e.what());
  }
}

void parse_params(const YamlReader& entry, NodeEntry& n, const SpacecraftModel& sc,
                  const std::filesystem::path& scenario_file) {
  const auto params = entry.find("params");
  switch (n.type) {
    case NodeType::dynamics:
    case NodeType::adcs:
      if (params) params->check_keys({});
      break;
    case NodeType::sensors:
      if (params) {
        params->check_keys({"gyro_noise_rad_s", "seed"});
        n.sensors.gyro_noise_rad_s = params->get_double("gyro_noise_rad_s", 0.0);
        if (n.sensors.gyro_noise_rad_s < 0.0) {
          throw params->at("gyro_noise_rad_s").error("must be >= 0");
        }
        n.sensors.seed = static_cast<uint64_t>(params->get_int("seed", 1));
      }
      break;
    case NodeType::can_gateway: {
      if (!params) throw entry.error("can-gateway needs params.devices");
      params->check_keys({"devices"});
      std::set<int> ids;
      for (const auto& d : params->at("devices").elements()) {
        d.check_keys({"wheel", "thrusters", "joints", "node_id", "profile", "plant_effect"});
        GatewayDevice g;
        if (int(d.has("wheel")) + int(d.has("thrusters")) + int(d.has("joints")) != 1) {
          throw d.error("a device has exactly one of 'wheel' (reaction wheel), 'thrusters' "
                        "(valve device) or 'joints' (gimbal motor)");
        }
        if (d.has("joints")) {
          g.kind = DeviceKind::gimbal_motor;
          g.joint_indices = parse_joints(d.at("joints"), sc, g.joints);
        } else if (d.has("wheel")) {
          g.wheel = d.get_string("wheel");
          g.wheel_index = parse_wheel(d.at("wheel"), sc);
        } else {
          g.kind = DeviceKind::thruster_valve;
          g.thruster_indices = parse_thrusters(d.at("thrusters"), sc, g.thrusters);
        }
        g.node_id = parse_node_id(d.at("node_id"));
        if (!ids.insert(g.node_id).second) {
          throw d.at("node_id").error("node id " + std::to_string(g.node_id) + " used twice");
        }
        g.profile_file = profile_path(d, g.kind, scenario_file);
        g.profile = load_profile(d.has("profile") ? d.at("profile") : d, g.profile_file, g.kind,
                                 g.node_id, g.channels());
        const std::string effect = d.get_string("plant_effect", "device");
        if (effect != "device" && effect != "telemetry") {
          throw d.at("plant_effect").error("must be 'device' (the emulated device publishes its "
                                           "physical effect) or 'telemetry' (the gateway derives "
                                           "it from the device's reports)");
        }
        g.effect_from_telemetry = effect == "telemetry";
        n.gateway.devices.push_back(g);
      }
      break;
    }
    case NodeType::rw_driver:
      if (!params) throw entry.error("rw-driver needs params.wheel and params.node_id");
      params->check_keys({"wheel", "node_id", "profile"});
      n.rw_driver.wheel = params->get_string("wheel");
      n.rw_driver.wheel_index = parse_wheel(params->at("wheel"), sc);
      n.rw_driver.node_id = parse_node_id(params->at("node_id"));
      n.rw_driver.profile_file = profile_path(*params, DeviceKind::reaction_wheel, scenario_file);
      break;
    case NodeType::thruster_driver:
      if (!params) throw entry.error("thruster-driver needs params.thrusters and params.node_id");
      params->check_keys({"thrusters", "node_id", "profile"});
      n.thruster_driver.thruster_indices =
          parse_thrusters(params->at("thrusters"), sc, n.thruster_driver.thrusters);
      n.thruster_driver.node_id = parse_node_id(params->at("node_id"));
      n.thruster_driver.profile_file = profile_path(*params, DeviceKind::thruster_valve, scenario_file);
      break;
    case NodeType::gimbal_driver:
      if (!params) throw entry.error("gimbal-driver needs params.joints and params.node_id");
      params->check_keys({"joints", "node_id", "profile"});
      n.gimbal_driver.joint_indices = parse_joints(params->at("joints"), sc, n.gimbal_driver.joints);
      n.gimbal_driver.node_id = parse_node_id(params->at("node_id"));
      n.gimbal_driver.profile_file = profile_path(*params, DeviceKind::gimbal_motor, scenario_file);
      break;
  }
}

void check_name(const YamlReader& v) {
  const std::string s = v.as_string();
  if (s.empty() || s.size() >= msg::kNameLen) {
    throw v.error("node name must be 1.." + std::to_string(msg::kNameLen - 1) + " characters");
  }
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
    if (!ok) throw v.error("node name '" + s + "' may use only a-z, 0-9, '-' and '_'");
  }
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file) {
  const YamlReader root = YamlReader::load_file(file);
  root.check_keys({"scenario", "description", "spacecraft", "duration_s", "time", "can", "initial_state",
                   "adcs", "nodes", "criteria", "faults", "hosts", "dds"});  // hosts, dds: deployment.hpp
  Scenario s;
  s.file = file;
  s.name = root.get_string("scenario");
  s.description = root.get_string("description", "");

  const YamlReader sc = root.at("spacecraft");
  std::filesystem::path sc_path = sc.as_string();
  if (sc_path.is_relative()) sc_path = file.parent_path() / sc_path;
  try {
    s.spacecraft = load_spacecraft(sc_path);
  } catch (const ConfigError& e) {
    throw sc.error(std::string("in the spacecraft file: ") + e.what());
  }

  const YamlReader dur = root.at("duration_s");
  s.duration_s = positive(dur);

  if (auto c = root.find("can")) {
    c->check_keys({"redundant", "nominal"});
    s.can.redundant = c->get_bool("redundant", false);
    const std::string nominal = c->get_string("nominal", "A");
    if (nominal != "A" && nominal != "B") throw c->at("nominal").error("must be A or B");
    if (nominal == "B" && !s.can.redundant) {
      throw c->at("nominal").error("bus B exists only with redundant: true");
    }
    s.can.nominal = nominal[0];
  }
  if (auto t = root.find("time")) {
    t->check_keys({"mode", "time_scale", "physics_rate_hz", "control_rate_hz", "rt_priority", "rt_cpu",
                   "rt_lock_memory"});
    s.time.rt_priority = static_cast<int>(t->get_int("rt_priority", 0));
    if (s.time.rt_priority < 0 || s.time.rt_priority > 99) throw t->at("rt_priority").error("must be 0..99 (0 = no SCHED_FIFO)");
    s.time.rt_cpu = static_cast<int>(t->get_int("rt_cpu", -1));
    if (s.time.rt_cpu < -1 || s.time.rt_cpu > 1023) throw t->at("rt_cpu").error("must be -1 (no pinning) or a CPU number");
    s.time.rt_lock_memory = t->get_bool("rt_lock_memory", true);
    if (auto m = t->find("mode")) {
      const std::string mode = m->as_string();
      if (mode == "lockstep") {
        s.time.mode = TimeMode::lockstep;
      } else if (mode == "realtime") {
        s.time.mode = TimeMode::realtime;
      } else {
        throw m->error("unknown time mode '" + mode + "' (known: lockstep, realtime)");
      }
    }
    if (auto v = t->find("time_scale")) s.time.time_scale = positive(*v);
    if (auto v = t->find("physics_rate_hz")) s.time.physics_rate_hz = positive(*v);
    if (auto v = t->find("control_rate_hz")) s.time.control_rate_hz = positive(*v);
    const double ratio = s.time.physics_rate_hz / s.time.control_rate_hz;
    if (ratio < 1.0 || std::abs(ratio - std::round(ratio)) > 1e-9) {
      throw t->error("physics_rate_hz must be a whole multiple of control_rate_hz");
    }
    const double step_ns = 1e9 / s.time.physics_rate_hz;
    if (std::abs(step_ns - std::round(step_ns)) > 1e-6) {
      throw t->at("physics_rate_hz").error("physics step must be a whole number of nanoseconds");
    }
  }
  s.time.steps_per_tick =
      static_cast<int>(std::lround(s.time.physics_rate_hz / s.time.control_rate_hz));
  s.time.physics_step_ns = std::llround(1e9 / s.time.physics_rate_hz);
  s.time.control_period_ns = s.time.physics_step_ns * s.time.steps_per_tick;
  s.ticks = static_cast<uint64_t>(
      std::llround(std::ceil(s.duration_s * 1e9 / static_cast<double>(s.time.control_period_ns))));
  s.duration_ns = static_cast<int64_t>(s.ticks) * s.time.control_period_ns;

  const std::size_t nw = s.spacecraft.wheels.size();
  s.initial.wheel_h_Nms.assign(nw, 0.0);
  if (auto init = root.find("initial_state")) {
    init->check_keys({"q_BN", "omega_BN_B_deg_s", "omega_BN_B_rad_s", "wheel_momentum_Nms",
                      "joint_angle_deg"});
    s.initial.joint_angle_rad.assign(s.spacecraft.joint_count(), 0.0);
    if (auto ja = init->find("joint_angle_deg")) {
      if (!ja->is_map()) throw ja->error("expected a mapping {joint name: angle in deg}");
      for (const auto& kv : ja->node()) {
        const std::string name = kv.first.as<std::string>();
        const YamlReader v(kv.second, file, ja->path() + "." + name);
        const int j = s.spacecraft.joint_index(name);
        if (j < 0) throw v.error("no joint '" + name + "' in spacecraft '" + s.spacecraft.name + "'");
        s.initial.joint_angle_rad[static_cast<std::size_t>(j)] = v.as_double() * kDeg;
      }
    }
    if (auto q = init->find("q_BN")) {
      const auto v = q->as_doubles(4);
      Eigen::Quaterniond qq(v[0], v[1], v[2], v[3]);
      if (std::abs(qq.norm() - 1.0) > 1e-6) throw q->error("quaternion (w, x, y, z) must have unit norm");
      s.initial.q_BN = qq.normalized();
    }
    if (init->has("omega_BN_B_deg_s") && init->has("omega_BN_B_rad_s")) {
      throw init->error("give omega_BN_B_deg_s or omega_BN_B_rad_s, not both");
    }
    if (auto w = init->find("omega_BN_B_deg_s")) s.initial.omega_BN_B = w->as_vector3() * kDeg;
    if (auto w = init->find("omega_BN_B_rad_s")) s.initial.omega_BN_B = w->as_vector3();
    if (auto h = init->find("wheel_momentum_Nms")) s.initial.wheel_h_Nms = h->as_doubles(nw);
  }

  // Flight-software parameters shared by the adcs node (kept at top level: they are the law).
  std::optional<YamlReader> adcs_cfg = root.find("adcs");
  if (adcs_cfg) {
    if (auto q = adcs_cfg->find("target_q_BN")) {
      const auto v = q->as_doubles(4);
      Eigen::Quaterniond qq(v[0], v[1], v[2], v[3]);
      if (std::abs(qq.norm() - 1.0) > 1e-6) throw q->error("quaternion (w, x, y, z) must have unit norm");
      s.target_q_BN = qq.normalized();
    }
  }

  std::set<std::string> names;
  for (const auto& e : root.at("nodes").elements()) {
    e.check_keys({"name", "type", "params", "restart"});
    NodeEntry n;
    check_name(e.at("name"));
    n.name = e.get_string("name");
    if (!names.insert(n.name).second) throw e.at("name").error("duplicate node name '" + n.name + "'");
    n.type = parse_node_type(e.at("type"));
    parse_params(e, n, s.spacecraft, file);
    if (auto r = e.find("restart")) {  // the launcher's restart policy (RestartPolicy)
      r->check_keys({"policy", "max_restarts", "delay_s"});
      const YamlReader policy = r->at("policy");
      const std::string p = policy.as_string();
      if (p == "on_failure") n.restart.policy = RestartPolicy::When::on_failure;
      else if (p != "never") throw policy.error("unknown restart policy '" + p + "' (known: never, on_failure)");
      if (n.type == NodeType::dynamics && n.restart.policy != RestartPolicy::When::never) {
        throw policy.error("the dynamics node is the clock master: a restarted one would start sim time again at 0, "
                           "so its restart policy can only be never");
      }
      if (auto m = r->find("max_restarts")) {
        const int64_t v = m->as_int();
        if (v < 1 || v > 100) throw m->error("max_restarts must be in [1, 100], got " + std::to_string(v));
        n.restart.max_restarts = static_cast<int>(v);
      }
      if (auto d = r->find("delay_s")) {
        n.restart.delay_s = d->as_double();
        if (!(n.restart.delay_s >= 0.0 && n.restart.delay_s <= 60.0)) throw d->error("delay_s must be in [0, 60] s");
      }
    }
    if (n.type == NodeType::adcs) {
      if (!adcs_cfg) throw e.error("an adcs node needs the top-level 'adcs' section");
      adcs_cfg->check_keys({"law", "damping_gain_Nms_per_rad", "target_q_BN", "sequence",
                            "jet_gain_per_s", "stop_momentum_Nms", "feedforward",
                            "feedforward_model", "body_bandwidth_rad_s", "antenna_bandwidth_rad_s",
                            "command", "underactuated_wheels", "fdir"});
      const YamlReader law = adcs_cfg->at("law");
      n.adcs.law = law.as_string();
      auto one_of = [](const YamlReader& v, std::initializer_list<const char*> known) {
        const std::string x = v.as_string();
        std::string list;
        for (const char* k : known) {
          if (x == k) return x;
          list += (list.empty() ? "" : ", ") + std::string(k);
        }
        throw v.error("unknown value '" + x + "' (known: " + list + ")");
      };
      (void)one_of(law, {"two_wheel_damping", "zhang_hao", "gou_li", "fdir"});
      if (n.adcs.law == "fdir") {
        const YamlReader pair = adcs_cfg->at("underactuated_wheels");
        const auto pair_names = pair.elements();
        if (pair_names.size() != 2) throw pair.error("underactuated_wheels must name two wheels (the coplanar pair)");
        for (std::size_t i = 0; i < 2; ++i) {
          const std::string w = pair_names[i].as_string();
          n.adcs.underactuated_wheels[i] = s.spacecraft.wheel_index(w);
          if (n.adcs.underactuated_wheels[i] < 0) throw pair_names[i].error("no wheel named '" + w + "' in the spacecraft");
        }
        if (n.adcs.underactuated_wheels[0] == n.adcs.underactuated_wheels[1]) throw pair.error("the two wheels must differ");
        if (auto f = adcs_cfg->find("fdir")) {
          f->check_keys({"residual_threshold_Nm", "residual_persistence"});
          if (auto v = f->find("residual_threshold_Nm")) n.adcs.fdir_residual_threshold_Nm = positive(*v);
          if (auto v = f->find("residual_persistence")) {
            const int64_t k = v->as_int();
            if (k < 1 || k > 1000) throw v->error("residual_persistence must be in [1, 1000]");
            n.adcs.fdir_residual_persistence = static_cast<int>(k);
          }
        }
      } else if (adcs_cfg->has("underactuated_wheels") || adcs_cfg->has("fdir")) {
        throw adcs_cfg->error("underactuated_wheels and fdir apply to law fdir only");
      }
      if (n.adcs.law != "gou_li") {
        const YamlReader gain = adcs_cfg->at("damping_gain_Nms_per_rad");
        n.adcs.damping_gain = gain.as_doubles(nw);
        for (double d : n.adcs.damping_gain) {
          if (!(d > 0.0)) throw gain.error("damping gains d_i must be > 0 (eq. 16)");
        }
      }
      if (auto v = adcs_cfg->find("sequence")) n.adcs.sequence = one_of(*v, {"underactuated", "six_jet", "maneuver"});
      if (auto v = adcs_cfg->find("jet_gain_per_s")) n.adcs.jet_gain_per_s = positive(*v);
      if (auto v = adcs_cfg->find("stop_momentum_Nms")) n.adcs.stop_momentum_Nms = positive(*v);
      if (auto v = adcs_cfg->find("feedforward")) n.adcs.feedforward = one_of(*v, {"off", "diagonal", "full"});
      if (auto v = adcs_cfg->find("feedforward_model")) n.adcs.feedforward_model = one_of(*v, {"simplified", "full"});
      if (auto v = adcs_cfg->find("body_bandwidth_rad_s")) n.adcs.body_bandwidth_rad_s = positive(*v);
      if (auto v = adcs_cfg->find("antenna_bandwidth_rad_s")) n.adcs.antenna_bandwidth_rad_s = positive(*v);
      if (auto cmd = adcs_cfg->find("command")) {
        static const char* kDofs[7] = {"phi", "theta", "psi", "alpha_x", "beta_x", "alpha_z", "beta_z"};
        std::set<std::string> seen;
        for (const auto& c : cmd->elements()) {
          c.check_keys({"dof", "start_time_s", "start_angle_deg", "total_angle_deg",
                        "max_rate_deg_s", "accel_deg_s2", "corner_time_s", "shape"});
          SlewConfig sl;
          const YamlReader dof = c.at("dof");
          sl.dof = one_of(dof, {"phi", "theta", "psi", "alpha_x", "beta_x", "alpha_z", "beta_z"});
          if (!seen.insert(sl.dof).second) throw dof.error("dof '" + sl.dof + "' given twice");
          for (int i = 0; i < 7; ++i) {
            if (sl.dof == kDofs[i]) sl.dof_index = i;
          }
          sl.start_time_s = c.get_double("start_time_s", 0.0);
          sl.start_angle_rad = c.get_double("start_angle_deg", 0.0) * kDeg;
          sl.total_angle_rad = c.get_double("total_angle_deg") * kDeg;
          sl.max_rate_rad_s = positive(c.at("max_rate_deg_s")) * kDeg;
          sl.accel_rad_s2 = positive(c.at("accel_deg_s2")) * kDeg;
          sl.corner_time_s = c.get_double("corner_time_s", 0.0);
          if (sl.corner_time_s < 0.0) throw c.at("corner_time_s").error("must be >= 0");
          if (auto sh = c.find("shape")) sl.shape = one_of(*sh, {"trapezoid", "without_cruise", "triangular"});
          n.adcs.command.push_back(sl);
        }
      }
      if (n.adcs.law == "zhang_hao" && n.adcs.sequence == "maneuver" && !s.target_q_BN) {
        throw adcs_cfg->error("sequence 'maneuver' needs adcs.target_q_BN");
      }
    }
    s.nodes.push_back(std::move(n));
  }

  // Cross-checks between node entries.
  const YamlReader nodes_key = root.at("nodes");
  if (s.nodes_of(NodeType::dynamics).size() != 1) {
    throw nodes_key.error("exactly one node of type 'dynamics' is required (it is the clock master)");
  }
  for (NodeType t : {NodeType::sensors, NodeType::adcs, NodeType::can_gateway}) {
    if (s.nodes_of(t).size() > 1) {
      throw nodes_key.error(std::string("at most one node of type '") + to_string(t) + "'");
    }
  }
  std::set<int> driver_wheels;
  std::set<int> driver_ids;
  std::set<int> driver_thrusters;
  const auto gateways = s.nodes_of(NodeType::can_gateway);
  std::set<int> driver_joints;
  for (const NodeEntry* d : s.nodes_of(NodeType::gimbal_driver)) {
    const auto& p = d->gimbal_driver;
    for (std::size_t i = 0; i < p.joint_indices.size(); ++i) {
      if (!driver_joints.insert(p.joint_indices[i]).second) {
        throw nodes_key.error("two gimbal-driver nodes drive joint '" + p.joints[i] + "'");
      }
    }
    if (!driver_ids.insert(p.node_id).second) {
      throw nodes_key.error("two devices use CAN node id " + std::to_string(p.node_id));
    }
    if (gateways.empty()) {
      throw nodes_key.error("gimbal-driver '" + d->name + "' needs a can-gateway node to command it");
    }
    bool mapped = false;
    for (const auto& g : gateways.front()->gateway.devices) {
      mapped |= (g.kind == DeviceKind::gimbal_motor && g.node_id == p.node_id &&
                 g.joint_indices == p.joint_indices);
    }
    if (!mapped) {
      throw nodes_key.error("gimbal-driver '" + d->name + "' (node id " + std::to_string(p.node_id) +
                            ") is not in the can-gateway's devices with the same joints");
    }
  }
  for (const NodeEntry* d : s.nodes_of(NodeType::thruster_driver)) {
    const auto& p = d->thruster_driver;
    for (std::size_t i = 0; i < p.thruster_indices.size(); ++i) {
      if (!driver_thrusters.insert(p.thruster_indices[i]).second) {
        throw nodes_key.error("two thruster-driver nodes drive thruster '" + p.thrusters[i] + "'");
      }
    }
    if (!driver_ids.insert(p.node_id).second) {
      throw nodes_key.error("two devices use CAN node id " + std::to_string(p.node_id));
    }
    if (gateways.empty()) {
      throw nodes_key.error("thruster-driver '" + d->name + "' needs a can-gateway node to command it");
    }
    bool mapped = false;
    for (const auto& g : gateways.front()->gateway.devices) {
      mapped |= (g.kind == DeviceKind::thruster_valve && g.node_id == p.node_id &&
                 g.thruster_indices == p.thruster_indices);
    }
    if (!mapped) {
      throw nodes_key.error("thruster-driver '" + d->name + "' (node id " + std::to_string(p.node_id) +
                            ") is not in the can-gateway's devices with the same thrusters");
    }
  }
  for (const NodeEntry* d : s.nodes_of(NodeType::rw_driver)) {
    if (!driver_wheels.insert(d->rw_driver.wheel_index).second) {
      throw nodes_key.error("two rw-driver nodes drive wheel '" + d->rw_driver.wheel + "'");
    }
    if (!driver_ids.insert(d->rw_driver.node_id).second) {
      throw nodes_key.error("two devices use CAN node id " + std::to_string(d->rw_driver.node_id));
    }
    if (gateways.empty()) {
      throw nodes_key.error("rw-driver '" + d->name + "' needs a can-gateway node to command it");
    }
    bool mapped = false;
    for (const auto& g : gateways.front()->gateway.devices) {
      mapped |= (g.kind == DeviceKind::reaction_wheel && g.node_id == d->rw_driver.node_id &&
                 g.wheel_index == d->rw_driver.wheel_index);
    }
    if (!mapped) {
      throw nodes_key.error("rw-driver '" + d->name + "' (wheel " + d->rw_driver.wheel +
                            ", node id " + std::to_string(d->rw_driver.node_id) +
                            ") is not in the can-gateway's devices");
    }
  }
  // Each actuator's effect has exactly one source: its emulated device, or (plant_effect:
  // telemetry) the gateway from the device's reports.
  if (!gateways.empty()) {
    for (const auto& g : gateways.front()->gateway.devices) {
      const bool emulated = driver_ids.count(g.node_id) != 0;
      if (g.effect_from_telemetry && emulated) {
        throw nodes_key.error("device " + g.name() + " (node id " + std::to_string(g.node_id) +
                              ") has plant_effect: telemetry and an emulated driver node: the plant "
                              "would get its effect twice");
      }
      if (!g.effect_from_telemetry && !emulated) {
        throw nodes_key.error("device " + g.name() + " (node id " + std::to_string(g.node_id) +
                              ") has no driver node publishing its effect: add its driver node, or "
                              "give it plant_effect: telemetry (a real device on the bus)");
      }
    }
  }

  if (auto faults = root.find("faults")) s.faults = parse_faults(*faults, s);

  if (auto crit = root.find("criteria")) {
    for (const auto& c : crit->elements()) {
      c.check_keys({"name", "metric", "op", "limit"});
      Criterion k;
      k.metric = c.get_string("metric");
      k.name = c.get_string("name", k.metric);
      const YamlReader op = c.at("op");
      const std::string o = op.as_string();
      if (o == "<=") k.op = CompareOp::le;
      else if (o == "<") k.op = CompareOp::lt;
      else if (o == ">=") k.op = CompareOp::ge;
      else if (o == ">") k.op = CompareOp::gt;
      else throw op.error("unknown comparison '" + o + "' (known: <=, <, >=, >)");
      k.limit = c.get_double("limit");
      s.criteria.push_back(k);
    }
  }
  return s;
}

}  // namespace hil::config

namespace hil::config {
std::string GatewayDevice::name() const {
  if (kind == DeviceKind::reaction_wheel) return wheel;
  if (kind == DeviceKind::thruster_valve) return thrusters.empty() ? "valves" : thrusters.front();
  return joints.empty() ? "gimbal" : joints.front();
}
std::size_t GatewayDevice::channels() const noexcept {
  if (kind == DeviceKind::reaction_wheel) return 1;
  return kind == DeviceKind::thruster_valve ? thrusters.size() : joints.size();
}
}  // namespace hil::config
