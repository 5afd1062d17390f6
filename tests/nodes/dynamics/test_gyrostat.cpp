// Gyrostat plant: conservation laws, the quaternion convention, and agreement with closed-form
// solutions. Error bounds are stated with each test.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "nodes/dynamics/gyrostat.hpp"

using namespace hil;

namespace {

config::SpacecraftModel two_wheel() {
  config::SpacecraftModel sc;
  sc.name = "t";
  sc.mass_kg = 200;
  sc.inertia_B_kg_m2 << 120, 1.2, -0.8, 1.2, 100, 0.9, -0.8, 0.9, 80;
  config::WheelSpec w;
  w.inertia_kg_m2 = 0.02;
  w.max_torque_Nm = 0.1;
  w.max_speed_rad_s = 628;
  w.name = "x";
  w.axis_B = {1, 0, 0};
  sc.wheels.push_back(w);
  w.name = "y";
  w.axis_B = {0, 1, 0};
  sc.wheels.push_back(w);
  return sc;
}

}  // namespace

// Eigen's quaternion-to-matrix direction pinned to the README convention: q_BN rotates body
// components into inertial ones, v_N = R(q_BN) v_B, and dq/dt = 1/2 q (x) (0, omega_B).
TEST(Gyrostat, QuaternionConventionIsBodyToInertial) {
  const double a = 0.3;
  const Eigen::Quaterniond q_BN(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()));
  // Body x axis, seen from N, is turned by +a about z.
  const Eigen::Vector3d x_N = q_BN * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(x_N.x(), std::cos(a), 1e-15);
  EXPECT_NEAR(x_N.y(), std::sin(a), 1e-15);
  EXPECT_TRUE(q_BN.toRotationMatrix().isApprox(q_BN._transformVector(Eigen::Vector3d::UnitX()) *
                                                   Eigen::RowVector3d::UnitX() +
                                               q_BN._transformVector(Eigen::Vector3d::UnitY()) *
                                                   Eigen::RowVector3d::UnitY() +
                                               q_BN._transformVector(Eigen::Vector3d::UnitZ()) *
                                                   Eigen::RowVector3d::UnitZ()));

  // Integrating a constant body rate about z for t seconds gives the rotation omega t about z.
  config::SpacecraftModel sc;
  sc.inertia_B_kg_m2 = Eigen::Vector3d(10, 10, 10).asDiagonal();
  const auto m = dynamics::make_model(sc);
  dynamics::GyrostatState s;
  s.omega_BN_B = {0, 0, 0.1};
  for (int i = 0; i < 3000; ++i) dynamics::step(m, s, {}, 0.001);
  const Eigen::Quaterniond expect(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(s.q_BN.angularDistance(expect), 1e-12);
}

// Torque-free with the motors exchanging momentum: H_N conserved (internal torques), energy
// changes only by the motor work. Bound: 1e-11 relative over 1000 s at dt = 1 ms (RK4 error is
// far smaller; the bound leaves room for round-off accumulation).
TEST(Gyrostat, MomentumConservedUnderInternalTorques) {
  const auto m = dynamics::make_model(two_wheel());
  dynamics::GyrostatState s;
  s.omega_BN_B = Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * (std::numbers::pi / 180.0);
  s.h = {0.6, 0.8};
  const Eigen::Vector3d H0 = dynamics::momentum_N(m, s);
  double max_drift = 0;
  for (int k = 0; k < 1'000'000; ++k) {
    dynamics::GyrostatInput in;
    in.wheel_torque_Nm[0] = 0.05 * std::sin(1e-3 * k);
    in.wheel_torque_Nm[1] = -0.03 * std::cos(2e-3 * k);
    dynamics::step(m, s, in, 0.001);
    if (k % 1000 == 0) max_drift = std::max(max_drift, (dynamics::momentum_N(m, s) - H0).norm() / H0.norm());
  }
  EXPECT_LT(max_drift, 1e-11);
}

// Without motor torque the rotational kinetic energy is conserved too. Bound 1e-10 relative.
TEST(Gyrostat, EnergyConservedTorqueFree) {
  const auto m = dynamics::make_model(two_wheel());
  dynamics::GyrostatState s;
  s.omega_BN_B = {0.05, -0.03, 0.04};
  s.h = {1.0, -2.0};
  const double E0 = dynamics::kinetic_energy(m, s);
  for (int k = 0; k < 200'000; ++k) dynamics::step(m, s, {}, 0.001);
  EXPECT_LT(std::abs(dynamics::kinetic_energy(m, s) - E0) / E0, 1e-10);
}

// Single axis: J_hat domega/dt = -tau, dh/dt = tau, closed form. Bound 1e-12.
TEST(Gyrostat, SingleAxisMatchesClosedForm) {
  config::SpacecraftModel sc;
  sc.inertia_B_kg_m2 = Eigen::Vector3d(50, 50, 50).asDiagonal();
  config::WheelSpec w;
  w.name = "z";
  w.axis_B = {0, 0, 1};
  w.inertia_kg_m2 = 0.05;
  sc.wheels.push_back(w);
  const auto m = dynamics::make_model(sc);
  dynamics::GyrostatState s;
  dynamics::GyrostatInput in;
  in.wheel_torque_Nm[0] = 0.01;
  for (int k = 0; k < 10'000; ++k) dynamics::step(m, s, in, 0.001);
  const double t = 10.0;
  EXPECT_NEAR(s.omega_BN_B.z(), -0.01 * t / (50 - 0.05), 1e-12);
  EXPECT_NEAR(s.h[0], 0.01 * t, 1e-12);
  EXPECT_NEAR(dynamics::wheel_speed(m, s, 0), s.h[0] / 0.05 - s.omega_BN_B.z(), 1e-12);
}

// Body momentum plus rotor momentum relative to the body is the total.
TEST(Gyrostat, MomentumSplitsIntoBodyAndRotors) {
  const auto m = dynamics::make_model(two_wheel());
  dynamics::GyrostatState s;
  s.omega_BN_B = {0.01, 0.02, -0.03};
  s.h = {0.3, -0.4};
  Eigen::Vector3d rotors = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 2; ++i) rotors += m.rotor_inertia[i] * dynamics::wheel_speed(m, s, i) * m.axis_B[i];
  EXPECT_LT((dynamics::body_momentum_B(m, s) + rotors - dynamics::momentum_B(m, s)).norm(), 1e-15);
  EXPECT_NEAR(dynamics::wheel_momentum_for_speed(m, s.omega_BN_B, 1, dynamics::wheel_speed(m, s, 1)), -0.4, 1e-15);
}

// Same inputs, same bits.
TEST(Gyrostat, StepIsDeterministic) {
  const auto m = dynamics::make_model(two_wheel());
  dynamics::GyrostatState a, b;
  a.omega_BN_B = b.omega_BN_B = {0.01, 0.02, 0.03};
  dynamics::GyrostatInput in;
  in.wheel_torque_Nm = {0.01, -0.02};
  for (int k = 0; k < 1000; ++k) {
    dynamics::step(m, a, in, 0.001);
    dynamics::step(m, b, in, 0.001);
  }
  EXPECT_EQ(std::memcmp(a.omega_BN_B.data(), b.omega_BN_B.data(), sizeof(double) * 3), 0);
  EXPECT_EQ(std::memcmp(a.q_BN.coeffs().data(), b.q_BN.coeffs().data(), sizeof(double) * 4), 0);
}
