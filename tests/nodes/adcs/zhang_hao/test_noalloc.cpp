// ZhangHaoController::step() allocates nothing on the heap after construction, in every mode
// (damping, alignment, jet_firing, maneuver, hold, six_jet), nor do the stand-alone laws.
// A counting global operator new (this executable only) records every allocation made inside
// the measured calls.
#include <gtest/gtest.h>

#include "tests/support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>
#include <set>

#include "nodes/adcs/zhang_hao/controller.hpp"
#include "tests/nodes/adcs/zhang_hao/closed_loop.hpp"


namespace hil::adcs::zhang_hao {
namespace {

TEST(ZhangHaoNoAlloc, CountingOperatorNewSeesAllocations) {
  const long before = hil::test::allocations();
  int* volatile p = new int(3);  // volatile: the optimiser may not elide the allocation
  delete p;
  EXPECT_EQ(hil::test::allocations() - before, 1);
}

// Runs a closed loop and counts allocations inside step() only; returns the modes visited.
std::set<Mode> run_counting(bool six_jet, long& allocations) {
  const test::TestSpacecraft sc = test::test_spacecraft();
  auto plant = dynamics::make_model(test::spacecraft_model(sc));
  const ZhangHaoParams params = test::controller_params(sc, plant);
  test::ClosedLoop loop(sc, params);
  test::set_initial_state(loop, Eigen::Vector3d(1, -1, 1), 1.0);
  ZhangHaoController c(params);
  if (six_jet) {
    c.start_six_jet(0.0);
  } else {
    c.set_maneuver_target(Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ())));
    c.start_underactuated(0.0);
  }
  std::set<Mode> modes;
  allocations = 0;
  for (int k = 0; k < 80000; ++k) {
    const ZhangHaoInputs in = loop.inputs();
    const long before = hil::test::allocations();
    const ZhangHaoOutputs out = c.step(in);
    allocations += hil::test::allocations() - before;
    modes.insert(out.mode);
    if (out.complete && k > 100) break;
    loop.apply(out);
  }
  return modes;
}

TEST(ZhangHaoNoAlloc, UnderactuatedSequenceWithManeuver) {
  long allocations = -1;
  const std::set<Mode> modes = run_counting(false, allocations);
  EXPECT_EQ(allocations, 0);
  for (Mode m : {Mode::damping, Mode::alignment, Mode::jet_firing, Mode::maneuver, Mode::hold}) {
    EXPECT_EQ(modes.count(m), 1u) << to_string(m) << " not visited";
  }
}

TEST(ZhangHaoNoAlloc, SixJetBaseline) {
  long allocations = -1;
  const std::set<Mode> modes = run_counting(true, allocations);
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(modes.count(Mode::six_jet), 1u);
}

TEST(ZhangHaoNoAlloc, JetSelectionAndAttitudeChoice) {
  const std::array<Eigen::Vector3d, 10> m{
      Eigen::Vector3d(1, 0, 0.1),      Eigen::Vector3d(0, 1, 0.2),   Eigen::Vector3d(-1, 0.3, 0),
      Eigen::Vector3d(0, -1, 0.4),     Eigen::Vector3d(0.2, 0, 1),   Eigen::Vector3d(0, 0.1, -1),
      Eigen::Vector3d(1, 1, 1),        Eigen::Vector3d(-1, -1, 0.5), Eigen::Vector3d(0.5, -1, -1),
      Eigen::Vector3d(-0.3, 0.7, -0.2)};
  const long before = hil::test::allocations();
  const JetSelection s = select_jets(m, Eigen::Vector3d(0.3, -0.2, 0.9));
  const AttitudeChoice a =
      optimal_attitude(m, Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Quaterniond::Identity());
  EXPECT_EQ(hil::test::allocations() - before, 0);
  EXPECT_EQ(s.status, JetSelectionStatus::ok);
  EXPECT_TRUE(a.valid);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
