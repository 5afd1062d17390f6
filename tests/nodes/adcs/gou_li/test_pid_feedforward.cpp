// PID + feedforward law of eq. (13) (seed 000): sign, fixed point, the feedforward against
// I_gs(q_cmd) q_cmd'', limits and anti-windup, run-time statuses, a gain sweep against the exact
// closed-loop response of a double integrator, and the 7-DOF closed loop on the Fig. 2 command.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <atomic>
#include <cmath>
#include <complex>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>
#include <numbers>
#include <stdexcept>
#include <string>

#include "nodes/adcs/gou_li/pid_feedforward.hpp"

// A counting global operator new (this executable only): update() must not allocate.
namespace {
std::atomic<long> g_allocations{0};
void* counted_alloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(n == 0 ? 1 : n);
  if (p == nullptr) throw std::bad_alloc();
  return p;
}
}  // namespace
void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace hil::adcs::gou_li {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kExact = 1e-12;  // relative, identical arithmetic up to rounding
constexpr double kTruth = 1e-8;   // absolute [rad], [rad/s], [N m]: against the closed forms

PidAxisGains unlimited(double kp, double ki, double kd) { return {kp, ki, kd, kInf, kInf}; }

PidFeedforwardConfig uniform_config(const PidAxisGains& g, Feedforward ff) {
  PidFeedforwardConfig c;
  c.axes.fill(g);
  c.feedforward = ff;
  return c;
}

const ThreeBodyModel& paper_model() {
  static const ThreeBodyModel m(paper_section3_params());
  return m;
}

GeneralizedSetpoint some_command() {
  GeneralizedSetpoint c;
  c.q_rad << 0.001, -0.002, 0.0005, 0.4, -0.3, 0.9, 0.2;
  c.qd_rad_s << 0, 0, 0, 0.02, -0.01, 0.03, 0.01;
  c.qdd_rad_s2 << 0.0, 0.0, 0.0, 0.003, -0.002, 0.0035, 0.001;
  return c;
}

GeneralizedMeasurement exact_measurement(const GeneralizedSetpoint& c) {
  return {c.q_rad, c.qd_rad_s};
}

// ---------------------------------------------------------------------------------------------

TEST(GouLiController, PositiveErrorGivesRestoringTorqueOnEveryAxis) {
  const PidFeedforwardLaw law(paper_model(),
                              uniform_config(unlimited(2.0, 0.5, 3.0), Feedforward::kOff));
  for (int i = 0; i < kDof; ++i) {
    GeneralizedSetpoint cmd;
    GeneralizedMeasurement meas;
    PidFeedforwardState st;
    cmd.q_rad(i) = 0.01;  // command ahead of the measurement
    ControlOutput out = law.update(st, cmd, meas, 0.1);
    EXPECT_EQ(out.status, ControlStatus::kOk);
    EXPECT_DOUBLE_EQ(out.tau_Nm(i), 2.0 * 0.01);
    EXPECT_GT(st.integral_Nm(i), 0.0);  // the integral builds up toward the command too
    for (int j = 0; j < kDof; ++j) {
      if (j != i) {
        EXPECT_EQ(out.tau_Nm(j), 0.0);
      }
    }
    // Measurement ahead of the command, or moving away: negative torque.
    GeneralizedSetpoint c2;
    GeneralizedMeasurement m2;
    PidFeedforwardState s2;
    m2.q_rad(i) = 0.01;
    EXPECT_LT(law.update(s2, c2, m2, 0.1).tau_Nm(i), 0.0);
    PidFeedforwardState s3;
    m2.q_rad(i) = 0.0;
    m2.qd_rad_s(i) = 0.02;
    EXPECT_DOUBLE_EQ(law.update(s3, c2, m2, 0.1).tau_Nm(i), -3.0 * 0.02);
  }
  // The output split: body torque and gimbal torques.
  GeneralizedSetpoint cmd;
  cmd.q_rad << 1, 2, 3, 4, 5, 6, 7;
  PidFeedforwardState st;
  const ControlOutput out = law.update(st, cmd, GeneralizedMeasurement{}, 0.1);
  EXPECT_EQ(out.torque_body_B_Nm(), Eigen::Vector3d(2, 4, 6));
  EXPECT_EQ(out.gimbal_torque_Nm(), Eigen::Vector4d(8, 10, 12, 14));
}

TEST(GouLiController, ZeroErrorWithFeedforwardOffGivesZeroOutput) {
  const PidFeedforwardLaw law(paper_model(),
                              uniform_config(unlimited(5.0, 1.0, 2.0), Feedforward::kOff));
  const GeneralizedSetpoint cmd = some_command();
  PidFeedforwardState st;
  for (int k = 0; k < 100; ++k) {
    const ControlOutput out = law.update(st, cmd, exact_measurement(cmd), 0.05);
    ASSERT_EQ(out.tau_Nm, Vector7d::Zero());
    ASSERT_EQ(out.feedforward_Nm, Vector7d::Zero());
  }
  EXPECT_EQ(st.integral_Nm, Vector7d::Zero());
}

TEST(GouLiController, FeedforwardIsTheInertiaTimesTheCommandedAcceleration) {
  const GeneralizedSetpoint cmd = some_command();
  const PidAxisGains g = unlimited(5.0, 1.0, 2.0);
  for (InertiaModel kind : {InertiaModel::kSimplified, InertiaModel::kFull}) {
    PidFeedforwardConfig full = uniform_config(g, Feedforward::kFull);
    PidFeedforwardConfig diag = uniform_config(g, Feedforward::kDiagonal);
    full.feedforward_model = diag.feedforward_model = kind;
    const PidFeedforwardLaw law_full(paper_model(), full);
    const PidFeedforwardLaw law_diag(paper_model(), diag);
    const Matrix7d M = paper_model().inertia(cmd.q_rad, kind);
    const Matrix7d D = M.diagonal().asDiagonal();
    const Matrix7d U = M - D;
    PidFeedforwardState s1, s2;
    const ControlOutput o_full = law_full.update(s1, cmd, exact_measurement(cmd), 0.05);
    const ControlOutput o_diag = law_diag.update(s2, cmd, exact_measurement(cmd), 0.05);
    const Vector7d truth = M * cmd.qdd_rad_s2;
    EXPECT_LT((o_full.tau_Nm - truth).cwiseAbs().maxCoeff(), kExact * truth.cwiseAbs().maxCoeff());
    EXPECT_LT((o_diag.tau_Nm - D * cmd.qdd_rad_s2).cwiseAbs().maxCoeff(), kExact);
    EXPECT_LT((o_full.tau_Nm - o_diag.tau_Nm - U * cmd.qdd_rad_s2).cwiseAbs().maxCoeff(), kExact);
    EXPECT_EQ(o_full.pid_Nm, Vector7d::Zero());
    // The body rows of the feedforward are pure coupling (the body is commanded to hold):
    // the reaction the antenna slews would put on the body, pre-compensated.
    EXPECT_EQ(o_diag.torque_body_B_Nm(), Eigen::Vector3d::Zero());
    EXPECT_GT(o_full.torque_body_B_Nm().norm(), 1e-3);
  }
  // D and U are evaluated at the commanded angles, not the measured ones.
  const PidFeedforwardLaw law(paper_model(), uniform_config(g, Feedforward::kFull));
  GeneralizedMeasurement off = exact_measurement(cmd);
  off.q_rad(kAlphaZ) += 0.5;
  off.q_rad(kBetaX) -= 0.5;
  PidFeedforwardState st;
  EXPECT_EQ(law.update(st, cmd, off, 0.05).feedforward_Nm, law.feedforward(cmd));
}

TEST(GouLiController, OutputLimitsClampAndFlag) {
  PidAxisGains g{10.0, 0.0, 0.0, 1.0, 0.2};
  const PidFeedforwardLaw law(paper_model(), uniform_config(g, Feedforward::kOff));
  GeneralizedSetpoint cmd;
  cmd.q_rad.setConstant(0.5);
  cmd.q_rad(kPsi) = -0.5;
  cmd.q_rad(kAlphaX) = 0.01;  // 0.1 N m: inside the limit
  PidFeedforwardState st;
  const ControlOutput out = law.update(st, cmd, GeneralizedMeasurement{}, 0.1);
  EXPECT_EQ(out.tau_Nm(kPhi), 0.2);
  EXPECT_EQ(out.tau_Nm(kPsi), -0.2);
  EXPECT_DOUBLE_EQ(out.tau_Nm(kAlphaX), 0.1);
  EXPECT_TRUE(out.saturated[kPhi]);
  EXPECT_TRUE(out.saturated[kPsi]);
  EXPECT_FALSE(out.saturated[kAlphaX]);
}

TEST(GouLiController, AntiWindupBoundsTheIntegrator) {
  // (a) Integral clamp: small error, unsaturated output, integral grows to its limit and stays.
  PidAxisGains g{1.0, 1.0, 0.0, 0.05, 0.1};
  const PidFeedforwardLaw law(paper_model(), uniform_config(g, Feedforward::kOff));
  GeneralizedSetpoint cmd;
  cmd.q_rad.setConstant(0.01);
  PidFeedforwardState st;
  for (int k = 0; k < 200; ++k) {
    const ControlOutput out = law.update(st, cmd, GeneralizedMeasurement{}, 1.0);
    ASSERT_LE(st.integral_Nm.cwiseAbs().maxCoeff(), 0.05);
    ASSERT_LE(out.tau_Nm.cwiseAbs().maxCoeff(), 0.1);
  }
  EXPECT_DOUBLE_EQ(st.integral_Nm(0), 0.05);
  // (b) Conditional integration: a large error saturates the output; the integral does not
  // move in the saturating direction, so the output leaves saturation as soon as the error
  // reverses (no windup delay).
  PidAxisGains big{1.0, 1.0, 0.0, kInf, 0.1};
  const PidFeedforwardLaw law2(paper_model(), uniform_config(big, Feedforward::kOff));
  PidFeedforwardState s2;
  cmd.q_rad.setConstant(1.0);
  for (int k = 0; k < 500; ++k) {
    const ControlOutput out = law2.update(s2, cmd, GeneralizedMeasurement{}, 1.0);
    ASSERT_TRUE(out.saturated[0]);
  }
  EXPECT_EQ(s2.integral_Nm, Vector7d::Zero());
  cmd.q_rad.setConstant(-0.05);
  EXPECT_LT(law2.update(s2, cmd, GeneralizedMeasurement{}, 1.0).tau_Nm(0), 0.0);
  // Integrating away from saturation is allowed: negative increments while saturated high.
  PidFeedforwardState s3;
  GeneralizedMeasurement fast;
  fast.qd_rad_s.setConstant(-1.0);  // large rate error saturates positive
  cmd.q_rad.setConstant(-0.01);     // while the angle error is negative
  (void)law2.update(s3, cmd, fast, 1.0);
  EXPECT_LT(s3.integral_Nm(0), 0.0);
}

TEST(GouLiController, RunTimeStatuses) {
  const PidFeedforwardLaw law(paper_model(),
                              uniform_config(unlimited(1.0, 1.0, 1.0), Feedforward::kFull));
  GeneralizedSetpoint cmd = some_command();
  GeneralizedMeasurement meas;
  PidFeedforwardState st;
  st.integral_Nm.setConstant(0.01);
  const PidFeedforwardState before = st;
  for (double dt : {0.0, -0.1, std::nan(""), kInf}) {
    const ControlOutput out = law.update(st, cmd, meas, dt);
    EXPECT_EQ(out.status, ControlStatus::kBadTimeStep);
    EXPECT_EQ(st.integral_Nm, before.integral_Nm);  // not advanced
    EXPECT_NE(out.tau_Nm, Vector7d::Zero());        // still computed
  }
  meas.qd_rad_s(kBetaZ) = std::nan("");
  ControlOutput out = law.update(st, cmd, meas, 0.1);
  EXPECT_EQ(out.status, ControlStatus::kNonFiniteInput);
  EXPECT_EQ(out.tau_Nm, Vector7d::Zero());
  EXPECT_EQ(st.integral_Nm, before.integral_Nm);
  meas.qd_rad_s(kBetaZ) = 0.0;
  cmd.qdd_rad_s2(kPhi) = kInf;
  EXPECT_EQ(law.update(st, cmd, meas, 0.1).status, ControlStatus::kNonFiniteInput);
}

TEST(GouLiController, BadConfigurationIsRejectedByName) {
  auto expect_rejected = [](const PidFeedforwardConfig& c, const std::string& field) {
    try {
      const PidFeedforwardLaw law(paper_model(), c);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  PidFeedforwardConfig c = uniform_config(unlimited(1, 1, 1), Feedforward::kFull);
  c.axes[2].kp_Nm_per_rad = -1.0;
  expect_rejected(c, "axes[2].kp_Nm_per_rad");
  c = uniform_config(unlimited(1, 1, 1), Feedforward::kFull);
  c.axes[5].ki_Nm_per_rad_s = std::nan("");
  expect_rejected(c, "axes[5].ki_Nm_per_rad_s");
  c = uniform_config(unlimited(1, 1, 1), Feedforward::kFull);
  c.axes[6].kd_Nm_s_per_rad = kInf;
  expect_rejected(c, "axes[6].kd_Nm_s_per_rad");
  c = uniform_config(unlimited(1, 1, 1), Feedforward::kFull);
  c.axes[0].output_limit_Nm = 0.0;
  expect_rejected(c, "axes[0].output_limit_Nm");
  c = uniform_config(unlimited(1, 1, 1), Feedforward::kFull);
  c.axes[3].integral_limit_Nm = -1.0;
  expect_rejected(c, "axes[3].integral_limit_Nm");

  auto expect_design_rejected = [](const Vector7d& J, const GainDesign& d,
                                   const std::string& field) {
    try {
      (void)design_gains(J, d);
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  const Vector7d J = nominal_axis_inertia(paper_model());
  GainDesign d;
  d.damping_ratio = 0.0;
  expect_design_rejected(J, d, "damping_ratio");
  d = GainDesign{};
  d.antenna_bandwidth_rad_s = -3.0;
  expect_design_rejected(J, d, "antenna_bandwidth_rad_s");
  d = GainDesign{};
  d.body_bandwidth_rad_s = kInf;
  expect_design_rejected(J, d, "body_bandwidth_rad_s");
  d = GainDesign{};
  d.integral_pole_ratio = -0.1;
  expect_design_rejected(J, d, "integral_pole_ratio");
  d = GainDesign{};
  d.integral_limit_fraction = 1.5;
  expect_design_rejected(J, d, "integral_limit_fraction");
  d = GainDesign{};
  d.gimbal_torque_limit_Nm = 0.0;
  expect_design_rejected(J, d, "gimbal_torque_limit_Nm");
  d = GainDesign{};
  d.body_torque_limit_Nm = std::nan("");
  expect_design_rejected(J, d, "body_torque_limit_Nm");
  Vector7d Jbad = J;
  Jbad(4) = 0.0;
  expect_design_rejected(Jbad, GainDesign{}, "axis_inertia_kg_m2[4]");
}

// The design rule places the closed-loop poles of J s^2 = u under the PID at
// (s^2 + 2 zeta w s + w^2)(s + c w): compare the polynomial coefficients, expanded here.
TEST(GouLiController, DesignRulePlacesThePoles) {
  const Vector7d J = nominal_axis_inertia(paper_model());
  GainDesign d;
  d.damping_ratio = 0.7;
  d.integral_pole_ratio = 0.25;
  const auto g = design_gains(J, d);
  for (int i = 0; i < kDof; ++i) {
    const double w = i < 3 ? d.body_bandwidth_rad_s : d.antenna_bandwidth_rad_s;
    const double z = d.damping_ratio, p3 = d.integral_pole_ratio * w;
    // (s^2 + a1 s + a0)(s + p3) = s^3 + (a1 + p3) s^2 + (a0 + a1 p3) s + a0 p3
    const double a1 = 2 * z * w, a0 = w * w;
    const PidAxisGains& a = g[static_cast<std::size_t>(i)];
    EXPECT_NEAR(a.kd_Nm_s_per_rad / J(i), a1 + p3, kExact * (a1 + p3));
    EXPECT_NEAR(a.kp_Nm_per_rad / J(i), a0 + a1 * p3, kExact * (a0 + a1 * p3));
    EXPECT_NEAR(a.ki_Nm_per_rad_s / J(i), a0 * p3, kExact * a0 * p3);
    // Roots of J s^3 + kd s^2 + kp s + ki via the companion matrix.
    Eigen::Matrix3d comp;
    comp << -a.kd_Nm_s_per_rad / J(i), -a.kp_Nm_per_rad / J(i), -a.ki_Nm_per_rad_s / J(i), 1, 0, 0,
        0, 1, 0;
    const Eigen::Vector3cd roots = comp.eigenvalues();
    double real_root = 0.0;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(roots(k).imag()) < 1e-9)
        real_root = roots(k).real();
      else
        EXPECT_NEAR(std::abs(roots(k)), w, 1e-9 * w);  // |complex pair| = w
    }
    EXPECT_NEAR(real_root, -p3, 1e-9 * w);
    EXPECT_EQ(a.output_limit_Nm, i < 3 ? d.body_torque_limit_Nm : d.gimbal_torque_limit_Nm);
    EXPECT_EQ(a.integral_limit_Nm, d.integral_limit_fraction * a.output_limit_Nm);
  }
}

// ---------------------------------------------------------------------------------------------
// Gain sweep against an independent truth: a single degree of freedom J theta'' = u + d (d a
// constant disturbance) under the law, the plant advanced exactly over each tick with the
// torque held (zero-order hold). The closed loop is the linear map
//   x_k+1 = Phi x_k + g,  x = (theta, theta', Sigma),
// whose closed-form solution x_k = x* + V Lambda^k V^-1 (x_0 - x*) is the truth.

struct SweepCase {
  double J, kp, ki, kd, dt, r, d, theta0, rate0;
};

std::ostream& operator<<(std::ostream& os, const SweepCase& c) {
  return os << "J=" << c.J << " kp=" << c.kp << " ki=" << c.ki << " kd=" << c.kd << " dt=" << c.dt;
}

SweepCase designed(double J, double w, double zeta, double c, double dt) {
  const double p3 = c * w;
  return {J,
          J * (w * w + 2 * zeta * w * p3),
          J * w * w * p3,
          J * (2 * zeta * w + p3),
          dt,
          0.1,
          0.3 * J * w * w * 0.01,
          0.02,
          -0.01};
}

class GouLiSingleAxisTruth : public ::testing::TestWithParam<SweepCase> {};

// Closed-form discrete response at tick k.
Eigen::Vector3d discrete_truth(const SweepCase& c, int k) {
  const double h1 = c.dt / c.J, h2 = c.dt * c.dt / (2 * c.J);
  Eigen::Matrix3d Phi;
  Eigen::Vector3d g;
  // u = kp (r - theta) - kd theta' + Sigma
  Phi << 1 - h2 * c.kp, c.dt - h2 * c.kd, h2,  //
      -h1 * c.kp, 1 - h1 * c.kd, h1,           //
      -c.ki * c.dt, 0, 1;
  g << h2 * (c.kp * c.r + c.d), h1 * (c.kp * c.r + c.d), c.ki * c.dt * c.r;
  const Eigen::Vector3d x_star = (Eigen::Matrix3d::Identity() - Phi).lu().solve(g);
  const Eigen::EigenSolver<Eigen::Matrix3d> es(Phi);
  const Eigen::Matrix3cd V = es.eigenvectors();
  Eigen::Vector3cd lk;
  for (int i = 0; i < 3; ++i) lk(i) = std::pow(es.eigenvalues()(i), k);
  const Eigen::Vector3d x0(c.theta0, c.rate0, 0.0);
  const Eigen::Vector3cd y =
      V * lk.asDiagonal() * V.inverse() * (x0 - x_star).cast<std::complex<double>>();
  return x_star + y.real();
}

// Closed-form continuous response (the limit dt -> 0): x(t) = x* + V e^{Lambda t} V^-1 (x0-x*).
Eigen::Vector3d continuous_truth(const SweepCase& c, double t) {
  Eigen::Matrix3d A;
  A << 0, 1, 0, -c.kp / c.J, -c.kd / c.J, 1 / c.J, -c.ki, 0, 0;
  const Eigen::Vector3d x_star(c.r, 0.0, -c.d);
  const Eigen::EigenSolver<Eigen::Matrix3d> es(A);
  const Eigen::Matrix3cd V = es.eigenvectors();
  Eigen::Vector3cd e;
  for (int i = 0; i < 3; ++i) e(i) = std::exp(es.eigenvalues()(i) * t);
  const Eigen::Vector3d x0(c.theta0, c.rate0, 0.0);
  const Eigen::Vector3cd y =
      V * e.asDiagonal() * V.inverse() * (x0 - x_star).cast<std::complex<double>>();
  return x_star + y.real();
}

struct SimResult {
  double worst_discrete = 0.0;  // vs discrete_truth over the run
  Eigen::Vector3d final_state;
};

SimResult simulate(const SweepCase& c, int axis, double duration_s) {
  PidFeedforwardConfig cfg;  // every other axis: zero gains, nothing happens there
  cfg.axes.fill(PidAxisGains{0.0, 0.0, 0.0, kInf, kInf});
  cfg.axes[static_cast<std::size_t>(axis)] = unlimited(c.kp, c.ki, c.kd);
  cfg.feedforward = Feedforward::kOff;
  const PidFeedforwardLaw law(paper_model(), cfg);
  PidFeedforwardState st;
  GeneralizedSetpoint cmd;
  cmd.q_rad(axis) = c.r;
  double th = c.theta0, w = c.rate0;
  const int n = static_cast<int>(std::lround(duration_s / c.dt));
  SimResult res;
  for (int k = 0; k <= n; ++k) {
    const Eigen::Vector3d truth = discrete_truth(c, k);
    res.worst_discrete =
        std::max({res.worst_discrete, std::abs(th - truth(0)), std::abs(w - truth(1)),
                  std::abs(st.integral_Nm(axis) - truth(2))});
    if (k == n) break;
    GeneralizedMeasurement meas;
    meas.q_rad(axis) = th;
    meas.qd_rad_s(axis) = w;
    const double u = law.update(st, cmd, meas, c.dt).tau_Nm(axis);
    th += c.dt * w + c.dt * c.dt / (2 * c.J) * (u + c.d);
    w += c.dt / c.J * (u + c.d);
  }
  res.final_state << th, w, st.integral_Nm(axis);
  return res;
}

TEST_P(GouLiSingleAxisTruth, MatchesTheClosedFormDiscreteResponse) {
  const SweepCase c = GetParam();
  for (int axis : {kTheta, kBetaZ}) {
    const SimResult r = simulate(c, axis, 40.0);
    EXPECT_LT(r.worst_discrete, kTruth) << c;
    std::printf("[ pid ] %s axis %d: worst |sim - closed form| = %.3g\n",
                ::testing::PrintToString(c).c_str(), axis, r.worst_discrete);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Gains, GouLiSingleAxisTruth,
    ::testing::Values(designed(190.0, 0.3, 0.8, 0.2, 0.1),   // body, the default rule
                      designed(190.0, 0.3, 0.5, 0.3, 0.05),  // body, lightly damped
                      designed(224.0, 0.2, 1.3, 0.1, 0.2),   // body, overdamped, slow tick
                      designed(1.74, 3.0, 0.8, 0.2, 0.05),   // gimbal, the default rule
                      designed(1.74, 3.0, 0.6, 0.4, 0.02),   // gimbal, fast tick
                      designed(1.74, 5.0, 1.1, 0.15, 0.01),  // gimbal, wide band
                      designed(1.74, 1.0, 0.7, 0.2, 0.1),    // gimbal, narrow band
                      SweepCase{10.0, 4.0, 0.5, 6.0, 0.05, -0.2, 0.01, 0.0, 0.0}));  // raw

// As dt -> 0 the discrete loop converges to the continuous PID (first order in dt).
TEST(GouLiController, DiscreteLoopConvergesToTheContinuousStepResponse) {
  double prev = 0.0;
  for (double dt : {0.04, 0.02, 0.01, 0.005}) {
    const SweepCase c = designed(1.74, 3.0, 0.8, 0.2, dt);
    double worst = 0.0;
    const int n = static_cast<int>(std::lround(6.0 / dt));
    for (int k = 0; k <= n; k += 10) {
      worst = std::max(
          worst,
          (discrete_truth(c, k) - continuous_truth(c, k * dt)).head<1>().cwiseAbs().maxCoeff());
    }
    std::printf("[ pid ] dt = %.3f s: max |theta_discrete - theta_continuous| = %.3g rad\n", dt,
                worst);
    EXPECT_LT(worst, 0.1 * dt);  // named: first-order discretisation bound for this case
    if (prev > 0.0) {
      EXPECT_GT(prev / worst, 1.6);
      EXPECT_LT(prev / worst, 2.5);
    }
    prev = worst;
  }
}

// ---------------------------------------------------------------------------------------------
// 7-DOF closed loop on the section 3 scenario. The plant is M(q) q'' = tau with M the full
// inertia of eq. (11) (velocity-product terms ignored - acceptable only in this unit test; the
// testbed's plant keeps them), the law's feedforward from the simplified eq. (10) at the
// commanded angles, as in the paper. The torque is held over each tick and the plant integrated
// with RK4 substeps.

struct LoopStats {
  Vector7d max_abs_error = Vector7d::Zero();
  Vector7d rms_error = Vector7d::Zero();
  Vector7d max_abs_torque = Vector7d::Zero();
};

LoopStats run_section3(Feedforward ff, InertiaModel ff_model, double dt) {
  const ThreeBodyModel& model = paper_model();
  PidFeedforwardConfig cfg;
  cfg.axes = design_gains(nominal_axis_inertia(model), GainDesign{});
  cfg.feedforward = ff;
  cfg.feedforward_model = ff_model;
  const PidFeedforwardLaw law(model, cfg);
  const CommandGenerator gen(paper_section3_command());
  PidFeedforwardState st;
  Vector7d q = Vector7d::Zero(), qd = Vector7d::Zero();
  auto accel = [&](const Vector7d& qq, const Vector7d& tau) -> Vector7d {
    return model.inertia_full(qq).ldlt().solve(tau);
  };
  constexpr int kSub = 4;
  const double h = dt / kSub;
  const int n = static_cast<int>(std::lround(70.0 / dt));
  LoopStats s;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    const GeneralizedSetpoint cmd = gen.at(t);
    const ControlOutput out = law.update(st, cmd, {q, qd}, dt);
    const Vector7d e = cmd.q_rad - q;
    s.max_abs_error = s.max_abs_error.cwiseMax(e.cwiseAbs());
    s.rms_error += e.cwiseProduct(e);
    s.max_abs_torque = s.max_abs_torque.cwiseMax(out.tau_Nm.cwiseAbs());
    for (int j = 0; j < kSub; ++j) {  // RK4 on (q, qd) with tau held
      const Vector7d k1v = qd, k1a = accel(q, out.tau_Nm);
      const Vector7d k2v = qd + 0.5 * h * k1a, k2a = accel(q + 0.5 * h * k1v, out.tau_Nm);
      const Vector7d k3v = qd + 0.5 * h * k2a, k3a = accel(q + 0.5 * h * k2v, out.tau_Nm);
      const Vector7d k4v = qd + h * k3a, k4a = accel(q + h * k3v, out.tau_Nm);
      q += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
      qd += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
    }
  }
  s.rms_error = (s.rms_error / n).cwiseSqrt();
  return s;
}

TEST(GouLiClosedLoop, FeedforwardReducesTheTrackingErrorOfTheFig2Command) {
  constexpr double dt = 0.05;  // 20 Hz control
  const LoopStats off = run_section3(Feedforward::kOff, InertiaModel::kSimplified, dt);
  const LoopStats diag = run_section3(Feedforward::kDiagonal, InertiaModel::kSimplified, dt);
  const LoopStats full = run_section3(Feedforward::kFull, InertiaModel::kSimplified, dt);
  const LoopStats full11 = run_section3(Feedforward::kFull, InertiaModel::kFull, dt);
  const char* names[kDof] = {"phi", "theta", "psi", "alpha_x", "beta_x", "alpha_z", "beta_z"};
  std::printf(
      "[ loop ] max |error| [deg]: PID only | D only | D+U eq.10 | D+U eq.11"
      "  (ratio D+U eq.10 / PID only)\n");
  for (int i = 0; i < kDof; ++i) {
    std::printf("[ loop ] %-8s %10.3e | %10.3e | %10.3e | %10.3e  (%.4f)\n", names[i],
                off.max_abs_error(i) / kDeg, diag.max_abs_error(i) / kDeg,
                full.max_abs_error(i) / kDeg, full11.max_abs_error(i) / kDeg,
                full.max_abs_error(i) / off.max_abs_error(i));
  }
  std::printf(
      "[ loop ] max |tau| with D+U eq.10 [N m]: body %.4f %.4f %.4f, gimbals %.4f %.4f "
      "%.4f %.4f\n",
      full.max_abs_torque(0), full.max_abs_torque(1), full.max_abs_torque(2),
      full.max_abs_torque(3), full.max_abs_torque(4), full.max_abs_torque(5),
      full.max_abs_torque(6));
  for (int i = 0; i < kDof; ++i) {
    // Every degree of freedom tracks better with the full feedforward (named bound: at least
    // 5x on the maximum error), and the full feedforward is never worse than the diagonal one.
    EXPECT_LT(full.max_abs_error(i), 0.2 * off.max_abs_error(i)) << names[i];
    EXPECT_LE(full.rms_error(i), diag.rms_error(i) * 1.0001) << names[i];
    EXPECT_LT(full11.max_abs_error(i), 0.2 * off.max_abs_error(i)) << names[i];
  }
  // Without feedforward the slews disturb the body; the torques stay inside the limits.
  EXPECT_GT(off.max_abs_error.head<3>().maxCoeff(), 1e-5);
  EXPECT_LT(full.max_abs_torque.head<3>().maxCoeff(), GainDesign{}.body_torque_limit_Nm);
  EXPECT_LT(full.max_abs_torque.tail<4>().maxCoeff(), GainDesign{}.gimbal_torque_limit_Nm);
}

// ---------------------------------------------------------------------------------------------

TEST(GouLiController, UpdateAllocatesNothingAndReplaysBitForBit) {
  PidFeedforwardConfig cfg;
  cfg.axes = design_gains(nominal_axis_inertia(paper_model()), GainDesign{});
  cfg.feedforward = Feedforward::kFull;
  cfg.feedforward_model = InertiaModel::kFull;
  const PidFeedforwardLaw law(paper_model(), cfg);
  const CommandGenerator gen(paper_section3_command());
  GeneralizedSetpoint cmd;
  GeneralizedMeasurement meas;
  PidFeedforwardState a, b;
  Vector7d sum_a = Vector7d::Zero();
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {
    gen.sample(0.05 * k, cmd);
    meas.q_rad = cmd.q_rad * 0.99;
    meas.qd_rad_s = cmd.qd_rad_s * 1.01;
    const ControlOutput out = law.update(a, cmd, meas, 0.05);
    sum_a += out.tau_Nm;
  }
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  Vector7d sum_b = Vector7d::Zero();
  for (int k = 0; k < 1000; ++k) {
    gen.sample(0.05 * k, cmd);
    meas.q_rad = cmd.q_rad * 0.99;
    meas.qd_rad_s = cmd.qd_rad_s * 1.01;
    sum_b += law.update(b, cmd, meas, 0.05).tau_Nm;
  }
  EXPECT_EQ(sum_a, sum_b);
  EXPECT_EQ(a.integral_Nm, b.integral_Nm);
}

TEST(GouLiController, CountingOperatorNewSeesAllocations) {
  const long before = g_allocations.load();
  auto* p = new int(3);
  delete p;
  EXPECT_EQ(g_allocations.load() - before, 1);
}

}  // namespace
}  // namespace hil::adcs::gou_li
