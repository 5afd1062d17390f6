// ZhangHaoController::step() allocates nothing on the heap after construction, in every mode
// (damping, alignment, jet_firing, maneuver, hold, six_jet), nor do the stand-alone laws.
// A counting global operator new (this executable only) records every allocation made inside
// the measured calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <set>

#include "nodes/adcs/zhang_hao/controller.hpp"
#include "tests/nodes/adcs/zhang_hao/closed_loop.hpp"

namespace {
std::atomic<long> g_allocations{0};

void* counted_alloc(std::size_t n, std::size_t align = 0) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (n == 0) n = 1;
  void* p = align > alignof(std::max_align_t)
                ? std::aligned_alloc(align, (n + align - 1) / align * align)
                : std::malloc(n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_alloc(n, static_cast<std::size_t>(a));
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace hil::adcs::zhang_hao {
namespace {

TEST(ZhangHaoNoAlloc, CountingOperatorNewSeesAllocations) {
  const long before = g_allocations.load();
  auto* p = new int(3);
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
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
    const long before = g_allocations.load();
    const ZhangHaoOutputs out = c.step(in);
    allocations += g_allocations.load() - before;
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
  const long before = g_allocations.load();
  const JetSelection s = select_jets(m, Eigen::Vector3d(0.3, -0.2, 0.9));
  const AttitudeChoice a =
      optimal_attitude(m, Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Quaterniond::Identity());
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_EQ(s.status, JetSelectionStatus::ok);
  EXPECT_TRUE(a.valid);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
