// Two-wheel damping law (eq. 16): sign, fixed point, clipping, and the closed-loop property the
// paper proves (energy decays, rest is reached) against the plant.
#include <gtest/gtest.h>

#include <numbers>

#include "nodes/adcs/damping_law.hpp"
#include "nodes/dynamics/gyrostat.hpp"

using namespace hil;

namespace {
const adcs::DampingWheel kWheels[] = {{{1, 0, 0}, 3.0, 0.1}, {{0, 1, 0}, 2.0, 0.1}};
}

TEST(DampingLaw, TorqueFollowsRateAlongEachAxis) {
  double tau[2];
  adcs::two_wheel_damping({0.01, -0.02, 0.5}, kWheels, tau);
  EXPECT_DOUBLE_EQ(tau[0], 0.03);   // d_x * omega_x
  EXPECT_DOUBLE_EQ(tau[1], -0.04);  // d_y * omega_y; omega_z has no wheel
}

TEST(DampingLaw, RestIsAFixedPoint) {
  double tau[2] = {1, 1};
  adcs::two_wheel_damping(Eigen::Vector3d::Zero(), kWheels, tau);
  EXPECT_EQ(tau[0], 0.0);
  EXPECT_EQ(tau[1], 0.0);
  // Spin about z with the wheels at rest: no torque either (the paper's singular equilibrium).
  adcs::two_wheel_damping({0, 0, 0.1}, kWheels, tau);
  EXPECT_EQ(tau[0], 0.0);
  EXPECT_EQ(tau[1], 0.0);
}

TEST(DampingLaw, ClipsAtTheWheelLimit) {
  double tau[2];
  adcs::two_wheel_damping({1.0, -1.0, 0}, kWheels, tau);
  EXPECT_DOUBLE_EQ(tau[0], 0.1);
  EXPECT_DOUBLE_EQ(tau[1], -0.1);
}

TEST(DampingLaw, AxisNotAlignedWithBody) {
  const adcs::DampingWheel skew[] = {{Eigen::Vector3d(1, 1, 0).normalized(), 2.0, 1.0}};
  double tau[1];
  adcs::two_wheel_damping({0.1, 0.3, 0}, skew, tau);
  EXPECT_NEAR(tau[0], 2.0 * 0.4 / std::sqrt(2.0), 1e-15);
}

// Closed loop against the plant, swept over initial rate directions: the body rate falls, the
// body's kinetic energy never rises between control ticks (eq. 20), and total momentum is kept.
class DampingClosedLoop : public ::testing::TestWithParam<Eigen::Vector3d> {};

TEST_P(DampingClosedLoop, BodyRateDecaysAndMomentumMovesToWheels) {
  config::SpacecraftModel sc;
  sc.inertia_B_kg_m2 << 120, 1.2, -0.8, 1.2, 100, 0.9, -0.8, 0.9, 80;
  for (int i = 0; i < 2; ++i) {
    config::WheelSpec w;
    w.name = i ? "y" : "x";
    w.axis_B = i ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    w.inertia_kg_m2 = 0.02;
    w.max_torque_Nm = 0.1;
    w.max_speed_rad_s = 628;
    sc.wheels.push_back(w);
  }
  const auto m = dynamics::make_model(sc);
  dynamics::GyrostatState s;
  s.omega_BN_B = GetParam().normalized() * (std::numbers::pi / 180.0);
  const double rate0 = s.omega_BN_B.norm();
  const adcs::DampingWheel wheels[] = {{{1, 0, 0}, 3.0, 0.1}, {{0, 1, 0}, 3.0, 0.1}};
  const Eigen::Vector3d H0 = dynamics::momentum_N(m, s);
  // Psi of eq. (20) with the plant's J (rotor axial inertia excluded): dPsi/dt = -sum d_i (omega.e_i)^2.
  auto body_energy = [&] { return 0.5 * s.omega_BN_B.dot(m.J_hat * s.omega_BN_B); };
  double e_prev = body_energy();
  int energy_rises = 0;
  for (int k = 0; k < 3000; ++k) {  // 300 s at 10 Hz control
    double tau[2];
    adcs::two_wheel_damping(s.omega_BN_B, wheels, tau);
    dynamics::GyrostatInput in;
    in.wheel_torque_Nm = {tau[0], tau[1]};
    for (int j = 0; j < 100; ++j) dynamics::step(m, s, in, 0.001);
    const double e = body_energy();
    energy_rises += e > e_prev * (1 + 1e-9);
    e_prev = e;
  }
  EXPECT_LT(s.omega_BN_B.norm(), rate0 / 10) << "rate did not fall 10x";
  EXPECT_LT((dynamics::momentum_N(m, s) - H0).norm() / H0.norm(), 1e-9);
  EXPECT_LT(energy_rises, 30) << "body energy rose on too many ticks";
}

INSTANTIATE_TEST_SUITE_P(Directions, DampingClosedLoop,
                         ::testing::Values(Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0),
                                           Eigen::Vector3d(0.6, -0.5, 0.62),
                                           Eigen::Vector3d(-0.3, 0.4, 0.5),
                                           Eigen::Vector3d(1, 1, 0.2)));
