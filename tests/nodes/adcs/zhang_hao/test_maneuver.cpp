// Two-rotation full-attitude maneuver (eqs. 27-31): the plan (smaller turn first, the two
// turns compose to the target, eq. 27/28/30 quantities), the fixed point (no command at the
// target), set-up errors, and closed loops on the hil::dynamics gyrostat at zero momentum:
// the paper's 90 deg yaw and a sweep of random targets, each ending within 1 deg and
// 0.1 deg/s.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <vector>

#include "nodes/adcs/zhang_hao/maneuver.hpp"
#include "tests/nodes/adcs/zhang_hao/closed_loop.hpp"

namespace hil::adcs::zhang_hao {
namespace {

using test::kDeg;
constexpr double kPi = std::numbers::pi;
constexpr double kFinalAngleTol = 1.0 * kDeg;  // paper: final attitude error under 1 deg
constexpr double kFinalRateTol = 0.1 * kDeg;   // paper: rate accuracy 0.1 deg/s

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

Eigen::Quaterniond yaw(double angle) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()));
}

TEST(TwoRotationPlan, NinetyDegreeYawIsTwoHalfTurns) {
  const TwoRotationPlan plan = plan_two_rotations(Eigen::Quaterniond::Identity(), yaw(kPi / 2));
  // e_xf = e_y, e_yf = -e_x: both first turns are half turns; x goes first on the tie.
  EXPECT_EQ(plan.first_axis, BodyAxis::x);
  EXPECT_NEAR(plan.x_rotation.angle_rad, kPi, 1e-12);
  EXPECT_NEAR(plan.y_rotation.angle_rad, kPi, 1e-12);
  EXPECT_NEAR(std::abs(plan.first.axis_B.dot(Eigen::Vector3d(1, 1, 0).normalized())), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(plan.second_angle_rad), kPi, 1e-9);
  EXPECT_LE((plan.C_x_B - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // e_x x e_y
  EXPECT_LE((plan.C_y_B - Eigen::Vector3d::UnitZ()).norm(), 1e-12);  // e_y x (-e_x)
}

TEST(TwoRotationPlan, RollOrPitchNeedsOnlyTheSecondTurn) {
  const Eigen::Quaterniond roll(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitX()));
  const TwoRotationPlan r = plan_two_rotations(Eigen::Quaterniond::Identity(), roll);
  EXPECT_EQ(r.first_axis, BodyAxis::x);
  EXPECT_NEAR(r.first.angle_rad, 0.0, 1e-12);
  EXPECT_NEAR(r.second_angle_rad, 0.7, 1e-12);
  const Eigen::Quaterniond pitch(Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitY()));
  const TwoRotationPlan p = plan_two_rotations(Eigen::Quaterniond::Identity(), pitch);
  EXPECT_EQ(p.first_axis, BodyAxis::y);
  EXPECT_NEAR(p.first.angle_rad, 0.0, 1e-12);
  EXPECT_NEAR(p.second_angle_rad, -0.4, 1e-12);
}

// For random attitudes and plane normals: the smaller turn goes first and the two turns
// (about in-plane axes) compose to the target.
class PlanSweep : public ::testing::TestWithParam<Eigen::Vector3d> {};

TEST_P(PlanSweep, TwoTurnsComposeToTheTarget) {
  const Eigen::Vector3d n = GetParam().normalized();
  std::mt19937_64 rng(2731);
  std::uniform_real_distribution<double> ang(0.0, kPi);
  for (int k = 0; k < 300; ++k) {
    const Eigen::Quaterniond q0(Eigen::AngleAxisd(ang(rng), random_unit(rng)));
    const Eigen::Quaterniond qt(Eigen::AngleAxisd(ang(rng), random_unit(rng)));
    const TwoRotationPlan plan = plan_two_rotations(q0, qt, n);
    SCOPED_TRACE(k);
    EXPECT_LE(plan.first.angle_rad, std::max(plan.x_rotation.angle_rad, plan.y_rotation.angle_rad));
    EXPECT_LE(plan.first.angle_rad,
              std::min(plan.x_rotation.angle_rad, plan.y_rotation.angle_rad) + 1e-9);
    EXPECT_NEAR(plan.first.axis_B.dot(n), 0.0, 1e-12);
    EXPECT_NEAR(plan.first_body_axis_B.dot(n), 0.0, 1e-12);
    const Eigen::Quaterniond q1 =
        q0 * Eigen::Quaterniond(Eigen::AngleAxisd(plan.first.angle_rad, plan.first.axis_B));
    const Eigen::Quaterniond q2 =
        q1 * Eigen::Quaterniond(Eigen::AngleAxisd(plan.second_angle_rad, plan.first_body_axis_B));
    EXPECT_LE(attitude_error_rad(q2, qt), 1e-7);
    EXPECT_NEAR(plan.total_angle_rad, plan.first.angle_rad + std::abs(plan.second_angle_rad),
                1e-15);
  }
}

INSTANTIATE_TEST_SUITE_P(PlaneNormals, PlanSweep,
                         ::testing::Values(Eigen::Vector3d(0, 0, 1),
                                           Eigen::Vector3d(-0.012, 0.008, 1.0)));

BodyModel zero_products_body() {
  BodyModel b;
  b.J_B_kg_m2 = Eigen::Vector3d(320, 290, 250).asDiagonal();
  b.wheel_max_torque_Nm = {0.2, 0.2};
  return b;
}

TEST(TwoAxisManeuver, NoCommandAtTheTarget) {
  TwoAxisManeuver man(zero_products_body(), ManeuverParams{});
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, 2, 3).normalized()));
  man.start(q, q);
  const ManeuverOutput o = man.step(Eigen::Vector3d::Zero(), q);
  EXPECT_EQ(o.stage, ManeuverStage::hold);
  EXPECT_TRUE(o.done);
  EXPECT_EQ(o.wheel_torque_Nm[0], 0.0);
  EXPECT_EQ(o.wheel_torque_Nm[1], 0.0);
  EXPECT_EQ(o.attitude_error_rad, 0.0);
}

TEST(TwoAxisManeuver, FirstCommandTurnsAboutThePlannedAxis) {
  TwoAxisManeuver man(zero_products_body(), ManeuverParams{});
  man.start(Eigen::Quaterniond::Identity(), yaw(kPi / 2));
  const ManeuverOutput o = man.step(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  EXPECT_EQ(o.stage, ManeuverStage::first_rotation);
  EXPECT_NEAR(std::abs(o.omega_cmd_B.normalized().dot(man.plan().first.axis_B)), 1.0, 1e-12);
  EXPECT_NEAR(o.omega_cmd_B.norm(), ManeuverParams{}.max_rate_rad_s, 1e-12);
  EXPECT_NEAR(o.omega_cmd_B.z(), 0.0, 1e-15);
  EXPECT_NEAR(std::abs(o.stage_remaining_rad), kPi, 1e-9);
}

TEST(TwoAxisManeuver, RejectsBadParameters) {
  ManeuverParams p;
  p.replan_angle_rad = p.done_angle_rad;  // no hysteresis
  EXPECT_THROW(TwoAxisManeuver(zero_products_body(), p), std::invalid_argument);
  p = ManeuverParams{};
  p.max_rate_rad_s = 0.0;
  EXPECT_THROW(TwoAxisManeuver(zero_products_body(), p), std::invalid_argument);
  p = ManeuverParams{};
  p.max_replans = -1;
  EXPECT_THROW(TwoAxisManeuver(zero_products_body(), p), std::invalid_argument);
}

struct ManeuverRun {
  bool done = false;
  double t_s = 0.0;
  double error_rad = 0.0;
  double rate_rad_s = 0.0;
  double max_rate_rad_s = 0.0;
  std::vector<ManeuverStage> stages;
  int replans = 0;
};

// Zero-momentum spacecraft at rest at q0, maneuvering to qt; runs until done + 60 s of hold.
ManeuverRun fly(const test::TestSpacecraft& sc, const Eigen::Quaterniond& q0,
                const Eigen::Quaterniond& qt, double t_max_s) {
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  BodyModel b;
  b.J_B_kg_m2 = plant.J_hat;
  b.wheel_max_torque_Nm = {sc.wheel_max_torque_Nm, sc.wheel_max_torque_Nm};
  TwoAxisManeuver man(b, ManeuverParams{});
  dynamics::GyrostatState s;
  s.q_BN = q0;
  man.start(s.q_BN, qt);
  ManeuverRun run;
  double done_since = -1.0;
  for (double t = 0.0; t < t_max_s; t += test::kPeriod_s) {
    const ManeuverOutput o = man.step(s.omega_BN_B, s.q_BN);
    if (run.stages.empty() || run.stages.back() != o.stage) run.stages.push_back(o.stage);
    if (o.done && done_since < 0.0) done_since = t;
    if (!o.done) done_since = -1.0;
    run.t_s = t;
    if (done_since >= 0.0 && t - done_since > 60.0) break;
    dynamics::GyrostatInput in;
    in.wheel_torque_Nm = {o.wheel_torque_Nm[0], o.wheel_torque_Nm[1]};
    dynamics::step(plant, s, in, 0.05);
    dynamics::step(plant, s, in, 0.05);
    run.max_rate_rad_s = std::max(run.max_rate_rad_s, s.omega_BN_B.norm());
  }
  run.done = done_since >= 0.0;
  run.error_rad = attitude_error_rad(s.q_BN, qt);
  run.rate_rad_s = s.omega_BN_B.norm();
  run.replans = man.replans();
  return run;
}

TEST(TwoAxisManeuverClosedLoop, NinetyDegreeYaw) {
  const ManeuverRun run =
      fly(test::test_spacecraft(), Eigen::Quaterniond::Identity(), yaw(kPi / 2), 3000.0);
  EXPECT_TRUE(run.done) << "not done after " << run.t_s << " s";
  EXPECT_LT(run.error_rad, kFinalAngleTol) << run.error_rad / kDeg << " deg";
  EXPECT_LT(run.rate_rad_s, kFinalRateTol);
  EXPECT_LE(run.max_rate_rad_s, 1.1 * ManeuverParams{}.max_rate_rad_s);  // rate limit held
  ASSERT_GE(run.stages.size(), 3u);
  EXPECT_EQ(run.stages[0], ManeuverStage::first_rotation);
  EXPECT_EQ(run.stages[1], ManeuverStage::second_rotation);
  EXPECT_EQ(run.stages[2], ManeuverStage::hold);
  EXPECT_EQ(run.replans, 0);
}

TEST(TwoAxisManeuverClosedLoop, NinetyDegreeYawPaperSizedSpacecraft) {
  const ManeuverRun run =
      fly(test::paper_sized_spacecraft(), Eigen::Quaterniond::Identity(), yaw(kPi / 2), 3000.0);
  EXPECT_TRUE(run.done) << "not done after " << run.t_s << " s";
  EXPECT_LT(run.error_rad, kFinalAngleTol);
  EXPECT_LT(run.rate_rad_s, kFinalRateTol);
}

class ManeuverSweep : public ::testing::TestWithParam<int> {};

TEST_P(ManeuverSweep, RandomTargetsEndWithinTolerance) {
  std::mt19937_64 rng(static_cast<std::uint64_t>(2700 + GetParam()));
  std::uniform_real_distribution<double> ang(0.1, kPi);
  const Eigen::Quaterniond q0(Eigen::AngleAxisd(ang(rng), random_unit(rng)));
  const Eigen::Quaterniond qt(Eigen::AngleAxisd(ang(rng), random_unit(rng)));
  const ManeuverRun run = fly(test::test_spacecraft(), q0, qt, 4000.0);
  EXPECT_TRUE(run.done) << "not done after " << run.t_s << " s";
  EXPECT_LT(run.error_rad, kFinalAngleTol) << run.error_rad / kDeg << " deg";
  EXPECT_LT(run.rate_rad_s, kFinalRateTol);
}

INSTANTIATE_TEST_SUITE_P(Seeds, ManeuverSweep, ::testing::Range(0, 8));

}  // namespace
}  // namespace hil::adcs::zhang_hao
