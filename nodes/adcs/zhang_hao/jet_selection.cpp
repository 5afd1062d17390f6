#include "nodes/adcs/zhang_hao/jet_selection.hpp"

#include <algorithm>
#include <cmath>

namespace hil::adcs::zhang_hao {

namespace {

struct Candidate {
  std::array<std::size_t, 3> idx{};
  std::array<double, 3> dt{};
  std::size_t size = 0;
};

// Clamps rounding-level negative coefficients to zero and accepts the candidate only if it
// still reproduces p: a truly negative coefficient, or p outside the support's span, leaves a
// residual far above rounding.
bool accept(std::span<const Eigen::Vector3d> m, const Eigen::Vector3d& p, double max_m,
            const JetSelectionTolerances& tol, Candidate& c, double& cost, double& residual) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  cost = 0.0;
  for (std::size_t k = 0; k < c.size; ++k) {
    if (!(c.dt[k] >= 0.0)) c.dt[k] = 0.0;  // also catches NaN from a near-singular solve
    sum += c.dt[k] * m[c.idx[k]];
    cost += c.dt[k];
  }
  residual = (sum - p).norm();
  return std::isfinite(cost) && residual <= tol.residual * (p.norm() + max_m * cost);
}

}  // namespace

JetSelection select_jets(std::span<const Eigen::Vector3d> m, const Eigen::Vector3d& p,
                         const JetSelectionTolerances& tol) noexcept {
  JetSelection out;
  const std::size_t n = m.size();
  if (n == 0 || n > kMaxJets || !p.allFinite()) return out;  // invalid_input
  std::array<double, kMaxJets> norm{};
  double max_m = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!m[i].allFinite()) return out;
    norm[i] = m[i].norm();
    max_m = std::max(max_m, norm[i]);
  }
  if (p.isZero(0.0)) {
    out.status = JetSelectionStatus::ok;
    return out;
  }

  bool found = false;
  double best_cost = 0.0, best_residual = 0.0;
  Candidate best;
  auto consider = [&](Candidate c) {
    double cost = 0.0, residual = 0.0;
    if (!accept(m, p, max_m, tol, c, cost, residual)) return;
    // Supports are visited by size, then lexicographically: only a strictly cheaper candidate
    // replaces the incumbent, which gives the documented tie rule.
    if (!found || cost < best_cost * (1.0 - 1e-12)) {
      found = true;
      best = c;
      best_cost = cost;
      best_residual = residual;
    }
  };

  // One jet: p along +m_i.
  for (std::size_t i = 0; i < n; ++i) {
    if (norm[i] == 0.0) continue;
    Candidate c;
    c.size = 1;
    c.idx = {i, 0, 0};
    c.dt[0] = m[i].dot(p) / (norm[i] * norm[i]);
    consider(c);
  }
  // Two independent jets: least squares in their plane (normal equations, Cramer's rule).
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double cross = m[i].cross(m[j]).norm();
      if (!(cross > tol.independence * norm[i] * norm[j])) continue;
      const double a11 = m[i].squaredNorm(), a22 = m[j].squaredNorm(), a12 = m[i].dot(m[j]);
      const double b1 = m[i].dot(p), b2 = m[j].dot(p);
      const double det = a11 * a22 - a12 * a12;
      Candidate c;
      c.size = 2;
      c.idx = {i, j, 0};
      c.dt[0] = (b1 * a22 - b2 * a12) / det;
      c.dt[1] = (a11 * b2 - a12 * b1) / det;
      consider(c);
    }
  }
  // Three independent jets: the unique solution (Cramer's rule with triple products).
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      for (std::size_t k = j + 1; k < n; ++k) {
        const Eigen::Vector3d jk = m[j].cross(m[k]);
        const double det = m[i].dot(jk);
        if (!(std::abs(det) > tol.independence * norm[i] * norm[j] * norm[k])) continue;
        Candidate c;
        c.size = 3;
        c.idx = {i, j, k};
        c.dt[0] = p.dot(jk) / det;
        c.dt[1] = m[i].dot(p.cross(m[k])) / det;
        c.dt[2] = m[i].dot(m[j].cross(p)) / det;
        consider(c);
      }
    }
  }

  if (!found) {
    out.status = JetSelectionStatus::infeasible;
    return out;
  }
  out.status = JetSelectionStatus::ok;
  for (std::size_t k = 0; k < best.size; ++k) {
    if (best.dt[k] > 0.0) {
      out.on_time_s[best.idx[k]] = best.dt[k];
      out.active[out.active_count++] = best.idx[k];
    }
  }
  out.total_on_time_s = best_cost;
  out.residual_Nms = best_residual;
  return out;
}

JetSelection select_jets_to_remove(std::span<const Eigen::Vector3d> torque_B,
                                   const Eigen::Vector3d& H_B,
                                   const JetSelectionTolerances& tol) noexcept {
  if (torque_B.size() > kMaxJets) return {};
  std::array<Eigen::Vector3d, kMaxJets> m{};
  for (std::size_t i = 0; i < torque_B.size(); ++i) m[i] = -torque_B[i];
  return select_jets(std::span<const Eigen::Vector3d>(m.data(), torque_B.size()), H_B, tol);
}

AttitudeChoice optimal_attitude(std::span<const Eigen::Vector3d> m, const Eigen::Vector3d& p,
                                const Eigen::Quaterniond& q_BN) noexcept {
  AttitudeChoice out;
  out.q_target_BN = q_BN;
  if (m.empty() || m.size() > kMaxJets || !p.allFinite()) return out;
  double best = 0.0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    if (!m[i].allFinite()) return out;
    const double n = m[i].norm();
    if (n > best) {
      best = n;
      out.jet = i;
    }
  }
  const double p_norm = p.norm();
  if (best == 0.0 || p_norm == 0.0) return out;

  const Eigen::Vector3d a = m[out.jet] / best, b = p / p_norm;
  const Eigen::Vector3d axb = a.cross(b);
  const double s = axb.norm(), c = a.dot(b);
  if (s > 1e-12) {
    out.axis_B = axb / s;
  } else {
    // Parallel or antiparallel: any axis perpendicular to a; take the one built from the body
    // axis least aligned with a.
    Eigen::Index k = 0;
    a.cwiseAbs().minCoeff(&k);
    out.axis_B = a.cross(Eigen::Vector3d::Unit(k)).normalized();
  }
  out.angle_rad = std::atan2(s, c);
  out.q_turn = Eigen::Quaterniond(Eigen::AngleAxisd(out.angle_rad, out.axis_B));
  out.q_target_BN = (q_BN * out.q_turn).normalized();
  out.on_time_s = p_norm / best;
  out.valid = true;
  return out;
}

}  // namespace hil::adcs::zhang_hao
