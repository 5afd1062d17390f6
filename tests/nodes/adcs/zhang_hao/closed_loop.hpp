#pragma once
// Closed-loop harness for the seed-001 laws: the hil::dynamics gyrostat (rigid body + two
// wheels, RK4) with each jet modelled as an external body torque held for its on-time at the
// start of the control period. Perfect state knowledge (the estimate is the truth).
//
// Two spacecraft:
//  - kTestSpacecraft: ~500 kg, inertia a few hundred kg m^2 with small products of inertia,
//    wheels 0.2 N m / 20 N m s (0.05 kg m^2 at 400 rad/s) on x and y, one 2 N thruster on +y at
//    1 m firing along -z: torque (0, 1, 0) x (0, 0, -2) = (-2, 0, 0) N m, along -x as in the
//    paper. A fast valve: 0.4 ms minimum pulse, 0.1 ms resolution, so the minimum impulse bit
//    (8e-4 N m s) is below the 1e-3 N m s residual the paper reports.
//  - kPaperSizedSpacecraft: the numbers of config/spacecraft/zhang_hao_two_wheel_one_jet.yaml
//    (inertia ~55 kg m^2 so that 1 deg/s and 1 N m s give the paper's 1.33 N m s, 0.1 N m
//    wheels, 0.275 N m jet with a 4 ms minimum pulse).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "nodes/adcs/zhang_hao/controller.hpp"
#include "nodes/common/spacecraft.hpp"
#include "nodes/dynamics/gyrostat.hpp"

namespace hil::adcs::zhang_hao::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr double kPeriod_s = 0.1;

struct TestSpacecraft {
  const char* name;
  Eigen::Matrix3d inertia_kg_m2;  // total, rotors included
  double rotor_inertia_kg_m2;
  double wheel_max_torque_Nm;
  double jet_torque_Nm;  // along -x
  double min_on_time_s;
  double resolution_s;
  double stop_momentum_Nms;
};

inline TestSpacecraft test_spacecraft() {
  TestSpacecraft t{"test_500kg", Eigen::Matrix3d(), 0.05, 0.2, 2.0, 4e-4, 1e-4, 5e-4};
  t.inertia_kg_m2 << 320, 4, -3, 4, 290, 2, -3, 2, 250;
  return t;
}

inline TestSpacecraft paper_sized_spacecraft() {
  TestSpacecraft t{"paper_sized_250kg", Eigen::Matrix3d(), 0.01, 0.1, 0.275, 4e-3, 1e-3, 6e-4};
  t.inertia_kg_m2 << 60.0, 0.5, -0.3, 0.5, 55.0, 0.4, -0.3, 0.4, 50.0;
  return t;
}

inline config::SpacecraftModel spacecraft_model(const TestSpacecraft& t) {
  config::SpacecraftModel sc;
  sc.name = t.name;
  sc.inertia_B_kg_m2 = t.inertia_kg_m2;
  for (int i = 0; i < 2; ++i) {
    config::WheelSpec w;
    w.name = i ? "rw_y" : "rw_x";
    w.axis_B = i ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    w.inertia_kg_m2 = t.rotor_inertia_kg_m2;
    w.max_torque_Nm = t.wheel_max_torque_Nm;
    w.max_speed_rad_s = 400.0;
    sc.wheels.push_back(w);
  }
  return sc;
}

// Controller parameters for a test spacecraft: the controller's J is the plant's J_hat (rotor
// axial inertia removed), paired with absolute rotor momentum.
inline ZhangHaoParams controller_params(const TestSpacecraft& t,
                                        const dynamics::GyrostatModel& plant) {
  ZhangHaoParams p;
  p.period_s = kPeriod_s;
  p.body.J_B_kg_m2 = plant.J_hat;
  p.body.wheel_max_torque_Nm = {t.wheel_max_torque_Nm, t.wheel_max_torque_Nm};
  p.firing.jet_torque_B = Eigen::Vector3d(-t.jet_torque_Nm, 0, 0);
  p.firing.stop_momentum_Nms = t.stop_momentum_Nms;
  p.firing.pulse = {kPeriod_s, t.min_on_time_s, t.resolution_s, kPeriod_s};
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d axis = Eigen::Vector3d::Unit(static_cast<Eigen::Index>(i));
    p.six_jet.jet_torque_B[2 * i] = t.jet_torque_Nm * axis;
    p.six_jet.jet_torque_B[2 * i + 1] = -t.jet_torque_Nm * axis;
  }
  p.six_jet.stop_momentum_Nms = t.stop_momentum_Nms;
  p.six_jet.pulse = p.firing.pulse;
  return p;
}

// Plant plus bookkeeping of the jet angular impulse delivered.
class ClosedLoop {
 public:
  ClosedLoop(const TestSpacecraft& t, const ZhangHaoParams& params)
      : model_(dynamics::make_model(spacecraft_model(t))), params_(params) {}

  dynamics::GyrostatModel& model() { return model_; }
  dynamics::GyrostatState& state() { return state_; }
  [[nodiscard]] double t_s() const { return t_s_; }
  [[nodiscard]] double jet_impulse_Nms() const { return jet_impulse_Nms_; }

  [[nodiscard]] ZhangHaoInputs inputs() const {
    ZhangHaoInputs in;
    in.t_s = t_s_;
    in.omega_BN_B = state_.omega_BN_B;
    in.q_BN = state_.q_BN;
    in.wheel_h_Nms = {state_.h[0], state_.h[1]};
    return in;
  }

  // Applies one period of commands: each jet open from the period's start for its on-time.
  void apply(const ZhangHaoOutputs& out) {
    dynamics::GyrostatInput in;
    in.wheel_torque_Nm[0] = out.wheel_torque_Nm[0];
    in.wheel_torque_Nm[1] = out.wheel_torque_Nm[1];
    // Piecewise-constant jet torque: sort the on-times and integrate between switch-offs.
    std::array<double, 7> on{};
    std::array<Eigen::Vector3d, 7> tau{};
    on[0] = out.jet_on_time_s;
    tau[0] = params_.firing.jet_torque_B;
    for (std::size_t i = 0; i < kSixJets; ++i) {
      on[i + 1] = out.six_jet_on_time_s[i];
      tau[i + 1] = params_.six_jet.jet_torque_B[i];
    }
    double t = 0.0;
    while (true) {
      double next = kPeriod_s;
      Eigen::Vector3d torque = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < on.size(); ++i) {
        if (on[i] > t) {
          torque += tau[i];
          next = std::min(next, on[i]);
        }
      }
      in.tau_ext_B = torque;
      integrate(in, next - t);
      for (std::size_t i = 0; i < on.size(); ++i) {
        if (on[i] > t) jet_impulse_Nms_ += tau[i].norm() * (std::min(on[i], next) - t);
      }
      t = next;
      if (t >= kPeriod_s) break;
    }
    t_s_ += kPeriod_s;
  }

 private:
  void integrate(const dynamics::GyrostatInput& in, double dt) {
    if (dt <= 0.0) return;
    const int n = dt > 0.05 ? static_cast<int>(std::ceil(dt / 0.05)) : 1;
    for (int k = 0; k < n; ++k) dynamics::step(model_, state_, in, dt / n);
  }

  dynamics::GyrostatModel model_;
  dynamics::GyrostatState state_;
  ZhangHaoParams params_;
  double t_s_ = 0.0;
  double jet_impulse_Nms_ = 0.0;
};

// Body rate of 1 deg/s along dir, both wheels at wheel_h.
inline void set_initial_state(ClosedLoop& loop, const Eigen::Vector3d& dir, double wheel_h_Nms) {
  loop.state().omega_BN_B = dir.normalized() * kDeg;
  loop.state().h[0] = wheel_h_Nms;
  loop.state().h[1] = wheel_h_Nms;
}

}  // namespace hil::adcs::zhang_hao::test
