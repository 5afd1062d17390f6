// The real-time path allocates nothing: step() and the workspace queries run with a counting
// global operator new (catches std::vector, std::string, ...) and under
// EIGEN_RUNTIME_NO_MALLOC with Eigen::internal::set_is_malloc_allowed(false) (catches Eigen's
// own heap, which goes through malloc, not operator new).
//
// This executable compiles the plant and the config loader itself with EIGEN_RUNTIME_NO_MALLOC
// and without NDEBUG (Eigen's check is an eigen_assert): see CMakeLists.txt. The first test
// proves the check is live in this binary.
#ifndef EIGEN_RUNTIME_NO_MALLOC
#error "build this test with EIGEN_RUNTIME_NO_MALLOC"
#endif

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "nodes/common/spacecraft.hpp"
#include "nodes/dynamics/multibody/multibody.hpp"
#include "tests/support/temp_dir.hpp"

namespace {
std::atomic<long> g_allocations{0};

void* counted(std::size_t n) {
  ++g_allocations;
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* counted_aligned(std::size_t n, std::align_val_t a) {
  ++g_allocations;
  const auto al = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return counted(n); }
void* operator new[](std::size_t n) { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return counted_aligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

using namespace hil;

namespace {

// Counts operator new calls and forbids Eigen heap use for its lifetime.
class NoAllocScope {
 public:
  NoAllocScope() : before_(g_allocations.load()) { Eigen::internal::set_is_malloc_allowed(false); }
  ~NoAllocScope() { Eigen::internal::set_is_malloc_allowed(true); }
  NoAllocScope(const NoAllocScope&) = delete;
  NoAllocScope& operator=(const NoAllocScope&) = delete;
  [[nodiscard]] long allocations() const { return g_allocations.load() - before_; }

 private:
  long before_;
};

void exercise(const multibody::MultibodyModel& m, multibody::MultibodyState& s,
              multibody::MultibodyWorkspace& ws, double& sink) {
  multibody::MultibodyInput in;
  for (std::size_t j = 0; j < m.joint_count; ++j) in.joint_torque_Nm[j] = 0.01;
  for (std::size_t i = 0; i < m.wheel_count; ++i) in.wheel_torque_Nm[i] = 0.02;
  for (std::size_t i = 0; i < m.thruster_count; ++i) in.thrust_N[i] = 0.1;
  in.point_force_count = 2;
  in.point_forces[0] = {{0.1, 0.2, 0.3}, {0.0, 0.5, 0.0}};
  in.point_forces[1] = {{-0.1, 0.0, 0.3}, {0.2, 0.0, -0.1}};
  in.tau_ext_B = {0.001, 0.0, -0.001};
  multibody::VectorDof nu_dot;
  for (int k = 0; k < 50; ++k) {
    multibody::step(m, s, in, 0.01, ws);
    sink += multibody::kinetic_energy(m, s, ws);
    sink += multibody::linear_momentum_N(m, s, ws).sum();
    sink += multibody::angular_momentum_com_N(m, s, ws).sum();
    sink += multibody::angular_momentum_origin_N(m, s, ws).sum();
    sink += multibody::com_N(m, s, ws).sum();
    sink += multibody::composite_body(m, s, ws).inertia_com_B_kg_m2.trace();
    multibody::generalized_acceleration(m, s, in, ws, nu_dot);
    sink += nu_dot.sum();
    sink += multibody::generalized_velocity(m, s).sum();
    for (std::size_t a = 0; a < m.appendage_names.size(); ++a) {
      sink += multibody::appendage_pose(m, s, a).dcm_BA.trace();
    }
    for (std::size_t i = 0; i < m.wheel_count; ++i) sink += multibody::wheel_speed(m, s, i);
  }
}

}  // namespace

// The guards are live: an Eigen heap allocation aborts under the scope, operator new counts.
TEST(MultibodyNoAllocDeathTest, GuardsAreLive) {
  EXPECT_DEATH(
      {
        Eigen::internal::set_is_malloc_allowed(false);
        Eigen::MatrixXd big(40, 40);
        big.setZero();
      },
      "heap allocation is forbidden");
  const long before = g_allocations.load();
  auto* p = new int(3);
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

// Every spacecraft shape: the three-body satellite (appendages, rotors), the same with one
// joint locked, the six-jet spacecraft (thruster couples, no appendage), the single jet.
TEST(MultibodyNoAlloc, StepAndQueriesAllocateNothing) {
  const char* files[] = {"config/spacecraft/gou_li_three_body.yaml",
                         "config/spacecraft/zhang_hao_six_jet.yaml",
                         "config/spacecraft/zhang_hao_two_wheel_one_jet.yaml"};
  double sink = 0;
  for (const char* f : files) {
    for (const bool lock : {false, true}) {
      SCOPED_TRACE(std::string(f) + (lock ? " (joint 0 locked)" : ""));
      const config::SpacecraftModel sc = config::load_spacecraft(test::source_path(f));
      multibody::MultibodyModel m = multibody::make_multibody(sc);
      if (lock && m.joint_count > 0) multibody::lock_joint(m, 0, 0.2);
      multibody::MultibodyWorkspace ws(m);
      multibody::MultibodyState s = multibody::make_state(m);
      s.omega_BN_B = {0.01, -0.02, 0.015};
      for (std::size_t j = 0; j < m.joint_count; ++j) s.joint_rate_rad_s[j] = 0.02;
      NoAllocScope scope;
      exercise(m, s, ws, sink);
      EXPECT_EQ(scope.allocations(), 0);
    }
  }
  EXPECT_TRUE(std::isfinite(sink));
}
