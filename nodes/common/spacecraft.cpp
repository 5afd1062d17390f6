#include "nodes/common/spacecraft.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

Eigen::Vector3d ThrusterSpec::force_B_N() const {
  return kind == Kind::kForce ? Eigen::Vector3d(thrust_N * direction_B) : Eigen::Vector3d::Zero();
}

Eigen::Vector3d ThrusterSpec::torque_B_Nm(const Eigen::Vector3d& about_B_m) const {
  if (kind == Kind::kCouple) return thrust_N * arm_m * torque_direction_B;
  return (position_B_m - about_B_m).cross(force_B_N());
}

bool SpacecraftModel::same_torque(std::size_t a, std::size_t b) const {
  const Eigen::Vector3d ta = thrusters.at(a).torque_B_Nm(com_B_m);
  return (thrusters.at(b).torque_B_Nm(com_B_m) - ta).norm() <= 1e-9 * std::max(1.0, ta.norm());
}

namespace {

template <typename T>
int index_by_name(const std::vector<T>& v, const std::string& name) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

double positive(const YamlReader& r, const std::string& key) {
  const YamlReader v = r.at(key);
  const double x = v.as_double();
  if (!(x > 0.0)) throw v.error("must be > 0, got " + std::to_string(x));
  return x;
}

double non_negative(const YamlReader& r, const std::string& key, double def) {
  const auto v = r.find(key);
  if (!v) return def;
  const double x = v->as_double();
  if (!(x >= 0.0)) throw v->error("must be >= 0, got " + std::to_string(x));
  return x;
}

/// A rigid body's inertia about its centre of mass: symmetric, positive definite, and its
/// principal moments satisfy the triangle inequality.
Eigen::Matrix3d checked_inertia(const YamlReader& inertia) {
  const Eigen::Matrix3d J = inertia.as_matrix3();
  if (!J.isApprox(J.transpose(), 1e-12)) throw inertia.error("inertia matrix must be symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev.minCoeff() > 0.0)) throw inertia.error("inertia matrix must be positive definite");
  // Physical inertia tensors satisfy the triangle inequality on principal moments.
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-12)) {
    throw inertia.error("principal moments violate the triangle inequality (not a rigid body)");
  }
  return J;
}

Eigen::Vector3d nonzero_unit(const YamlReader& v, const std::string& what) {
  Eigen::Vector3d a = v.as_vector3();
  if (a.norm() < 1e-9) throw v.error(what + " must be non-zero");
  return a.normalized();
}

Eigen::Vector3d joint_axis(const YamlReader& v) {
  if (v.is_scalar()) {
    static const std::map<std::string, Eigen::Vector3d> kNamed = {
        {"x", Eigen::Vector3d::UnitX()},   {"y", Eigen::Vector3d::UnitY()},
        {"z", Eigen::Vector3d::UnitZ()},   {"-x", -Eigen::Vector3d::UnitX()},
        {"-y", -Eigen::Vector3d::UnitY()}, {"-z", -Eigen::Vector3d::UnitZ()}};
    const std::string s = v.as_string();
    const auto it = kNamed.find(s);
    if (it == kNamed.end()) {
      throw v.error("unknown axis '" + s + "' (expected x, y, z, -x, -y, -z or 3 numbers)");
    }
    return it->second;
  }
  if (!v.is_sequence()) throw v.error("unknown axis (expected x, y, z, -x, -y, -z or 3 numbers)");
  return nonzero_unit(v, "joint axis");
}

void load_wheels(const YamlReader& root, SpacecraftModel& m) {
  const auto wheels = root.find("wheels");
  if (!wheels) return;
  std::set<std::string> names;
  for (const auto& w : wheels->elements()) {
    w.check_keys({"name", "axis_B", "inertia_kg_m2", "max_torque_Nm", "max_speed_rad_s", "notes"});
    WheelSpec s;
    s.name = w.get_string("name");
    if (!names.insert(s.name).second)
      throw w.at("name").error("duplicate wheel name '" + s.name + "'");
    const YamlReader axis = w.at("axis_B");
    s.axis_B = axis.as_vector3();
    if (s.axis_B.norm() < 1e-9) throw axis.error("spin axis must be non-zero");
    s.axis_B.normalize();
    s.inertia_kg_m2 = positive(w, "inertia_kg_m2");
    s.max_torque_Nm = positive(w, "max_torque_Nm");
    s.max_speed_rad_s = positive(w, "max_speed_rad_s");
    m.wheels.push_back(s);
  }
  if (m.wheels.size() > msg::kMaxWheels) {
    throw wheels->error("at most " + std::to_string(msg::kMaxWheels) + " wheels are supported");
  }
}

void load_thrusters(const YamlReader& root, SpacecraftModel& m) {
  const auto thrusters = root.find("thrusters");
  if (!thrusters) return;
  std::set<std::string> names;
  for (const auto& t : thrusters->elements()) {
    t.check_keys({"name", "thrust_N", "min_on_time_s", "isp_s", "position_B_m", "direction_B",
                  "torque_direction_B", "arm_m", "notes"});
    ThrusterSpec s;
    s.name = t.get_string("name");
    if (!names.insert(s.name).second) {
      throw t.at("name").error("duplicate thruster name '" + s.name + "'");
    }
    s.thrust_N = positive(t, "thrust_N");
    s.min_on_time_s = non_negative(t, "min_on_time_s", 0.0);
    if (t.has("isp_s")) s.isp_s = positive(t, "isp_s");
    const bool force_form = t.has("position_B_m") || t.has("direction_B");
    const bool couple_form = t.has("torque_direction_B") || t.has("arm_m");
    if (force_form == couple_form) {
      throw t.error(std::string(force_form ? "gives both forms: " : "gives neither form: ") +
                    "expected position_B_m + direction_B (one nozzle) or torque_direction_B + "
                    "arm_m (a balanced pair)");
    }
    if (force_form) {
      s.kind = ThrusterSpec::Kind::kForce;
      s.position_B_m = t.at("position_B_m").as_vector3();
      s.direction_B = nonzero_unit(t.at("direction_B"), "thrust direction");
    } else {
      s.kind = ThrusterSpec::Kind::kCouple;
      s.torque_direction_B = nonzero_unit(t.at("torque_direction_B"), "torque direction");
      s.arm_m = positive(t, "arm_m");
    }
    m.thrusters.push_back(s);
  }
  if (m.thrusters.size() > kMaxThrusters) {
    throw thrusters->error("at most " + std::to_string(kMaxThrusters) + " thrusters are supported");
  }
}

void load_appendages(const YamlReader& root, SpacecraftModel& m) {
  const auto appendages = root.find("appendages");
  if (!appendages) return;
  std::set<std::string> joint_names;
  std::vector<YamlReader> parent_keys;
  const auto entries = appendages->elements();
  for (const auto& a : entries) {
    a.check_keys({"name", "parent", "mount_m", "mount_dcm_PM", "joints", "mass_kg", "com_m",
                  "inertia_kg_m2", "notes"});
    AppendageSpec s;
    const YamlReader name = a.at("name");
    s.name = name.as_string();
    if (s.name == "body") throw name.error("'body' names the central body; choose another name");
    if (index_by_name(m.appendages, s.name) >= 0) {
      throw name.error("duplicate appendage name '" + s.name + "'");
    }
    s.parent = a.get_string("parent");
    parent_keys.push_back(a.at("parent"));
    s.mount_m = a.at("mount_m").as_vector3();
    if (const auto dcm = a.find("mount_dcm_PM")) {
      s.mount_dcm_PM = dcm->as_matrix3(false);
      const double orth =
          (s.mount_dcm_PM.transpose() * s.mount_dcm_PM - Eigen::Matrix3d::Identity())
              .cwiseAbs()
              .maxCoeff();
      if (!(orth <= 1e-9) || !(s.mount_dcm_PM.determinant() > 0.0)) {
        throw dcm->error("must be a proper rotation (orthonormal rows, determinant +1)");
      }
    }
    const YamlReader joints = a.at("joints");
    const auto joint_entries = joints.elements();
    if (joint_entries.empty()) {
      throw joints.error(
          "an appendage needs at least one joint (merge a fixed part into its "
          "parent's mass properties)");
    }
    // The frames between the joints are massless: more joints than the three rotational
    // freedoms of the body they carry would leave the mass matrix singular everywhere.
    if (joint_entries.size() > 3) {
      throw joints.error(
          "at most 3 joints per appendage (the frames between them are "
          "massless); chain appendages for more");
    }
    s.first_joint = m.joint_count();
    for (const auto& j : joint_entries) {
      j.check_keys({"name", "axis", "min_rad", "max_rad", "max_torque_Nm", "notes"});
      JointSpec js;
      js.name = j.get_string("name");
      if (!joint_names.insert(js.name).second) {
        throw j.at("name").error("duplicate joint name '" + js.name + "'");
      }
      js.axis = joint_axis(j.at("axis"));
      // Consecutive axes are both fixed in the frame between them: parallel ones would be one
      // freedom counted twice (a singular mass matrix at every angle).
      if (!s.joints.empty() && s.joints.back().axis.cross(js.axis).norm() < 1e-6) {
        throw j.at("axis").error("parallel to the previous joint's axis");
      }
      js.min_rad = j.get_double("min_rad", js.min_rad);
      js.max_rad = j.get_double("max_rad", js.max_rad);
      if (!(js.min_rad < js.max_rad)) {
        throw j.error("min_rad must be < max_rad, got " + std::to_string(js.min_rad) + " and " +
                      std::to_string(js.max_rad));
      }
      if (j.has("max_torque_Nm")) js.max_torque_Nm = positive(j, "max_torque_Nm");
      s.joints.push_back(js);
    }
    if (s.first_joint + s.joints.size() > kMaxJoints) {
      throw joints.error("at most " + std::to_string(kMaxJoints) +
                         " joints are supported (all appendages together)");
    }
    s.mass_kg = positive(a, "mass_kg");
    s.com_m = a.at("com_m").as_vector3();
    s.inertia_kg_m2 = checked_inertia(a.at("inertia_kg_m2"));
    m.appendages.push_back(s);
  }

  // Resolve parents (any order in the file), then refuse cycles.
  for (std::size_t i = 0; i < m.appendages.size(); ++i) {
    AppendageSpec& s = m.appendages[i];
    if (s.parent == "body") continue;
    s.parent_index = index_by_name(m.appendages, s.parent);
    if (s.parent_index < 0) {
      std::string list = "body";
      for (const auto& o : m.appendages) list += ", " + o.name;
      throw parent_keys[i].error("unknown parent '" + s.parent + "' (known: " + list + ")");
    }
  }
  for (std::size_t i = 0; i < m.appendages.size(); ++i) {
    std::string chain = m.appendages[i].name;
    int k = m.appendages[i].parent_index;
    for (std::size_t depth = 0; k >= 0; ++depth) {
      chain += " -> " + m.appendages[static_cast<std::size_t>(k)].name;
      if (static_cast<std::size_t>(k) == i || depth > m.appendages.size()) {
        throw parent_keys[i].error("cycle in the appendage tree: " + chain);
      }
      k = m.appendages[static_cast<std::size_t>(k)].parent_index;
    }
  }
}

}  // namespace

int SpacecraftModel::wheel_index(const std::string& wheel_name) const {
  return index_by_name(wheels, wheel_name);
}

int SpacecraftModel::thruster_index(const std::string& thruster_name) const {
  return index_by_name(thrusters, thruster_name);
}

int SpacecraftModel::appendage_index(const std::string& appendage_name) const {
  return index_by_name(appendages, appendage_name);
}

int SpacecraftModel::joint_index(const std::string& joint_name) const {
  for (const auto& a : appendages) {
    for (std::size_t k = 0; k < a.joints.size(); ++k) {
      if (a.joints[k].name == joint_name) return static_cast<int>(a.first_joint + k);
    }
  }
  return -1;
}

std::size_t SpacecraftModel::joint_count() const {
  std::size_t n = 0;
  for (const auto& a : appendages) n += a.joints.size();
  return n;
}

double SpacecraftModel::total_mass_kg() const {
  double m = mass_kg;
  for (const auto& a : appendages) m += a.mass_kg;
  return m;
}

SpacecraftModel load_spacecraft(const std::filesystem::path& file) {
  const YamlReader root = YamlReader::load_file(file);
  root.check_keys({"name", "description", "body", "wheels", "thrusters", "appendages", "notes"});
  SpacecraftModel m;
  m.file = file;
  m.name = root.get_string("name");

  const YamlReader body = root.at("body");
  body.check_keys({"mass_kg", "inertia_kg_m2", "com_B_m", "notes"});
  m.mass_kg = positive(body, "mass_kg");
  m.inertia_B_kg_m2 = checked_inertia(body.at("inertia_kg_m2"));
  if (const auto com = body.find("com_B_m")) m.com_B_m = com->as_vector3();

  load_wheels(root, m);
  // The body without the rotors' axial inertia must stay positive definite.
  Eigen::Matrix3d j_hat = m.inertia_B_kg_m2;
  for (const auto& w : m.wheels) j_hat -= w.inertia_kg_m2 * w.axis_B * w.axis_B.transpose();
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(j_hat).eigenvalues().minCoeff() > 0.0)) {
    throw root.at("wheels").error("rotor axial inertias exceed the body inertia");
  }
  load_thrusters(root, m);
  load_appendages(root, m);
  return m;
}

}  // namespace hil::config
