// Jet firing (eq. 26) and its pulse-width modulation, and the six-jet baseline, without the
// plant: the rounding rule, conservation of requested on-time through the carry, the sign and
// fixed point of the firing law, no overshoot beyond half a minimum impulse bit, the stop
// condition, and the six-jet impulse equal to the L1 norm of the momentum.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "nodes/adcs/zhang_hao/jet_firing.hpp"

namespace hil::adcs::zhang_hao {
namespace {

// Binary-exact times so that rounding ties are exact ties.
constexpr double kQ = 1.0 / 1024.0;  // ~0.98 ms
constexpr double kExact = 0.0;

PulseParams grid_params() { return {0.125, kQ, kQ, 0.125}; }

struct RoundingCase {
  const char* what;
  PulseParams params;
  double demand;
  double expected;
};

class Rounding : public ::testing::TestWithParam<RoundingCase> {};

TEST_P(Rounding, NearestAchievableTiesToTheShorterPulse) {
  const RoundingCase& c = GetParam();
  const PulseModulator m(c.params);
  EXPECT_NEAR(m.quantise(c.demand), c.expected, kExact) << c.what;
}

INSTANTIATE_TEST_SUITE_P(
    Table, Rounding,
    ::testing::Values(RoundingCase{"zero", grid_params(), 0.0, 0.0},
                      RoundingCase{"negative", grid_params(), -3 * kQ, 0.0},
                      RoundingCase{"below half t_min", grid_params(), 0.4 * kQ, 0.0},
                      RoundingCase{"tie at half t_min", grid_params(), 0.5 * kQ, 0.0},
                      RoundingCase{"above half t_min", grid_params(), 0.5 * kQ + 1e-9, kQ},
                      RoundingCase{"on grid", grid_params(), 3 * kQ, 3 * kQ},
                      RoundingCase{"tie between grid points", grid_params(), 2.5 * kQ, 2 * kQ},
                      RoundingCase{"just above tie", grid_params(), 2.5 * kQ + 1e-9, 3 * kQ},
                      RoundingCase{"saturates at t_max", grid_params(), 0.2, 0.125},
                      RoundingCase{"grid anchored at t_min",
                                   PulseParams{0.125, 2.5 * kQ, kQ, 0.125}, 4 * kQ, 3.5 * kQ},
                      RoundingCase{"tie on anchored grid", PulseParams{0.125, 2.5 * kQ, kQ, 0.125},
                                   3 * kQ, 2.5 * kQ},
                      RoundingCase{"continuous above t_min", PulseParams{0.125, kQ, 0.0, 0.125},
                                   3.3 * kQ, 3.3 * kQ},
                      RoundingCase{"continuous below t_min", PulseParams{0.125, kQ, 0.0, 0.125},
                                   0.7 * kQ, kQ},
                      RoundingCase{"per-period limit below period",
                                   PulseParams{0.125, kQ, kQ, 0.0625}, 0.1, 0.0625}));

TEST(PulseModulator, CarryConservesRequestedOnTime) {
  const PulseParams params{0.1, 4e-4, 1e-4, 0.1};
  PulseModulator m(params);
  std::mt19937_64 rng(26);
  std::uniform_real_distribution<double> req(0.0, 1.5e-3);
  double requested = 0.0, delivered = 0.0;
  for (int k = 0; k < 20000; ++k) {
    const double r = req(rng);
    const double t = m.modulate(r);
    requested += r;
    delivered += t;
    ASSERT_GE(t, 0.0);
    ASSERT_LE(t, params.max_on_time_s);
    ASSERT_TRUE(t == 0.0 || t >= params.min_on_time_s - 1e-15);
    // Delivered trails requested by less than one rounding step at all times.
    ASSERT_LE(std::abs(requested - delivered), params.min_on_time_s) << k;
  }
  EXPECT_NEAR(requested - delivered, m.carry_s(), 1e-9);
}

TEST(PulseModulator, SaturationIsCarriedNotLost) {
  PulseModulator m(PulseParams{0.1, 1e-3, 1e-3, 0.05});
  double delivered = 0.0;
  for (int k = 0; k < 3; ++k) delivered += m.modulate(0.08);  // 0.24 s asked, 0.05 s per period
  for (int k = 0; k < 5; ++k) delivered += m.modulate(0.0);
  EXPECT_NEAR(delivered, 0.24, 1e-12);
  EXPECT_NEAR(m.carry_s(), 0.0, 1e-12);
}

TEST(PulseModulator, CapLimitsTheDemand) {
  PulseModulator m(PulseParams{0.1, 1e-3, 1e-3, 0.1});
  EXPECT_NEAR(m.modulate(5e-3, 2e-3), 2e-3, 1e-15);
  EXPECT_NEAR(m.carry_s(), 0.0, 1e-15);
}

TEST(PulseModulator, RejectsBadParameters) {
  EXPECT_THROW(PulseModulator(PulseParams{0.0, 1e-3, 1e-3, 0.1}), std::invalid_argument);
  EXPECT_THROW(PulseModulator(PulseParams{0.1, 0.0, 1e-3, 0.1}), std::invalid_argument);
  EXPECT_THROW(PulseModulator(PulseParams{0.1, 1e-3, -1e-3, 0.1}), std::invalid_argument);
  EXPECT_THROW(PulseModulator(PulseParams{0.1, 1e-3, 1e-3, 0.2}), std::invalid_argument);
  EXPECT_THROW(PulseModulator(PulseParams{0.1, 1e-3, 1e-3, 5e-4}), std::invalid_argument);
  try {
    PulseModulator bad(PulseParams{0.1, 1e-3, 1e-3, 0.2});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_on_time_s"), std::string::npos) << e.what();
  }
}

JetFiringParams firing_params() {
  JetFiringParams p;
  p.jet_torque_B = Eigen::Vector3d(-2.0, 0.0, 0.0);  // m = +x
  p.gain_per_s = 0.01;
  p.stop_momentum_Nms = 5e-4;
  p.pulse = {0.1, 4e-4, 1e-4, 0.1};
  return p;
}

TEST(JetFiring, RequestIsEquation26AlongTheJet) {
  JetFiring f(firing_params());
  const JetFiringOutput o = f.step(Eigen::Vector3d(5.0, 0.3, -0.2));
  EXPECT_DOUBLE_EQ(o.along_jet_Nms, 5.0);
  EXPECT_NEAR(o.request_s, 0.01 * 5.0 * 0.1 / 2.0, 1e-15);  // xi h_m T / |tau| = 2.5 ms
  EXPECT_NEAR(o.on_time_s, 2.5e-3, 1e-12);
  EXPECT_FALSE(o.done);
  EXPECT_NEAR(f.minimum_impulse_bit_Nms(), 8e-4, 1e-15);
}

TEST(JetFiring, FiresOnlyWhenTheJetReducesTheMomentum) {
  JetFiring f(firing_params());
  EXPECT_EQ(f.step(Eigen::Vector3d(-5.0, 0.0, 0.0)).on_time_s, 0.0);  // would add momentum
  EXPECT_EQ(f.step(Eigen::Vector3d(0.0, 5.0, 0.0)).on_time_s, 0.0);   // perpendicular
  EXPECT_GT(f.step(Eigen::Vector3d(0.5, 0.0, 0.0)).on_time_s, 0.0);
}

TEST(JetFiring, StopsAtTheStopMomentumAndClearsTheCarry) {
  JetFiring f(firing_params());
  (void)f.step(Eigen::Vector3d(0.01, 0, 0));
  const JetFiringOutput o = f.step(Eigen::Vector3d(4e-4, 0, 0));
  EXPECT_TRUE(o.done);
  EXPECT_EQ(o.on_time_s, 0.0);
}

// Iterates H <- H + tau t_on (no plant: the jet's impulse only) from a sweep of momenta.
class FiringSweep : public ::testing::TestWithParam<double> {};

TEST_P(FiringSweep, MomentumFallsMonotonicallyToTheStopWithoutOvershoot) {
  const JetFiringParams p = firing_params();
  JetFiring f(p);
  const double mib = f.minimum_impulse_bit_Nms();
  Eigen::Vector3d H(GetParam(), 0.0, 0.0);
  double impulse = 0.0, previous = H.norm();
  const double H0 = H.norm();
  bool done = false;
  for (int k = 0; k < 100000 && !done; ++k) {
    const JetFiringOutput o = f.step(H);
    done = o.done;
    H += p.jet_torque_B * o.on_time_s;
    impulse += p.jet_torque_B.norm() * o.on_time_s;
    ASSERT_LE(H.norm(), previous + 1e-15) << "momentum rose at period " << k;
    ASSERT_GE(H.x(), -0.5 * mib - 1e-12) << "overshoot beyond half an impulse bit";
    previous = H.norm();
  }
  EXPECT_TRUE(done);
  EXPECT_LE(H.norm(), p.stop_momentum_Nms);
  // Aligned jet: every N m s of impulse removes one N m s (to within one impulse bit).
  EXPECT_NEAR(impulse, H0 - H.x(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Momenta, FiringSweep,
                         ::testing::Values(5.0, 1.33, 0.2, 3.3e-3, 1.2e-3, 9e-4, 6e-4));

TEST(JetFiring, RejectsBadParameters) {
  JetFiringParams p = firing_params();
  p.jet_torque_B.setZero();
  EXPECT_THROW(JetFiring{p}, std::invalid_argument);
  p = firing_params();
  p.gain_per_s = 0.0;
  EXPECT_THROW(JetFiring{p}, std::invalid_argument);
  p = firing_params();
  p.gain_per_s = 10.0;  // xi T >= 1
  EXPECT_THROW(JetFiring{p}, std::invalid_argument);
  p = firing_params();
  p.stop_momentum_Nms = 0.0;
  EXPECT_THROW(JetFiring{p}, std::invalid_argument);
}

SixJetParams six_params() {
  SixJetParams p;  // +-2 N m on each axis by default
  p.stop_momentum_Nms = 5e-4;
  p.pulse = {0.1, 4e-4, 1e-4, 0.1};
  return p;
}

TEST(SixJetDamping, DeliversTheL1NormWithinThePerPeriodLimit) {
  std::mt19937_64 rng(6);
  std::normal_distribution<double> g(0.0, 2.0);
  for (int trial = 0; trial < 50; ++trial) {
    const SixJetParams p = six_params();
    SixJetDamping six(p);
    const Eigen::Vector3d H0(g(rng), g(rng), g(rng));
    Eigen::Vector3d H = H0;
    double impulse = 0.0;
    bool done = false;
    int periods = 0;
    for (; periods < 10000 && !done; ++periods) {
      const SixJetOutput o = six.step(H);
      ASSERT_EQ(o.status, JetSelectionStatus::ok);
      done = o.done;
      for (std::size_t i = 0; i < kSixJets; ++i) {
        ASSERT_LE(o.on_time_s[i], p.pulse.max_on_time_s);
        H += p.jet_torque_B[i] * o.on_time_s[i];
        impulse += p.jet_torque_B[i].norm() * o.on_time_s[i];
      }
    }
    EXPECT_TRUE(done);
    EXPECT_LE(H.norm(), p.stop_momentum_Nms);
    // The axis jets' cost is |H_x| + |H_y| + |H_z| (to within a few impulse bits).
    EXPECT_NEAR(impulse, H0.lpNorm<1>(), 3 * 8e-4) << trial;
    // The largest component is removed at 2 N m x 0.1 s per period.
    EXPECT_GE(periods, static_cast<int>(H0.lpNorm<Eigen::Infinity>() / 0.2));
  }
}

TEST(SixJetDamping, ReportsInfeasibleMomentum) {
  SixJetParams p = six_params();
  p.jet_torque_B[5] = Eigen::Vector3d(0, 0, 2);  // two +z jets, no -z jet
  SixJetDamping six(p);
  const SixJetOutput o = six.step(Eigen::Vector3d(0.1, 0.1, 1.0));  // needs a -z torque
  EXPECT_EQ(o.status, JetSelectionStatus::infeasible);
  for (double t : o.on_time_s) EXPECT_EQ(t, 0.0);
}

// An isolated jet is left out of the plan: what the others can remove they still do, and
// momentum only it could remove gives infeasible and no firing at all.
TEST(SixJetDamping, PlansAmongTheAvailableJetsOnly) {
  const SixJetParams p = six_params();  // slots +x, -x, +y, -y, +z, -z
  std::array<bool, kSixJets> available = SixJetDamping::kAllSixJets;
  available[5] = false;                 // the -z jet isolated
  const Eigen::Vector3d needs_plus_z(0.05, -0.05, -0.1);  // removed by +z, -x and +y torques
  SixJetDamping all(p), five(p);
  const SixJetOutput o_all = all.step(needs_plus_z);
  const SixJetOutput o_five = five.step(needs_plus_z, available);
  ASSERT_EQ(o_five.status, JetSelectionStatus::ok);
  for (std::size_t i = 0; i < kSixJets; ++i) EXPECT_DOUBLE_EQ(o_five.on_time_s[i], o_all.on_time_s[i]) << i;
  EXPECT_EQ(o_five.on_time_s[5], 0.0);
  EXPECT_GT(o_five.on_time_s[4], 0.0);

  SixJetDamping cut(p);
  const SixJetOutput o = cut.step(Eigen::Vector3d(0.05, -0.05, 0.1), available);  // needs -z
  EXPECT_EQ(o.status, JetSelectionStatus::infeasible);
  for (double t : o.on_time_s) EXPECT_EQ(t, 0.0);
  SixJetDamping none(p);
  EXPECT_EQ(none.step(needs_plus_z, std::array<bool, kSixJets>{}).status, JetSelectionStatus::infeasible);
}

TEST(SixJetDamping, RejectsBadParameters) {
  SixJetParams p = six_params();
  p.jet_torque_B[2].setZero();
  EXPECT_THROW(SixJetDamping{p}, std::invalid_argument);
  p = six_params();
  p.stop_momentum_Nms = -1.0;
  EXPECT_THROW(SixJetDamping{p}, std::invalid_argument);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
