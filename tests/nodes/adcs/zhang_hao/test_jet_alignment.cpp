// Jet alignment with the wheels (eqs. 24-25): the fixed point (zero torque when aligned), the
// signs of the elevation and azimuth commands, the aligned predicate, the wrap latch, set-up
// errors, and closed loops of the steering law alone against the hil::dynamics gyrostat from
// the post-damping state (all momentum in the wheels, in the x-y plane) at many azimuths and
// momentum magnitudes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "nodes/adcs/zhang_hao/jet_alignment.hpp"
#include "tests/nodes/adcs/zhang_hao/closed_loop.hpp"

namespace hil::adcs::zhang_hao {
namespace {

using test::kDeg;

BodyModel body() {
  BodyModel b;
  b.J_B_kg_m2 << 320, 4, -3, 4, 290, 2, -3, 2, 250;
  b.wheel_max_torque_Nm = {0.2, 0.2};
  return b;
}

// Unit vector at azimuth a, elevation e around m = +x.
Eigen::Vector3d direction(double a, double e) {
  return Eigen::Vector3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
}

TEST(JetAlignment, ZeroTorqueWhenAligned) {
  JetAlignment law(body(), AlignmentParams{});
  EXPECT_LE((law.m_B() - Eigen::Vector3d::UnitX()).norm(), 1e-15);  // jet torque along -x
  for (double h : {5.0, 0.1, 1e-3}) {
    const AlignmentOutput o = law.step(Eigen::Vector3d::Zero(), h * Eigen::Vector3d::UnitX());
    EXPECT_EQ(o.wheel_torque_Nm[0], 0.0) << h;
    EXPECT_EQ(o.wheel_torque_Nm[1], 0.0) << h;
    EXPECT_EQ(o.omega_cmd_B.norm(), 0.0);
    EXPECT_EQ(o.misalignment_rad, 0.0);
    EXPECT_TRUE(o.aligned);
    EXPECT_EQ(o.rotation.angle_rad, 0.0);
  }
}

TEST(JetAlignment, ReportsTheEquation24Rotation) {
  JetAlignment law(body(), AlignmentParams{});
  const Eigen::Vector3d H = 3.0 * direction(1.0, 0.3);
  const AlignmentOutput o = law.step(Eigen::Vector3d::Zero(), H);
  const InPlaneRotation r = in_plane_rotation(Eigen::Vector3d::UnitX(), H);
  EXPECT_LE((o.rotation.axis_B - r.axis_B).norm(), 1e-15);
  EXPECT_EQ(o.rotation.angle_rad, r.angle_rad);
  EXPECT_NEAR(o.misalignment_rad, std::acos(H.normalized().x()), 1e-12);
  // The turn about that axis would carry m onto H: the jet's torque would then oppose H.
  EXPECT_LE((Eigen::AngleAxisd(r.angle_rad, r.axis_B) * law.m_B() - H.normalized()).norm(), 1e-12);
}

TEST(JetAlignment, ElevationCommandReducesTheTilt) {
  JetAlignment law(body(), AlignmentParams{});
  for (double e : {10 * kDeg, -10 * kDeg, 2 * kDeg}) {
    const AlignmentOutput o = law.step(Eigen::Vector3d::Zero(), 4.0 * direction(0.0, e));
    // With a = 0, n_perp = +y and de/dt = w_perp: the command turns H back toward the plane.
    EXPECT_LT(o.omega_cmd_B.y() * e, 0.0) << e;
    // Rate loop sign: the wheel torque is -k omega_cmd . e_i at zero rate (spins the wheel
    // opposite to the wanted body rate).
    EXPECT_NEAR(o.wheel_torque_Nm[1], std::clamp(-60.0 * o.omega_cmd_B.y(), -0.2, 0.2), 1e-15);
  }
}

TEST(JetAlignment, AzimuthErrorTiltsTowardTheGyroscopicDrift) {
  // In the plane at azimuth a: the command tilts H to elevation sign(a), where the drift
  // -c sin(e) moves the azimuth back toward zero.
  JetAlignment law(body(), AlignmentParams{});
  for (double a : {60 * kDeg, -60 * kDeg, 5 * kDeg, -120 * kDeg}) {
    law.reset();
    const AlignmentOutput o = law.step(Eigen::Vector3d::Zero(), 5.0 * direction(a, 0.0));
    const Eigen::Vector3d n_perp(-std::sin(a), std::cos(a), 0.0);
    EXPECT_GT(o.omega_cmd_B.dot(n_perp) * a, 0.0) << a;
    EXPECT_FALSE(o.aligned);
  }
}

TEST(JetAlignment, WrapLatchKeepsTheDirectionOfTravel) {
  JetAlignment law(body(), AlignmentParams{});
  const AlignmentOutput first = law.step(Eigen::Vector3d::Zero(), 5.0 * direction(178 * kDeg, 0));
  const Eigen::Vector3d n1(-std::sin(178 * kDeg), std::cos(178 * kDeg), 0.0);
  const double tilt1 = first.omega_cmd_B.dot(n1);
  // Across the wrap: azimuth -178 deg. Without the latch the tilt would reverse.
  const AlignmentOutput second = law.step(Eigen::Vector3d::Zero(), 5.0 * direction(-178 * kDeg, 0));
  const Eigen::Vector3d n2(-std::sin(-178 * kDeg), std::cos(-178 * kDeg), 0.0);
  EXPECT_GT(tilt1 * second.omega_cmd_B.dot(n2), 0.0);
  law.reset();
  const AlignmentOutput fresh = law.step(Eigen::Vector3d::Zero(), 5.0 * direction(-178 * kDeg, 0));
  EXPECT_LT(tilt1 * fresh.omega_cmd_B.dot(n2), 0.0);
}

TEST(JetAlignment, AlignedPredicateTolerances) {
  const AlignmentParams p;
  const Eigen::Vector3d slow(0, 0, 0.5 * p.aligned_rate_rad_s);
  const Eigen::Vector3d fast(0, 0, 1.5 * p.aligned_rate_rad_s);
  EXPECT_TRUE(is_aligned(p, slow, direction(0.99 * p.aligned_angle_rad, 0)));
  EXPECT_FALSE(is_aligned(p, slow, direction(1.01 * p.aligned_angle_rad, 0)));
  EXPECT_FALSE(is_aligned(p, fast, direction(0.5 * p.aligned_angle_rad, 0)));
  EXPECT_TRUE(is_aligned(p, fast, Eigen::Vector3d::Zero()));  // nothing to align
}

TEST(JetAlignment, ZeroMomentumHoldsTheRate) {
  JetAlignment law(body(), AlignmentParams{});
  const AlignmentOutput o = law.step(Eigen::Vector3d(1e-3, -2e-3, 0.0), Eigen::Vector3d::Zero());
  EXPECT_NEAR(o.wheel_torque_Nm[0], 0.06, 1e-15);  // eq. (16) with the rate-loop gain
  EXPECT_NEAR(o.wheel_torque_Nm[1], -0.12, 1e-15);
}

TEST(JetAlignment, RejectsBadSetUp) {
  AlignmentParams p;
  p.jet_torque_B = Eigen::Vector3d(-1, 0, 0.2);  // out of the wheel plane
  EXPECT_THROW(JetAlignment(body(), p), std::invalid_argument);
  p = AlignmentParams{};
  p.jet_torque_B.setZero();
  EXPECT_THROW(JetAlignment(body(), p), std::invalid_argument);
  p = AlignmentParams{};
  p.tilt_gain_per_s = -1.0;
  EXPECT_THROW(JetAlignment(body(), p), std::invalid_argument);
  BodyModel b = body();
  b.wheel_axis_B[1] = Eigen::Vector3d(0, 0, 1);  // wheel off the x-y plane
  try {
    JetAlignment law(b, AlignmentParams{});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("wheel_axis_B[1]"), std::string::npos) << e.what();
  }
  b = body();
  b.J_B_kg_m2(0, 1) = 50.0;  // not symmetric
  EXPECT_THROW(JetAlignment(b, AlignmentParams{}), std::invalid_argument);
}

// Closed loop: steering law alone on the plant, from all momentum in the wheels at azimuth a.
class AlignmentClosedLoop : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(AlignmentClosedLoop, ReachesAlignmentWithinLimits) {
  const auto [azimuth_deg, H_Nms] = GetParam();
  const test::TestSpacecraft sc = test::test_spacecraft();
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  BodyModel b;
  b.J_B_kg_m2 = plant.J_hat;
  b.wheel_max_torque_Nm = {sc.wheel_max_torque_Nm, sc.wheel_max_torque_Nm};
  JetAlignment law(b, AlignmentParams{});
  dynamics::GyrostatState s;
  s.h[0] = H_Nms * std::cos(azimuth_deg * kDeg);
  s.h[1] = H_Nms * std::sin(azimuth_deg * kDeg);
  const Eigen::Vector3d H_N0 = dynamics::momentum_N(plant, s);
  double t = 0.0;
  bool aligned = false;
  double max_rate = 0.0;
  for (; t < 4000.0 && !aligned; t += test::kPeriod_s) {
    const Eigen::Vector3d H = total_momentum_B(b, s.omega_BN_B, {s.h[0], s.h[1]});
    const AlignmentOutput o = law.step(s.omega_BN_B, H);
    ASSERT_LE(std::abs(o.wheel_torque_Nm[0]), sc.wheel_max_torque_Nm);
    ASSERT_LE(std::abs(o.wheel_torque_Nm[1]), sc.wheel_max_torque_Nm);
    aligned = o.aligned;
    dynamics::GyrostatInput in;
    in.wheel_torque_Nm = {o.wheel_torque_Nm[0], o.wheel_torque_Nm[1]};
    dynamics::step(plant, s, in, 0.05);
    dynamics::step(plant, s, in, 0.05);
    max_rate = std::max(max_rate, s.omega_BN_B.norm());
  }
  EXPECT_TRUE(aligned) << "not aligned after " << t << " s";
  // Internal torques only: inertial momentum conserved; the body rate stays near the limit.
  EXPECT_LE((dynamics::momentum_N(plant, s) - H_N0).norm(), 1e-9 * H_Nms);
  EXPECT_LE(max_rate, 0.02);
  const Eigen::Vector3d H_B = dynamics::momentum_B(plant, s);
  EXPECT_LE(angle_between(Eigen::Vector3d::UnitX(), H_B), AlignmentParams{}.aligned_angle_rad);
}

INSTANTIATE_TEST_SUITE_P(AzimuthsAndMomenta, AlignmentClosedLoop,
                         ::testing::Combine(::testing::Values(30.0, 90.0, 150.0, 179.5, -100.0),
                                            ::testing::Values(5.0, 0.2, 0.01)));

}  // namespace
}  // namespace hil::adcs::zhang_hao
