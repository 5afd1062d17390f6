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

/// Seed 001's single jet and its redundant twin, if the spacecraft has one: a later thruster
/// with the same torque and minimum on-time, normally on another valve bank (its own latch
/// valve). The law fires the prime jet while the FDIR lets it, else the twin (the same torque:
/// the sequence does not notice), else nothing.
struct SingleJet {
  int prime = -1;
  int backup = -1;
  [[nodiscard]] int pick(const AdcsInput& in) const noexcept {
    if (prime >= 0 && in.jet_available[static_cast<std::size_t>(prime)]) return prime;
    if (backup >= 0 && in.jet_available[static_cast<std::size_t>(backup)]) return backup;
    return -1;
  }
};

int backup_jet(const config::SpacecraftModel& sc, int prime) {
  if (prime < 0) return -1;
  const auto pi = static_cast<std::size_t>(prime);
  for (std::size_t i = pi + 1; i < sc.thrusters.size() && i < msg::kMaxThrusters; ++i) {
    if (sc.same_torque(pi, i) && sc.thrusters[i].min_on_time_s == sc.thrusters[pi].min_on_time_s) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

/// Seed 001's mode logic (zhang_hao::ZhangHaoController) on a spacecraft with two wheels and
/// one jet, or six jets for the baseline. Wheel momenta come from the wheels' reported speeds.
class ZhangHaoLaw final : public ControlLaw {
 public:
  ZhangHaoLaw(const zhang_hao::ZhangHaoParams& p,
              std::array<SingleJet, zhang_hao::kSixJets> six_jets, SingleJet single_jet,
              const config::AdcsParams& a, std::optional<Eigen::Quaterniond> target)
      : c_(p), six_jets_(six_jets), single_jet_(single_jet), sequence_(a.sequence),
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
    std::array<int, zhang_hao::kSixJets> six{};  // each slot's jet: the prime, its twin, or none
    for (std::size_t k = 0; k < zhang_hao::kSixJets; ++k) {
      six[k] = six_jets_[k].pick(in);
      z.six_jet_available[k] = six[k] >= 0;
    }
    const auto o = c_.step(z);
    out.wheel_torque_Nm[0] = o.wheel_torque_Nm[0];
    out.wheel_torque_Nm[1] = o.wheel_torque_Nm[1];
    if (const int j = single_jet_.pick(in); j >= 0) out.jet_on_time_s[static_cast<std::size_t>(j)] = o.jet_on_time_s;
    for (std::size_t k = 0; k < zhang_hao::kSixJets; ++k) {
      if (six[k] >= 0) out.jet_on_time_s[static_cast<std::size_t>(six[k])] = o.six_jet_on_time_s[k];
    }
  }
  [[nodiscard]] std::string_view mode() const noexcept override { return zhang_hao::to_string(c_.mode()); }

 private:
  zhang_hao::ZhangHaoController c_;
  std::array<SingleJet, zhang_hao::kSixJets> six_jets_;  // prime -1 outside the six_jet sequence
  SingleJet single_jet_;
  std::string sequence_;
  std::optional<Eigen::Quaterniond> target_;
  bool started_ = false;
};

/// Seed 001's parameters for the wheel pair (w0, w1) of the spacecraft. The body inertia is the
/// spacecraft's less the pair's axial rotor inertias: any other wheel is counted rigid with
/// the body (as a seized or stopped rotor is).
zhang_hao::ZhangHaoParams zhang_hao_params(const config::Scenario& s, const config::NodeEntry& n,
                                           std::array<std::size_t, 2> pair, int& single,
                                           std::array<int, zhang_hao::kSixJets>& six, const std::string& where) {
  const auto& sc = s.spacecraft;
  zhang_hao::ZhangHaoParams p;
  p.body.J_B_kg_m2 = sc.inertia_B_kg_m2;
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& w = sc.wheels[pair[i]];
    p.body.wheel_axis_B[i] = w.axis_B;
    p.body.wheel_max_torque_Nm[i] = w.max_torque_Nm;
    p.body.J_B_kg_m2 -= w.inertia_kg_m2 * w.axis_B * w.axis_B.transpose();
    p.damping_gain_Nms_per_rad[i] = n.adcs.damping_gain[pair[i]];
  }
  p.period_s = static_cast<double>(s.time.control_period_ns) * 1e-9;
  constexpr double kValveResolution_s = 100e-6;  // the valve PDO's on-time step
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
        if (six[k] < 0 && tau.normalized().dot(dirs[k]) > 0.999) {  // the first; a later twin backs it up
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
  return p;
}

std::unique_ptr<ControlLaw> make_zhang_hao(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  const std::string where = s.file.string() + ": adcs law zhang_hao: ";
  if (sc.wheels.size() != 2) {
    throw config::ConfigError(where + "needs a spacecraft with exactly two wheels (it has " +
                              std::to_string(sc.wheels.size()) + ")");
  }
  int single = -1;
  std::array<int, zhang_hao::kSixJets> six{};
  const auto p = zhang_hao_params(s, n, {0, 1}, single, six, where);
  try {
    std::array<SingleJet, zhang_hao::kSixJets> six_jets{};
    for (std::size_t k = 0; k < zhang_hao::kSixJets; ++k) six_jets[k] = {six[k], backup_jet(sc, six[k])};
    return std::make_unique<ZhangHaoLaw>(p, six_jets, SingleJet{single, backup_jet(sc, single)}, n.adcs, s.target_q_BN);
  } catch (const std::invalid_argument& e) {
    throw config::ConfigError(where + e.what());
  }
}

/// FDIR reconfiguration of the wheels (law `fdir`). Uses every wheel the flight software's
/// wheel FDIR says is available (AdcsInput::wheel_available):
/// - three_axis_damping: eq. (16) of seed 001 on each available wheel, while they span the
///   three axes (four wheels, or three after a loss): each wheel's torque is proportional to
///   the body rate along its axis, so the wheels take the body's momentum on all axes;
/// - when only the configured coplanar pair is left: seed 001's underactuated sequence
///   (two-wheel damping, jet alignment, jet firing, hold) on that pair and the single jet,
///   which also removes the momentum the failed wheels left in the body;
/// - safe when neither holds (fewer wheels, or two that are not the pair): every actuator
///   off, and it stays there. Reconfiguration only goes down: a wheel that comes back after
///   the underactuated mode started is not taken back.
class FdirLaw final : public ControlLaw {
 public:
  FdirLaw(std::vector<DampingWheel> wheels, const zhang_hao::ZhangHaoParams& p, std::array<std::size_t, 2> pair,
          SingleJet single_jet)
      : wheels_(std::move(wheels)), active_(wheels_.size()), c_(p), pair_(pair), single_jet_(single_jet) {}
  [[nodiscard]] LawNeeds needs() const noexcept override { return {true, true, false}; }
  void step(const AdcsInput& in, AdcsOutput& out) noexcept override {
    const double t = static_cast<double>(in.t_ns) * 1e-9;
    if (stage_ == Stage::three_axis && !spans_three_axes(in)) {
      const bool pair_left = in.wheel_available[pair_[0]] && in.wheel_available[pair_[1]];
      stage_ = pair_left ? Stage::underactuated : Stage::safe;
      if (pair_left) c_.start_underactuated(t);
    } else if (stage_ == Stage::underactuated && !(in.wheel_available[pair_[0]] && in.wheel_available[pair_[1]])) {
      stage_ = Stage::safe;
    }
    if (!in.omega_valid || stage_ == Stage::safe) return;
    if (stage_ == Stage::three_axis) {
      std::size_t k = 0;
      for (std::size_t i = 0; i < wheels_.size(); ++i) {
        if (in.wheel_available[i]) active_[k++] = wheels_[i];
      }
      std::array<double, msg::kMaxWheels> tau{};
      two_wheel_damping(in.omega_BN_B, std::span<const DampingWheel>(active_.data(), k), std::span<double>(tau.data(), k));
      k = 0;
      for (std::size_t i = 0; i < wheels_.size(); ++i) {
        if (in.wheel_available[i]) out.wheel_torque_Nm[i] = tau[k++];
      }
      return;
    }
    zhang_hao::ZhangHaoInputs z;
    z.t_s = t;
    z.omega_BN_B = in.omega_BN_B;
    z.q_BN = in.q_BN;
    for (std::size_t i = 0; i < 2; ++i) z.wheel_h_Nms[i] = in.wheel_speed_valid ? in.wheel_h_Nms[pair_[i]] : 0.0;
    const auto o = c_.step(z);
    out.wheel_torque_Nm[pair_[0]] = o.wheel_torque_Nm[0];
    out.wheel_torque_Nm[pair_[1]] = o.wheel_torque_Nm[1];
    if (const int j = single_jet_.pick(in); j >= 0) out.jet_on_time_s[static_cast<std::size_t>(j)] = o.jet_on_time_s;
  }
  [[nodiscard]] std::string_view mode() const noexcept override {
    if (stage_ == Stage::three_axis) return "three_axis_damping";
    if (stage_ == Stage::safe) return "safe";
    return zhang_hao::to_string(c_.mode());
  }

 private:
  enum class Stage : uint8_t { three_axis, underactuated, safe };
  [[nodiscard]] bool spans_three_axes(const AdcsInput& in) const noexcept {
    Eigen::Matrix3d g = Eigen::Matrix3d::Zero();  // sum of e_i e_i^T over the available wheels
    for (std::size_t i = 0; i < wheels_.size(); ++i) {
      if (in.wheel_available[i]) g.noalias() += wheels_[i].axis_B * wheels_[i].axis_B.transpose();
    }
    return g.determinant() > 1e-6;
  }
  std::vector<DampingWheel> wheels_;
  std::vector<DampingWheel> active_;  ///< scratch, sized at set-up
  zhang_hao::ZhangHaoController c_;
  std::array<std::size_t, 2> pair_;
  SingleJet single_jet_;
  Stage stage_ = Stage::three_axis;
};

std::unique_ptr<ControlLaw> make_fdir(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  const std::string where = s.file.string() + ": adcs law fdir: ";
  const std::array<std::size_t, 2> pair{static_cast<std::size_t>(n.adcs.underactuated_wheels[0]),
                                        static_cast<std::size_t>(n.adcs.underactuated_wheels[1])};
  if (sc.wheels.size() < 3) throw config::ConfigError(where + "needs three wheels or more (it reconfigures down to two)");
  const Eigen::Vector3d a0 = sc.wheels[pair[0]].axis_B, a1 = sc.wheels[pair[1]].axis_B;
  if (a0.cross(a1).norm() < 0.1) {
    throw config::ConfigError(where + "underactuated_wheels " + sc.wheels[pair[0]].name + " and " +
                              sc.wheels[pair[1]].name + " are (nearly) parallel: they span no plane");
  }
  config::NodeEntry single_jet = n;
  single_jet.adcs.sequence = "underactuated";
  int single = -1;
  std::array<int, zhang_hao::kSixJets> six{};
  const auto p = zhang_hao_params(s, single_jet, pair, single, six, where);
  std::vector<DampingWheel> wheels;
  for (std::size_t i = 0; i < sc.wheels.size(); ++i) {
    wheels.push_back({sc.wheels[i].axis_B, n.adcs.damping_gain[i], sc.wheels[i].max_torque_Nm});
  }
  try {
    return std::make_unique<FdirLaw>(std::move(wheels), p, pair, SingleJet{single, backup_jet(sc, single)});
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
    command_ok_ = false;  // no joint command this tick unless the law runs to the end
    if (!in.omega_valid || !in.q_valid || !in.joints_valid) return;
    gou_li::GeneralizedSetpoint cmd;
    command_.sample(static_cast<double>(in.t_ns) * 1e-9, cmd);
    gou_li::GeneralizedMeasurement meas;
    // FDIR: an antenna with a joint the FDIR took away (a jammed or failed gimbal) stops
    // tracking: both its axes are held where they were when it happened, its lost joint gets
    // no torque, and the body law stops feeding forward a slew that no longer happens.
    for (std::size_t a = 0; a < 2; ++a) {
      const auto j0 = static_cast<std::size_t>(joint_of_dof_[2 * a]), j1 = static_cast<std::size_t>(joint_of_dof_[2 * a + 1]);
      if (!held_[a] && !(in.joint_available[j0] && in.joint_available[j1])) {
        held_[a] = true;
        hold_rad_[2 * a] = in.joint_angle_rad[j0];
        hold_rad_[2 * a + 1] = in.joint_angle_rad[j1];
      }
      if (!held_[a]) continue;
      for (std::size_t k = 0; k < 2; ++k) {
        const auto dof = static_cast<Eigen::Index>(3 + 2 * a + k);
        cmd.q_rad[dof] = hold_rad_[2 * a + k];
        cmd.qd_rad_s[dof] = 0.0;
        cmd.qdd_rad_s2[dof] = 0.0;
      }
    }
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
    for (std::size_t d = 0; d < 4; ++d) {
      command_rad_[static_cast<std::size_t>(joint_of_dof_[d])] = cmd.q_rad[static_cast<Eigen::Index>(3 + d)];
    }
    command_ok_ = true;
    tau_w_.noalias() = allocation_ * o.torque_body_B_Nm();  // sized at set-up: no heap here
    for (Eigen::Index i = 0; i < tau_w_.size(); ++i) out.wheel_torque_Nm[static_cast<std::size_t>(i)] = tau_w_[i];
    const Eigen::Vector4d g = o.gimbal_torque_Nm();
    for (std::size_t d = 0; d < 4; ++d) {
      const auto j = static_cast<std::size_t>(joint_of_dof_[d]);
      out.joint_torque_Nm[j] = in.joint_available[j] ? g[static_cast<Eigen::Index>(d)] : 0.0;
    }
  }
  [[nodiscard]] bool joint_command(std::array<double, msg::kMaxJoints>& angle_rad) const noexcept override {
    if (!command_ok_) return false;
    angle_rad = command_rad_;
    return true;
  }
  [[nodiscard]] std::string_view mode() const noexcept override {
    return held_[0] && held_[1] ? "tracking_stopped" : held_[0] ? "tracking_z_only" : held_[1] ? "tracking_x_only" : "tracking";
  }

 private:
  gou_li::PidFeedforwardLaw law_;
  gou_li::PidFeedforwardState state_;
  gou_li::CommandGenerator command_;
  std::array<int, 4> joint_of_dof_;
  Eigen::MatrixXd allocation_;
  Eigen::VectorXd tau_w_;  ///< wheel torques of the tick, one per wheel
  double period_s_;
  uint64_t bad_ = 0;
  std::array<bool, 2> held_{};        ///< antenna x, antenna z stopped by the FDIR
  std::array<double, 4> hold_rad_{};  ///< their held joint angles, by DOF 3..6
  std::array<double, msg::kMaxJoints> command_rad_{};  ///< commanded angle of the last step, by joint
  bool command_ok_ = false;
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
  if (n.adcs.law == "fdir") return make_fdir(s, n);
  if (n.adcs.law == "gou_li") return make_gou_li(s, n);
  throw config::ConfigError(s.file.string() + ": unknown control law '" + n.adcs.law + "'");
}

}  // namespace hil::adcs
