#include "nodes/adcs/law_factory.hpp"

#include <optional>
#include <stdexcept>
#include <vector>

#include "nodes/adcs/damping_law.hpp"
#include "nodes/adcs/gou_li/pid_feedforward.hpp"
#include "nodes/adcs/gou_li/slew_profile.hpp"
#include "nodes/adcs/gou_li/three_body_model.hpp"
#include "nodes/adcs/zhang_hao/controller.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::adcs {

namespace {

/// Eq. (16) of seed 001 on every wheel of the spacecraft.
class TwoWheelDampingLaw final : public ControlLaw {
 public:
  explicit TwoWheelDampingLaw(std::vector<DampingWheel> wheels) : wheels_(std::move(wheels)) {}
  [[nodiscard]] LawNeeds needs() const noexcept override { return {}; }
  void step(const AdcsInput& in, AdcsOutput& out) noexcept override {
    if (!in.omega_valid) return;  // no rate: zero command rather than act on garbage
    two_wheel_damping(in.omega_BN_B, wheels_,
                      std::span<double>(out.wheel_torque_Nm.data(), wheels_.size()));
  }
  [[nodiscard]] std::string_view mode() const noexcept override { return "damping"; }

 private:
  std::vector<DampingWheel> wheels_;
};

/// Seed 001's mode logic (zhang_hao::ZhangHaoController) on a spacecraft with two wheels and
/// one jet, or six jets for the baseline. Wheel momenta come from the wheels' reported speeds.
class ZhangHaoLaw final : public ControlLaw {
 public:
  ZhangHaoLaw(const zhang_hao::ZhangHaoParams& p,
              std::array<int, zhang_hao::kSixJets> six_jet_index, int single_jet_index,
              const config::AdcsParams& a, std::optional<Eigen::Quaterniond> target)
      : c_(p), six_jet_index_(six_jet_index), single_jet_index_(single_jet_index), sequence_(a.sequence),
        target_(target) {}
  [[nodiscard]] LawNeeds needs() const noexcept override { return {true, true, false}; }
  void step(const AdcsInput& in, AdcsOutput& out) noexcept override {
    const double t = static_cast<double>(in.t_ns) * 1e-9;
    if (!started_) {
      if (sequence_ == "six_jet") {
        c_.start_six_jet(t);
      } else if (sequence_ == "maneuver") {
        c_.start_maneuver(t, *target_);
      } else {
        if (target_) c_.set_maneuver_target(*target_);
        c_.start_underactuated(t);
      }
      started_ = true;
    }
    if (!in.omega_valid) return;
    zhang_hao::ZhangHaoInputs z;
    z.t_s = t;
    z.omega_BN_B = in.omega_BN_B;
    z.q_BN = in.q_BN;
    for (std::size_t i = 0; i < 2; ++i) z.wheel_h_Nms[i] = in.wheel_speed_valid ? in.wheel_h_Nms[i] : 0.0;
    const auto o = c_.step(z);
    out.wheel_torque_Nm[0] = o.wheel_torque_Nm[0];
    out.wheel_torque_Nm[1] = o.wheel_torque_Nm[1];
    if (single_jet_index_ >= 0) out.jet_on_time_s[static_cast<std::size_t>(single_jet_index_)] = o.jet_on_time_s;
    for (std::size_t j = 0; j < zhang_hao::kSixJets; ++j) {
      if (six_jet_index_[j] >= 0) out.jet_on_time_s[static_cast<std::size_t>(six_jet_index_[j])] = o.six_jet_on_time_s[j];
    }
  }
  [[nodiscard]] std::string_view mode() const noexcept override { return zhang_hao::to_string(c_.mode()); }

 private:
  zhang_hao::ZhangHaoController c_;
  std::array<int, zhang_hao::kSixJets> six_jet_index_;
  int single_jet_index_;
  std::string sequence_;
  std::optional<Eigen::Quaterniond> target_;
  bool started_ = false;
};

std::unique_ptr<ControlLaw> make_zhang_hao(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  const std::string where = s.file.string() + ": adcs law zhang_hao: ";
  if (sc.wheels.size() != 2) {
    throw config::ConfigError(where + "needs a spacecraft with exactly two wheels (it has " +
                              std::to_string(sc.wheels.size()) + ")");
  }
  zhang_hao::ZhangHaoParams p;
  p.body.J_B_kg_m2 = sc.inertia_B_kg_m2;
  for (std::size_t i = 0; i < 2; ++i) {
    p.body.wheel_axis_B[i] = sc.wheels[i].axis_B;
    p.body.wheel_max_torque_Nm[i] = sc.wheels[i].max_torque_Nm;
    p.body.J_B_kg_m2 -= sc.wheels[i].inertia_kg_m2 * sc.wheels[i].axis_B * sc.wheels[i].axis_B.transpose();
    p.damping_gain_Nms_per_rad[i] = n.adcs.damping_gain[i];
  }
  p.period_s = static_cast<double>(s.time.control_period_ns) * 1e-9;
  constexpr double kValveResolution_s = 100e-6;  // the valve PDO's on-time step
  int single = -1;
  std::array<int, zhang_hao::kSixJets> six{};
  six.fill(-1);
  if (n.adcs.sequence == "six_jet") {
    // Slots +x, -x, +y, -y, +z, -z: each filled by the thruster whose torque points that way.
    const Eigen::Vector3d dirs[zhang_hao::kSixJets] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                                       Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                                       Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
    double min_on = 0.0;
    for (std::size_t k = 0; k < zhang_hao::kSixJets; ++k) {
      for (std::size_t t = 0; t < sc.thrusters.size() && t < msg::kMaxThrusters; ++t) {
        const Eigen::Vector3d tau = sc.thrusters[t].torque_B_Nm(sc.com_B_m);
        if (tau.normalized().dot(dirs[k]) > 0.999) {
          six[k] = static_cast<int>(t);
          p.six_jet.jet_torque_B[k] = tau;
          min_on = std::max(min_on, sc.thrusters[t].min_on_time_s);
        }
      }
      if (six[k] < 0) {
        throw config::ConfigError(where + "sequence six_jet needs a thruster with torque along " +
                                  std::string(k % 2 ? "-" : "+") + "xyz"[k / 2]);
      }
    }
    p.six_jet.stop_momentum_Nms = n.adcs.stop_momentum_Nms;
    p.six_jet.pulse = {p.period_s, std::max(min_on, kValveResolution_s), kValveResolution_s, p.period_s};
    // The single-jet laws stay unused in this sequence; give them the -x jet so their
    // parameter checks see a real valve.
    p.firing.jet_torque_B = p.six_jet.jet_torque_B[1];
    p.firing.stop_momentum_Nms = n.adcs.stop_momentum_Nms;
    p.firing.pulse = p.six_jet.pulse;
  } else {
    if (sc.thrusters.empty()) throw config::ConfigError(where + "needs a thruster (the single jet)");
    single = 0;
    const auto& jet = sc.thrusters[0];
    p.firing.jet_torque_B = jet.torque_B_Nm(sc.com_B_m);
    p.firing.gain_per_s = n.adcs.jet_gain_per_s;
    p.firing.stop_momentum_Nms = n.adcs.stop_momentum_Nms;
    p.firing.pulse = {p.period_s, std::max(jet.min_on_time_s, kValveResolution_s), kValveResolution_s, p.period_s};
    p.six_jet.pulse = p.firing.pulse;
  }
  try {
    return std::make_unique<ZhangHaoLaw>(p, six, single, n.adcs, s.target_q_BN);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(where + e.what());
  }
}

/// Seed 000: PID + feedforward (eq. 13) on all 7 DOF of the three-body satellite, tracking the
/// Fig. 2 slews. The body torque is realised by the reaction wheels (each wheel's motor torque
/// is minus the body torque along its axis, least squares over the wheel set), the gimbal
/// torques by the gimbal motors.
class GouLiLaw final : public ControlLaw {
 public:
  GouLiLaw(const gou_li::ThreeBodyModel& model, const gou_li::PidFeedforwardConfig& cfg,
           gou_li::CommandGenerator command, std::array<int, 4> joint_of_dof,
           Eigen::MatrixXd wheel_allocation, double period_s)
      : law_(model, cfg), command_(std::move(command)), joint_of_dof_(joint_of_dof),
        allocation_(std::move(wheel_allocation)), tau_w_(allocation_.rows()), period_s_(period_s) {}
  [[nodiscard]] LawNeeds needs() const noexcept override { return {true, false, true}; }
  void step(const AdcsInput& in, AdcsOutput& out) noexcept override {
    if (!in.omega_valid || !in.q_valid || !in.joints_valid) return;
    gou_li::GeneralizedSetpoint cmd;
    command_.sample(static_cast<double>(in.t_ns) * 1e-9, cmd);
    gou_li::GeneralizedMeasurement meas;
    // Body angles: the rotation vector of q_BN, the paper's small attitude angles.
    const Eigen::AngleAxisd aa(in.q_BN);
    meas.q_rad.head<3>() = aa.angle() * aa.axis();
    meas.qd_rad_s.head<3>() = in.omega_BN_B;
    for (std::size_t d = 0; d < 4; ++d) {
      const auto j = static_cast<std::size_t>(joint_of_dof_[d]);
      meas.q_rad[static_cast<Eigen::Index>(3 + d)] = in.joint_angle_rad[j];
      meas.qd_rad_s[static_cast<Eigen::Index>(3 + d)] = in.joint_rate_rad_s[j];
    }
    const auto o = law_.update(state_, cmd, meas, period_s_);
    if (o.status != gou_li::ControlStatus::kOk) {
      ++bad_;
      return;
    }
    tau_w_.noalias() = allocation_ * o.torque_body_B_Nm();  // sized at set-up: no heap here
    for (Eigen::Index i = 0; i < tau_w_.size(); ++i) out.wheel_torque_Nm[static_cast<std::size_t>(i)] = tau_w_[i];
    const Eigen::Vector4d g = o.gimbal_torque_Nm();
    for (std::size_t d = 0; d < 4; ++d) out.joint_torque_Nm[static_cast<std::size_t>(joint_of_dof_[d])] = g[static_cast<Eigen::Index>(d)];
  }
  [[nodiscard]] std::string_view mode() const noexcept override { return "tracking"; }

 private:
  gou_li::PidFeedforwardLaw law_;
  gou_li::PidFeedforwardState state_;
  gou_li::CommandGenerator command_;
  std::array<int, 4> joint_of_dof_;
  Eigen::MatrixXd allocation_;
  Eigen::VectorXd tau_w_;  ///< wheel torques of the tick, one per wheel
  double period_s_;
  uint64_t bad_ = 0;
};

std::unique_ptr<ControlLaw> make_gou_li(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  const std::string where = s.file.string() + ": adcs law gou_li: ";
  const int ax = sc.appendage_index("antenna_x"), az = sc.appendage_index("antenna_z");
  if (ax < 0 || az < 0) throw config::ConfigError(where + "needs appendages antenna_x and antenna_z");
  std::array<int, 4> joint_of_dof{};
  const char* names[4] = {"alpha_x", "beta_x", "alpha_z", "beta_z"};
  for (std::size_t d = 0; d < 4; ++d) {
    joint_of_dof[d] = sc.joint_index(names[d]);
    if (joint_of_dof[d] < 0) throw config::ConfigError(where + "needs a joint named " + names[d]);
  }
  if (sc.wheels.empty()) throw config::ConfigError(where + "needs reaction wheels for the body torque");
  gou_li::ThreeBodyParams p;
  p.body = {sc.mass_kg, sc.com_B_m, sc.inertia_B_kg_m2};
  const auto& a = sc.appendages[static_cast<std::size_t>(ax)];
  const auto& z = sc.appendages[static_cast<std::size_t>(az)];
  p.antenna_x = {a.mass_kg, a.com_m, a.inertia_kg_m2};
  p.antenna_z = {z.mass_kg, z.com_m, z.inertia_kg_m2};
  p.r_PxO_B_m = a.mount_m;
  p.r_PzO_B_m = z.mount_m;
  p.dcm_B_Ax0 = a.mount_dcm_PM;
  p.dcm_B_Az0 = z.mount_dcm_PM;
  try {
    const gou_li::ThreeBodyModel model(p);
    gou_li::GainDesign design;
    design.body_bandwidth_rad_s = n.adcs.body_bandwidth_rad_s;
    design.antenna_bandwidth_rad_s = n.adcs.antenna_bandwidth_rad_s;
    design.body_torque_limit_Nm = sc.wheels.front().max_torque_Nm;
    double gimbal_limit = 1e9;
    for (int j : joint_of_dof) {
      gimbal_limit = std::min(gimbal_limit, [&] {
        for (const auto& ap : sc.appendages) {
          for (std::size_t k = 0; k < ap.joints.size(); ++k) {
            if (static_cast<int>(ap.first_joint + k) == j) return ap.joints[k].max_torque_Nm;
          }
        }
        return 1e9;
      }());
    }
    design.gimbal_torque_limit_Nm = gimbal_limit;
    gou_li::PidFeedforwardConfig cfg;
    const auto model_kind = n.adcs.feedforward_model == "full" ? gou_li::InertiaModel::kFull
                                                               : gou_li::InertiaModel::kSimplified;
    cfg.axes = gou_li::design_gains(gou_li::nominal_axis_inertia(model, gou_li::Vector7d::Zero(), model_kind), design);
    cfg.feedforward = n.adcs.feedforward == "off"        ? gou_li::Feedforward::kOff
                      : n.adcs.feedforward == "diagonal" ? gou_li::Feedforward::kDiagonal
                                                         : gou_li::Feedforward::kFull;
    cfg.feedforward_model = model_kind;
    // Wheels: sum_i tau_i a_i = -tau_B (the body feels minus the motor torque), least squares.
    Eigen::MatrixXd A(3, static_cast<Eigen::Index>(sc.wheels.size()));
    for (std::size_t i = 0; i < sc.wheels.size(); ++i) A.col(static_cast<Eigen::Index>(i)) = sc.wheels[i].axis_B;
    const Eigen::MatrixXd alloc = -A.completeOrthogonalDecomposition().pseudoInverse();
    return std::make_unique<GouLiLaw>(model, cfg, make_gou_li_command(s, n.adcs),
                                      joint_of_dof, alloc,
                                      static_cast<double>(s.time.control_period_ns) * 1e-9);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(where + e.what());
  }
}

}  // namespace

gou_li::CommandGenerator make_gou_li_command(const config::Scenario& s, const config::AdcsParams& a) {
  if (a.command.empty()) return gou_li::CommandGenerator(gou_li::paper_section3_command());
  std::array<gou_li::SlewParams, 7> axes{};
  for (auto& x : axes) x.total_angle_rad = 0.0;  // unlisted DOFs hold zero
  try {
    for (const auto& c : a.command) {
      gou_li::SlewParams p;
      p.start_time_s = c.start_time_s;
      p.start_angle_rad = c.start_angle_rad;
      p.total_angle_rad = c.total_angle_rad;
      p.max_rate_rad_s = c.max_rate_rad_s;
      p.accel_rad_s2 = c.accel_rad_s2;
      p.corner_time_s = c.corner_time_s;
      if (c.shape == "without_cruise") p = gou_li::without_cruise(p);
      if (c.shape == "triangular") p = gou_li::triangular(p);
      axes[static_cast<std::size_t>(c.dof_index)] = p;
    }
    return gou_li::CommandGenerator(axes);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(s.file.string() + ": adcs.command: " + e.what());
  }
}

std::unique_ptr<ControlLaw> make_law(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  if (n.adcs.law == "two_wheel_damping") {
    std::vector<DampingWheel> wheels;
    for (std::size_t i = 0; i < sc.wheels.size(); ++i) {
      wheels.push_back({sc.wheels[i].axis_B, n.adcs.damping_gain[i], sc.wheels[i].max_torque_Nm});
    }
    return std::make_unique<TwoWheelDampingLaw>(std::move(wheels));
  }
  if (n.adcs.law == "zhang_hao") return make_zhang_hao(s, n);
  if (n.adcs.law == "gou_li") return make_gou_li(s, n);
  throw config::ConfigError(s.file.string() + ": unknown control law '" + n.adcs.law + "'");
}

}  // namespace hil::adcs
