#include "nodes/common/spacecraft.hpp"

#include <Eigen/Eigenvalues>
#include <set>

#include "nodes/common/yaml_reader.hpp"

namespace hil::config {

int SpacecraftModel::wheel_index(const std::string& wheel_name) const {
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    if (wheels[i].name == wheel_name) return static_cast<int>(i);
  }
  return -1;
}

namespace {

double positive(const YamlReader& r, const std::string& key) {
  const YamlReader v = r.at(key);
  const double x = v.as_double();
  if (!(x > 0.0)) throw v.error("must be > 0, got " + std::to_string(x));
  return x;
}

}  // namespace

SpacecraftModel load_spacecraft(const std::filesystem::path& file) {
  const YamlReader root = YamlReader::load_file(file);
  root.check_keys({"name", "description", "body", "wheels"});
  SpacecraftModel m;
  m.file = file;
  m.name = root.get_string("name");

  const YamlReader body = root.at("body");
  body.check_keys({"mass_kg", "inertia_kg_m2", "notes"});
  m.mass_kg = positive(body, "mass_kg");
  const YamlReader inertia = body.at("inertia_kg_m2");
  m.inertia_B_kg_m2 = inertia.as_matrix3();
  if (!m.inertia_B_kg_m2.isApprox(m.inertia_B_kg_m2.transpose(), 1e-12)) {
    throw inertia.error("inertia matrix must be symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m.inertia_B_kg_m2);
  const Eigen::Vector3d ev = eig.eigenvalues();
  if (!(ev.minCoeff() > 0.0)) throw inertia.error("inertia matrix must be positive definite");
  // Physical inertia tensors satisfy the triangle inequality on principal moments.
  if (ev[0] + ev[1] < ev[2] * (1.0 - 1e-12)) {
    throw inertia.error("principal moments violate the triangle inequality (not a rigid body)");
  }

  if (auto wheels = root.find("wheels")) {
    std::set<std::string> names;
    for (const auto& w : wheels->elements()) {
      w.check_keys({"name", "axis_B", "inertia_kg_m2", "max_torque_Nm", "max_speed_rad_s", "notes"});
      WheelSpec s;
      s.name = w.get_string("name");
      if (!names.insert(s.name).second) throw w.at("name").error("duplicate wheel name '" + s.name + "'");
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
  // The body without the rotors' axial inertia must stay positive definite.
  Eigen::Matrix3d j_hat = m.inertia_B_kg_m2;
  for (const auto& w : m.wheels) j_hat -= w.inertia_kg_m2 * w.axis_B * w.axis_B.transpose();
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(j_hat).eigenvalues().minCoeff() > 0.0)) {
    throw root.at("wheels").error("rotor axial inertias exceed the body inertia");
  }
  return m;
}

}  // namespace hil::config
