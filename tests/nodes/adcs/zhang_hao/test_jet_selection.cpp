// Fuel-optimal jet selection (seed 001 eqs. 1-15) against an independent truth: a dense
// two-phase tableau simplex with Bland's rule, written here and sharing no code with the
// support enumeration under test. Plus the optimality certificate of eqs. (6)-(12) (every
// other jet's coordinates in the chosen basis sum to at most 1), degenerate jet sets,
// infeasible momenta, and the free-attitude optimum of eqs. (13)-(15).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "nodes/adcs/zhang_hao/jet_selection.hpp"

namespace hil::adcs::zhang_hao {
namespace {

constexpr double kOptimumTol = 1e-9;      // relative agreement of optimal total on-time
constexpr double kResidualTol = 1e-9;     // |sum dt m - p| relative to |p| + max|m| f
constexpr double kCertificateTol = 1e-8;  // slack allowed in alpha + beta + gamma <= 1
constexpr double kRotationTol = 1e-12;

// ---- truth: dense two-phase simplex, min 1^T x s.t. M x = p, x >= 0 ----------------------
struct LpTruth {
  bool feasible = false;
  double objective = 0.0;
  std::vector<double> x;
};

LpTruth simplex_truth(const std::vector<Eigen::Vector3d>& m, const Eigen::Vector3d& p) {
  const int n = static_cast<int>(m.size());
  const int rows = 3, cols = n + rows;  // structural + artificial
  std::vector<std::vector<double>> T(rows,
                                     std::vector<double>(static_cast<std::size_t>(cols) + 1, 0.0));
  std::vector<int> basis(rows);
  auto at = [&](int r, int c) -> double& {
    return T[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)];
  };
  for (int r = 0; r < rows; ++r) {
    const double s = p[r] < 0.0 ? -1.0 : 1.0;
    for (int j = 0; j < n; ++j) at(r, j) = s * m[static_cast<std::size_t>(j)][r];
    at(r, n + r) = 1.0;
    at(r, cols) = s * p[r];
    basis[static_cast<std::size_t>(r)] = n + r;
  }
  auto pivot = [&](int pr, int pc) {
    const double piv = at(pr, pc);
    for (int c = 0; c <= cols; ++c) at(pr, c) /= piv;
    for (int r = 0; r < rows; ++r) {
      if (r == pr) continue;
      const double f = at(r, pc);
      if (f == 0.0) continue;
      for (int c = 0; c <= cols; ++c) at(r, c) -= f * at(pr, c);
    }
    basis[static_cast<std::size_t>(pr)] = pc;
  };
  const double eps = 1e-11;
  auto run = [&](const std::vector<double>& cost, int allowed) {
    for (int iter = 0; iter < 100000; ++iter) {
      int enter = -1;
      for (int j = 0; j < allowed && enter < 0; ++j) {
        double d = cost[static_cast<std::size_t>(j)];
        for (int r = 0; r < rows; ++r)
          d -= cost[static_cast<std::size_t>(basis[static_cast<std::size_t>(r)])] * at(r, j);
        if (d < -eps) enter = j;  // Bland: lowest index
      }
      if (enter < 0) return;
      int leave = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int r = 0; r < rows; ++r) {
        if (at(r, enter) > eps) {
          const double ratio = at(r, cols) / at(r, enter);
          if (ratio < best - 1e-15 ||
              (std::abs(ratio - best) <= 1e-15 && leave >= 0 &&
               basis[static_cast<std::size_t>(r)] < basis[static_cast<std::size_t>(leave)])) {
            best = ratio;
            leave = r;
          }
        }
      }
      if (leave < 0) return;  // unbounded: cannot happen, the objective is >= 0
      pivot(leave, enter);
    }
  };
  // Phase I: minimise the sum of the artificials.
  std::vector<double> c1(static_cast<std::size_t>(cols), 0.0);
  for (int r = 0; r < rows; ++r) c1[static_cast<std::size_t>(n + r)] = 1.0;
  run(c1, cols);
  double infeas = 0.0;
  for (int r = 0; r < rows; ++r) {
    if (basis[static_cast<std::size_t>(r)] >= n) infeas += at(r, cols);
  }
  LpTruth out;
  if (infeas > 1e-9 * (1.0 + p.norm())) return out;
  // Drive zero-level artificials out of the basis (rows left are redundant and stay at 0).
  for (int r = 0; r < rows; ++r) {
    if (basis[static_cast<std::size_t>(r)] < n) continue;
    for (int j = 0; j < n; ++j) {
      if (std::abs(at(r, j)) > 1e-9) {
        pivot(r, j);
        break;
      }
    }
  }
  // Phase II: minimise the total on-time; artificials may not re-enter.
  std::vector<double> c2(static_cast<std::size_t>(cols), 0.0);
  for (int j = 0; j < n; ++j) c2[static_cast<std::size_t>(j)] = 1.0;
  run(c2, n);
  out.feasible = true;
  out.x.assign(static_cast<std::size_t>(n), 0.0);
  for (int r = 0; r < rows; ++r) {
    const int b = basis[static_cast<std::size_t>(r)];
    if (b < n) out.x[static_cast<std::size_t>(b)] = at(r, cols);
  }
  for (double v : out.x) out.objective += v;
  return out;
}

// ---- random cases --------------------------------------------------------------------------
Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::Vector3d v;
  do {
    v = Eigen::Vector3d(g(rng), g(rng), g(rng));
  } while (v.norm() < 1e-3);
  return v.normalized();
}

struct Case {
  std::vector<Eigen::Vector3d> m;
  Eigen::Vector3d p;
};

Case random_case(std::mt19937_64& rng, int index) {
  std::uniform_int_distribution<int> n_dist(4, 10);
  std::uniform_real_distribution<double> mag(0.3, 2.0), pmag(0.1, 3.0), w(0.0, 1.0);
  Case c;
  const int n = n_dist(rng);
  for (int i = 0; i < n; ++i) c.m.push_back(mag(rng) * random_unit(rng));
  if (index % 2 == 0) {
    c.p = pmag(rng) * random_unit(rng);  // may or may not be in the cone
  } else {
    c.p.setZero();  // a positive combination: feasible by construction
    for (const auto& mi : c.m) c.p += w(rng) * w(rng) * mi;
    if (c.p.norm() < 1e-6) c.p = c.m[0];
  }
  return c;
}

double max_norm(const std::vector<Eigen::Vector3d>& m) {
  double r = 0.0;
  for (const auto& v : m) r = std::max(r, v.norm());
  return r;
}

TEST(JetSelection, MatchesDenseSimplexOn500RandomCases) {
  std::mt19937_64 rng(0x5eed001);
  int feasible = 0, infeasible = 0, three_jet = 0;
  for (int k = 0; k < 500; ++k) {
    const Case c = random_case(rng, k);
    const JetSelection s = select_jets(c.m, c.p);
    const LpTruth truth = simplex_truth(c.m, c.p);
    SCOPED_TRACE("case " + std::to_string(k) + ", n = " + std::to_string(c.m.size()));
    ASSERT_NE(s.status, JetSelectionStatus::invalid_input);
    ASSERT_EQ(s.status == JetSelectionStatus::ok, truth.feasible);
    if (!truth.feasible) {
      ++infeasible;
      EXPECT_EQ(s.active_count, 0u);
      EXPECT_EQ(s.total_on_time_s, 0.0);
      continue;
    }
    ++feasible;
    EXPECT_NEAR(s.total_on_time_s, truth.objective, kOptimumTol * std::max(1.0, truth.objective));
    // The 3-jet property and a genuine solution of eq. (1).
    ASSERT_LE(s.active_count, 3u);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double total = 0.0;
    std::size_t positive = 0;
    for (std::size_t i = 0; i < c.m.size(); ++i) {
      EXPECT_GE(s.on_time_s[i], 0.0);
      sum += s.on_time_s[i] * c.m[i];
      total += s.on_time_s[i];
      positive += s.on_time_s[i] > 0.0;
    }
    EXPECT_EQ(positive, s.active_count);
    EXPECT_NEAR(total, s.total_on_time_s, 1e-12 * std::max(1.0, total));
    EXPECT_LE((sum - c.p).norm(), kResidualTol * (c.p.norm() + max_norm(c.m) * total));
    // Eqs. (6)-(12): in the basis {m_j, m_k, m_l} every other jet i has
    // alpha_i + beta_i + gamma_i <= 1, i.e. the dual y = B^-T 1 satisfies m_i . y <= 1.
    if (s.active_count == 3) {
      ++three_jet;
      Eigen::Matrix3d B;
      for (int col = 0; col < 3; ++col) B.col(col) = c.m[s.active[static_cast<std::size_t>(col)]];
      const Eigen::Vector3d y = B.transpose().fullPivLu().solve(Eigen::Vector3d::Ones());
      for (std::size_t i = 0; i < c.m.size(); ++i) {
        const Eigen::Vector3d coords = B.fullPivLu().solve(c.m[i]);  // (alpha, beta, gamma)
        EXPECT_LE(coords.sum(), 1.0 + kCertificateTol) << "jet " << i;
        EXPECT_NEAR(coords.sum(), c.m[i].dot(y), 1e-9);
      }
    }
  }
  // The sweep must exercise both outcomes and the 3-jet optimum substantially.
  EXPECT_GT(feasible, 300);
  EXPECT_GT(infeasible, 20);
  EXPECT_GT(three_jet, 100);
}

TEST(JetSelection, ZeroMomentumFiresNothing) {
  const std::vector<Eigen::Vector3d> m{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, -1, -1}};
  const JetSelection s = select_jets(m, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.status, JetSelectionStatus::ok);
  EXPECT_EQ(s.active_count, 0u);
  EXPECT_EQ(s.total_on_time_s, 0.0);
}

TEST(JetSelection, InvalidInputIsReported) {
  const std::vector<Eigen::Vector3d> none;
  EXPECT_EQ(select_jets(none, Eigen::Vector3d(1, 0, 0)).status, JetSelectionStatus::invalid_input);
  const std::vector<Eigen::Vector3d> too_many(kMaxJets + 1, Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(select_jets(too_many, Eigen::Vector3d(1, 0, 0)).status,
            JetSelectionStatus::invalid_input);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Eigen::Vector3d> bad{{1, 0, 0}, {nan, 0, 0}};
  EXPECT_EQ(select_jets(bad, Eigen::Vector3d(1, 0, 0)).status, JetSelectionStatus::invalid_input);
  const std::vector<Eigen::Vector3d> good{{1, 0, 0}};
  EXPECT_EQ(select_jets(good, Eigen::Vector3d(nan, 0, 0)).status,
            JetSelectionStatus::invalid_input);
}

TEST(JetSelection, InfeasibleMomentumIsReportedWithNoFiring) {
  // Four jets all with m_z >= 0: nothing can remove momentum along -z.
  const std::vector<Eigen::Vector3d> m{{1, 0, 0.2}, {0, 1, 0.2}, {-1, 0, 0.2}, {0, -1, 0.2}};
  const JetSelection s = select_jets(m, Eigen::Vector3d(0.1, 0.2, -1.0));
  EXPECT_EQ(s.status, JetSelectionStatus::infeasible);
  EXPECT_EQ(s.active_count, 0u);
  for (double t : s.on_time_s) EXPECT_EQ(t, 0.0);
}

TEST(JetSelection, CoplanarJetsUseTwoJetSupports) {
  // Rank-2 set (all in the x-y plane): every 3-jet support is singular.
  const std::vector<Eigen::Vector3d> m{{1, 0, 0}, {0, 1, 0}, {-1, -1, 0}, {2, 2, 0}};
  const JetSelection in_plane = select_jets(m, Eigen::Vector3d(1, 3, 0));
  ASSERT_EQ(in_plane.status, JetSelectionStatus::ok);
  // The optimum is a 2-jet support; the simplex gives its cost.
  const LpTruth truth = simplex_truth(m, Eigen::Vector3d(1, 3, 0));
  ASSERT_TRUE(truth.feasible);
  EXPECT_NEAR(in_plane.total_on_time_s, truth.objective, kOptimumTol);
  EXPECT_LE(in_plane.active_count, 2u);
  EXPECT_EQ(select_jets(m, Eigen::Vector3d(1, 3, 0.5)).status, JetSelectionStatus::infeasible);
}

TEST(JetSelection, CollinearJetsPreferTheStrongest) {
  const std::vector<Eigen::Vector3d> m{{1, 0, 0}, {2, 0, 0}, {-1, 0, 0}, {0, 1, 0}};
  const JetSelection s = select_jets(m, Eigen::Vector3d(3, 0, 0));
  ASSERT_EQ(s.status, JetSelectionStatus::ok);
  EXPECT_EQ(s.active_count, 1u);
  EXPECT_EQ(s.active[0], 1u);
  EXPECT_NEAR(s.total_on_time_s, 1.5, 1e-15);
  // p on the boundary of the cone (no y jet pointing -y): infeasible beyond it.
  EXPECT_EQ(select_jets(m, Eigen::Vector3d(1, -0.1, 0)).status, JetSelectionStatus::infeasible);
}

TEST(JetSelection, SixAxisJetsCostTheL1Norm) {
  const double tau = 2.0;
  std::vector<Eigen::Vector3d> torque;
  for (int i = 0; i < 3; ++i) {
    torque.push_back(tau * Eigen::Vector3d::Unit(i));
    torque.push_back(-tau * Eigen::Vector3d::Unit(i));
  }
  std::mt19937_64 rng(61);
  for (int k = 0; k < 50; ++k) {
    const Eigen::Vector3d H = 3.0 * random_unit(rng);
    const JetSelection s = select_jets_to_remove(torque, H);
    ASSERT_EQ(s.status, JetSelectionStatus::ok);
    EXPECT_NEAR(s.total_on_time_s * tau, H.lpNorm<1>(), 1e-12);
    // The on-times remove H: sum dt tau = -H.
    Eigen::Vector3d delivered = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < 6; ++i) delivered += s.on_time_s[i] * torque[i];
    EXPECT_LE((delivered + H).norm(), 1e-12);
  }
}

// ---- eqs. (13)-(15): the attitude choice ---------------------------------------------------
TEST(OptimalAttitude, SingleStrongestJetAndNeverWorseThanFixedAttitude) {
  std::mt19937_64 rng(1315);
  for (int k = 0; k < 500; ++k) {
    const Case c = random_case(rng, k);
    const Eigen::Quaterniond q_BN(Eigen::AngleAxisd(2.0 * (k % 7) / 7.0, random_unit(rng)));
    const AttitudeChoice a = optimal_attitude(c.m, c.p, q_BN);
    ASSERT_TRUE(a.valid);
    SCOPED_TRACE("case " + std::to_string(k));
    std::size_t strongest = 0;
    for (std::size_t i = 1; i < c.m.size(); ++i) {
      if (c.m[i].norm() > c.m[strongest].norm()) strongest = i;
    }
    EXPECT_EQ(a.jet, strongest);
    const Eigen::Vector3d m_hat = c.m[strongest].normalized();
    EXPECT_NEAR(a.on_time_s, c.p.norm() / c.m[strongest].norm(), 1e-15 * a.on_time_s + 1e-300);
    // The turn carries m_max onto p, and is the shortest one.
    EXPECT_LE((a.q_turn * m_hat - c.p.normalized()).norm(), kRotationTol * 10);
    EXPECT_NEAR(a.angle_rad, std::acos(std::clamp(m_hat.dot(c.p.normalized()), -1.0, 1.0)), 1e-7);
    EXPECT_NEAR(Eigen::AngleAxisd(a.q_turn).angle(), a.angle_rad, 1e-12);
    // Inertial check: at q_target, m_max points along the (inertially fixed) momentum.
    const Eigen::Vector3d p_N = q_BN * c.p;
    EXPECT_LE((a.q_target_BN * m_hat - p_N.normalized()).norm(), kRotationTol * 10);
    // In the turned body frame the momentum reads |p| m_max_hat and the fixed-attitude optimum
    // there is the single strongest jet: eq. (15)'s global optimum.
    const Eigen::Vector3d p_turned = a.q_turn.conjugate() * c.p;
    const JetSelection there = select_jets(c.m, p_turned);
    ASSERT_EQ(there.status, JetSelectionStatus::ok);
    EXPECT_NEAR(there.total_on_time_s, a.on_time_s, kOptimumTol * std::max(1.0, a.on_time_s));
    const JetSelection here = select_jets(c.m, c.p);
    if (here.status == JetSelectionStatus::ok) {
      EXPECT_LE(a.on_time_s, here.total_on_time_s * (1.0 + 1e-12));
    }
  }
}

TEST(OptimalAttitude, AntiparallelAndParallelMomentum) {
  const std::vector<Eigen::Vector3d> m{{2, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, -1, -1}};
  const AttitudeChoice anti =
      optimal_attitude(m, Eigen::Vector3d(-4, 0, 0), Eigen::Quaterniond::Identity());
  ASSERT_TRUE(anti.valid);
  EXPECT_NEAR(anti.angle_rad, std::numbers::pi, 1e-15);
  EXPECT_NEAR(anti.axis_B.dot(Eigen::Vector3d::UnitX()), 0.0, 1e-15);
  EXPECT_LE((anti.q_turn * Eigen::Vector3d::UnitX() + Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(anti.on_time_s, 2.0);
  const AttitudeChoice same =
      optimal_attitude(m, Eigen::Vector3d(4, 0, 0), Eigen::Quaterniond::Identity());
  ASSERT_TRUE(same.valid);
  EXPECT_EQ(same.angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(same.on_time_s, 2.0);
  EXPECT_FALSE(optimal_attitude(m, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).valid);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
