// Every shipped scenario's control law steps without touching the heap after its first ticks:
// counted through the global operator new and, for Eigen, under EIGEN_RUNTIME_NO_MALLOC (the
// laws and the config loader are compiled into this executable with it and without NDEBUG,
// so an Eigen heap allocation in step() aborts the test).
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <string>

#include "nodes/adcs/law_factory.hpp"
#include "nodes/common/scenario.hpp"
#include "tests/support/alloc_counter.hpp"

namespace hil::adcs {
namespace {

class LawNoAlloc : public ::testing::TestWithParam<std::string> {};

TEST_P(LawNoAlloc, StepsWithoutHeapAfterWarmUp) {
  const auto sc = config::load_scenario(std::string(HIL_SOURCE_DIR) + "/config/scenarios/" + GetParam() + ".yaml");
  const auto adcs_nodes = sc.nodes_of(config::NodeType::adcs);
  ASSERT_EQ(adcs_nodes.size(), 1u);
  auto law = make_law(sc, *adcs_nodes.front());
  AdcsInput in;
  in.omega_valid = in.q_valid = in.wheel_speed_valid = in.joints_valid = true;
  in.q_BN = sc.initial.q_BN;
  const double dt = static_cast<double>(sc.time.control_period_ns) * 1e-9;
  AdcsOutput out{};
  double work = 0.0;
  auto step = [&](uint64_t k) {
    // A decaying, turning body rate and slowly spinning wheels: the law has something to do.
    const double t = static_cast<double>(k) * dt;
    in.t_ns = static_cast<int64_t>(k) * sc.time.control_period_ns;
    in.tick = k;
    in.omega_BN_B = sc.initial.omega_BN_B * std::exp(-t / 200.0) +
                    Eigen::Vector3d(std::sin(t), std::cos(t), 0.5) * 1e-4;
    in.q_BN = (in.q_BN * Eigen::Quaterniond(Eigen::AngleAxisd(in.omega_BN_B.norm() * dt,
                                                                in.omega_BN_B.normalized()))).normalized();
    for (std::size_t w = 0; w < msg::kMaxWheels; ++w) {
      in.wheel_speed_rad_s[w] = 10.0 * std::sin(0.01 * t + static_cast<double>(w));
      in.wheel_h_Nms[w] = 0.01 * in.wheel_speed_rad_s[w];
    }
    for (std::size_t j = 0; j < msg::kMaxJoints; ++j) in.joint_angle_rad[j] = 0.01 * std::sin(0.1 * t);
    // Wheels failing one after the other (only law fdir acts on it): its reconfigurations run
    // under the same check. Wheels 0 and 1 stay: they are the shipped fdir scenario's pair.
    if (k == 1000) in.wheel_available[3] = false;
    if (k == 1500) in.wheel_available[2] = false;
    if (k == 2000) in.joint_available[0] = false;  // a gimbal lost (law gou_li holds its antenna)
    out = AdcsOutput{};
    law->step(in, out);
    for (double v : out.wheel_torque_Nm) work += std::abs(v);
    for (double v : out.jet_on_time_s) work += std::abs(v);
    for (double v : out.joint_torque_Nm) work += std::abs(v);
    (void)law->mode();
  };
  step(0);
  step(1);
  const long before = hil::test::allocations();
  Eigen::internal::set_is_malloc_allowed(false);
  for (uint64_t k = 2; k < 3000; ++k) step(k);
  Eigen::internal::set_is_malloc_allowed(true);
  EXPECT_EQ(hil::test::allocations() - before, 0) << GetParam() << ": law '" << adcs_nodes.front()->adcs.law << "'";
  EXPECT_GT(work, 0.0) << "the law commanded nothing: the test exercised no control path";
}

INSTANTIATE_TEST_SUITE_P(ShippedScenarios, LawNoAlloc,
                         ::testing::Values("two_wheel_damping", "zhang_hao_damping", "zhang_hao_damping_6jet",
                                           "zhang_hao_yaw90", "gou_li_tracking", "gou_li_tracking_no_ff",
                                           "faults/wheel_failures_to_underactuated"));

}  // namespace
}  // namespace hil::adcs
