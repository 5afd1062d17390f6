// Multibody plant: conservation laws over long runs, the generalized inertia against seed 000's
// printed eqs. (10)/(11), reduction to one rigid body and to the gyrostat, determinism. Each
// test states its error bound and why.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <numbers>
#include <random>

#include "nodes/common/spacecraft.hpp"
#include "nodes/dynamics/gyrostat.hpp"
#include "nodes/dynamics/multibody/multibody.hpp"
#include "tests/support/temp_dir.hpp"

using namespace hil;
using multibody::MultibodyInput;
using multibody::MultibodyModel;
using multibody::MultibodyState;
using multibody::MultibodyWorkspace;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

config::SpacecraftModel gou_li() {
  return config::load_spacecraft(test::source_path("config/spacecraft/gou_li_three_body.yaml"));
}

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return s;
}
Eigen::Matrix3d R1(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
Eigen::Matrix3d R2(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}

// A general tree: body with an offset centre of mass and three skew rotors; appendage "arm"
// with three joints and a rotated mount; "hand" hinged to "arm" (a chain); "panel" with two
// joints on the body. The arm's three axes are coplanar (gimbal lock, singular mass matrix)
// only at a1 = -73 or +107 deg: tests using it keep |a1| well inside.
config::SpacecraftModel tree() {
  config::SpacecraftModel sc;
  sc.name = "tree";
  sc.mass_kg = 300;
  sc.com_B_m = {0.05, -0.03, 0.02};
  sc.inertia_B_kg_m2 << 90, 2, -1.5, 2, 110, 0.7, -1.5, 0.7, 80;
  const Eigen::Vector3d axes[] = {{1, 0.1, 0}, {0, 1, -0.2}, {0.3, 0.3, 1}};
  for (int i = 0; i < 3; ++i) {
    config::WheelSpec w;
    w.name = "rw" + std::to_string(i);
    w.axis_B = axes[i].normalized();
    w.inertia_kg_m2 = 0.03;
    w.max_torque_Nm = 0.2;
    w.max_speed_rad_s = 600;
    sc.wheels.push_back(w);
  }
  auto joint = [](const std::string& n, Eigen::Vector3d a) {
    config::JointSpec j;
    j.name = n;
    j.axis = a.normalized();
    return j;
  };
  config::AppendageSpec arm;
  arm.name = "arm";
  arm.mount_m = {0.7, 0.2, -0.4};
  arm.mount_dcm_PM =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  arm.joints = {joint("a0", {0, 0, 1}), joint("a1", {0, 1, 0}), joint("a2", {1, 0, 0.3})};
  arm.first_joint = 0;
  arm.mass_kg = 12;
  arm.com_m = {0.05, 0.02, 0.6};
  arm.inertia_kg_m2 << 1.6, 0.05, 0.02, 0.05, 1.5, -0.03, 0.02, -0.03, 0.3;
  config::AppendageSpec hand;
  hand.name = "hand";
  hand.parent = "arm";
  hand.parent_index = 0;
  hand.mount_m = {0, 0.05, 1.2};
  hand.joints = {joint("h0", {0, 1, 0})};
  hand.first_joint = 3;
  hand.mass_kg = 3;
  hand.com_m = {0.1, 0, 0.15};
  hand.inertia_kg_m2 = Eigen::Vector3d(0.05, 0.06, 0.02).asDiagonal();
  config::AppendageSpec panel;
  panel.name = "panel";
  panel.mount_m = {-0.5, 0.8, 0.1};
  panel.joints = {joint("p0", {0, 1, 0}), joint("p1", {1, 0, 0})};
  panel.first_joint = 4;
  panel.mass_kg = 20;
  panel.com_m = {0, 1.2, 0};
  panel.inertia_kg_m2 = Eigen::Vector3d(5, 0.4, 5.3).asDiagonal();
  sc.appendages = {arm, hand, panel};
  return sc;
}

double rel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm() / b.norm(); }

// ---- Seed 000, eqs. (3)-(11), written from the printed formulas ------------------------------
// Coordinates of the paper: sigma' = (omega, alpha_x', beta_x', alpha_z', beta_z').
struct PaperInertia {
  Eigen::Matrix<double, 7, 7> eq10;               // simplified: O held fixed
  Eigen::Matrix<double, 7, 7> eq11;               // O moving so that the centre of mass stays fixed
  Eigen::Matrix<double, 7, 7> eq11_printed_sign;  // eq11 with the printed "+" cross blocks
  Eigen::Vector3d r_c;                            // eq. (4)
};

PaperInertia paper_inertia(const config::SpacecraftModel& sc, double alpha_x, double beta_x,
                           double alpha_z, double beta_z) {
  const auto& ax = sc.appendages[static_cast<std::size_t>(sc.appendage_index("antenna_x"))];
  const auto& az = sc.appendages[static_cast<std::size_t>(sc.appendage_index("antenna_z"))];
  const double m_c = sc.mass_kg, m_ax = ax.mass_kg, m_az = az.mass_kg;
  const double m = m_c + m_ax + m_az;
  const Eigen::Vector3d& rho_cc = sc.com_B_m;
  const Eigen::Vector3d& r_x = ax.mount_m;
  const Eigen::Vector3d& r_z = az.mount_m;
  const Eigen::Vector3d& rho_axc = ax.com_m;  // antenna frames
  const Eigen::Vector3d& rho_azc = az.com_m;
  // epsilon_ax^0 -> epsilon_ax by 2(beta_x) then 1(alpha_x); epsilon_az^0 -> epsilon_az by
  // 1(alpha_z) then 2(beta_z); C_a maps antenna coordinates into epsilon_c.
  const Eigen::Matrix3d C_ax = ax.mount_dcm_PM * R2(beta_x) * R1(alpha_x);
  const Eigen::Matrix3d C_az = az.mount_dcm_PM * R1(alpha_z) * R2(beta_z);
  Eigen::Matrix<double, 3, 2> S_x, S_z;
  S_x << 1, 0, 0, std::cos(alpha_x), 0, -std::sin(alpha_x);
  S_z << std::cos(beta_z), 0, 0, 1, std::sin(beta_z), 0;
  auto pm = [](double mass, const Eigen::Vector3d& d) {
    return Eigen::Matrix3d(mass * skew(d) * skew(d).transpose());
  };
  // Antenna inertia about its frame origin (the mount centre), own frame: I_ax, I_az of eq. (9).
  const Eigen::Matrix3d I_ax = ax.inertia_kg_m2 + pm(m_ax, rho_axc);
  const Eigen::Matrix3d I_az = az.inertia_kg_m2 + pm(m_az, rho_azc);
  // Eq. (3): the whole satellite about O, epsilon_c.
  const Eigen::Matrix3d I =
      sc.inertia_B_kg_m2 + pm(m_c, rho_cc) + C_ax * ax.inertia_kg_m2 * C_ax.transpose() +
      pm(m_ax, r_x + C_ax * rho_axc) + C_az * az.inertia_kg_m2 * C_az.transpose() +
      pm(m_az, r_z + C_az * rho_azc);
  // Eqs. (5)/(6): int (r + rho) x (omega_a x rho) dm, epsilon_c rows, antenna columns.
  const Eigen::Matrix3d I_cax = C_ax * I_ax + m_ax * skew(r_x) * C_ax * skew(rho_axc).transpose();
  const Eigen::Matrix3d I_caz = C_az * I_az + m_az * skew(r_z) * C_az * skew(rho_azc).transpose();
  // Eqs. (7)/(8): antenna rows, epsilon_c columns.
  const Eigen::Matrix3d I_axc = I_cax.transpose();
  const Eigen::Matrix3d I_azc = I_caz.transpose();
  // Eq. (4).
  const Eigen::Vector3d r_c =
      (m_c * rho_cc + m_ax * (r_x + C_ax * rho_axc) + m_az * (r_z + C_az * rho_azc)) / m;
  const Eigen::Matrix3d rc = skew(r_c);
  const Eigen::Matrix3d px = skew(rho_axc), pz = skew(rho_azc);

  PaperInertia out;
  out.r_c = r_c;
  auto& Z = out.eq10;
  Z.setZero();
  Z.block<3, 3>(0, 0) = I;
  Z.block<3, 2>(0, 3) = I_cax * S_x;
  Z.block<3, 2>(0, 5) = I_caz * S_z;
  Z.block<2, 3>(3, 0) = S_x.transpose() * I_axc;
  Z.block<2, 2>(3, 3) = S_x.transpose() * I_ax * S_x;
  Z.block<2, 3>(5, 0) = S_z.transpose() * I_azc;
  Z.block<2, 2>(5, 5) = S_z.transpose() * I_az * S_z;
  // Eq. (11) as printed, with three readings (see multibody/README.md): block (1,3) uses m_az
  // (printed m_ax; equal here anyway); block (2,1) uses C_ax^T (it is the transpose of block
  // (1,2)); blocks (2,3)/(3,2) carry a minus sign (printed plus): the kinetic energy
  // T = sum 1/2 m_k |u_k|^2 - |sum m_k u_k|^2 / 2m gives -(m_ax m_az / m) for the cross term,
  // as it gives -(m_a^2 / m) on the diagonal blocks the paper prints with a minus.
  auto& G = out.eq11;
  G.setZero();
  G.block<3, 3>(0, 0) = I - m * rc * rc.transpose();
  G.block<3, 2>(0, 3) = (I_cax - m_ax * rc * C_ax * px.transpose()) * S_x;
  G.block<3, 2>(0, 5) = (I_caz - m_az * rc * C_az * pz.transpose()) * S_z;
  G.block<2, 3>(3, 0) = S_x.transpose() * (I_axc - m_ax * px.transpose() * C_ax.transpose() * rc);
  G.block<2, 3>(5, 0) = S_z.transpose() * (I_azc - m_az * pz.transpose() * C_az.transpose() * rc);
  G.block<2, 2>(3, 3) = S_x.transpose() * (I_ax - m_ax * m_ax / m * px * px.transpose()) * S_x;
  G.block<2, 2>(5, 5) = S_z.transpose() * (I_az - m_az * m_az / m * pz * pz.transpose()) * S_z;
  G.block<2, 2>(3, 5) =
      -(m_ax * m_az / m) * S_x.transpose() * px * C_ax.transpose() * C_az * pz.transpose() * S_z;
  G.block<2, 2>(5, 3) = G.block<2, 2>(3, 5).transpose();
  out.eq11_printed_sign = G;
  out.eq11_printed_sign.block<2, 2>(3, 5) *= -1.0;
  out.eq11_printed_sign.block<2, 2>(5, 3) *= -1.0;
  return out;
}

// The plant's joint order is (beta_x, alpha_x, alpha_z, beta_z): map (3 + 4) rows/cols of the
// plant's (omega, joint rates) ordering into the paper's (omega, alpha_x, beta_x, alpha_z,
// beta_z).
Eigen::Matrix<double, 7, 7> to_paper_order(const Eigen::MatrixXd& A, const MultibodyModel& m) {
  std::array<Eigen::Index, 7> idx{0, 1, 2};
  const char* names[] = {"alpha_x", "beta_x", "alpha_z", "beta_z"};
  for (int k = 0; k < 4; ++k) {
    idx[static_cast<std::size_t>(3 + k)] =
        3 + m.dof_of_joint[static_cast<std::size_t>(multibody::joint_index(m, names[k]))] - 6;
  }
  Eigen::Matrix<double, 7, 7> out;
  for (int a = 0; a < 7; ++a) {
    for (int b = 0; b < 7; ++b)
      out(a, b) = A(idx[static_cast<std::size_t>(a)], idx[static_cast<std::size_t>(b)]);
  }
  return out;
}

void set_paper_angles(const MultibodyModel& m, MultibodyState& s, double ax, double bx, double az,
                      double bz) {
  s.joint_angle_rad[static_cast<std::size_t>(multibody::joint_index(m, "alpha_x"))] = ax;
  s.joint_angle_rad[static_cast<std::size_t>(multibody::joint_index(m, "beta_x"))] = bx;
  s.joint_angle_rad[static_cast<std::size_t>(multibody::joint_index(m, "alpha_z"))] = az;
  s.joint_angle_rad[static_cast<std::size_t>(multibody::joint_index(m, "beta_z"))] = bz;
}

}  // namespace

// The quaternion convention of gyrostat.hpp: a constant body rate about z for t seconds turns
// the body by +omega t about z, and v_N = R(q_BN) v_B. Bound 1e-12 rad (RK4 on a linear ODE).
TEST(Multibody, QuaternionConventionMatchesGyrostat) {
  config::SpacecraftModel sc;
  sc.mass_kg = 10;
  sc.inertia_B_kg_m2 = Eigen::Vector3d(10, 10, 10).asDiagonal();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  s.omega_BN_B = {0, 0, 0.1};
  for (int i = 0; i < 3000; ++i) multibody::step(m, s, {}, 0.001, ws);
  const Eigen::Quaterniond expect(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  EXPECT_LT(s.q_BN.angularDistance(expect), 1e-12);
}

// M(q) is symmetric positive definite at any configuration, and 1/2 nu^T M nu plus the rotor
// energy is the kinetic energy summed body by body (an independent computation). Fixed seed,
// 300 random configurations per spacecraft. Bounds: symmetry exact (the CRBA writes both
// halves from one value); energy 1e-12 relative (round-off of a 10-22 term sum).
TEST(Multibody, MassMatrixIsSymmetricPositiveDefinite) {
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-0.2, 0.2);
  for (const auto& sc : {gou_li(), tree()}) {
    SCOPED_TRACE(sc.name);
    const MultibodyModel m = multibody::make_multibody(sc);
    MultibodyWorkspace ws(m);
    for (int k = 0; k < 300; ++k) {
      MultibodyState s = multibody::make_state(m);
      for (std::size_t j = 0; j < m.joint_count; ++j) {
        s.joint_angle_rad[j] = angle(rng);
        s.joint_rate_rad_s[j] = rate(rng);
      }
      s.q_BN = Eigen::Quaterniond(angle(rng), angle(rng), angle(rng), angle(rng)).normalized();
      s.omega_BN_B = {rate(rng), rate(rng), rate(rng)};
      s.v_N = {rate(rng), rate(rng), rate(rng)};
      for (std::size_t i = 0; i < m.wheel_count; ++i) s.h[i] = rate(rng) * 10;
      const Eigen::MatrixXd M = multibody::mass_matrix(m, s, ws);
      ASSERT_EQ(M.rows(), static_cast<Eigen::Index>(6 + m.joint_count));
      EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0);
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(M);
      EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
      const Eigen::VectorXd nu = multibody::generalized_velocity(m, s);
      double e_rotor = 0;
      for (std::size_t i = 0; i < m.wheel_count; ++i)
        e_rotor += 0.5 * s.h[i] * s.h[i] / m.rotor_inertia_kg_m2[i];
      const double e = multibody::kinetic_energy(m, s, ws);
      EXPECT_NEAR(0.5 * nu.dot(M * nu) + e_rotor, e, 1e-12 * e);
      const Eigen::MatrixXd R = multibody::attitude_joint_inertia(m, s, ws);
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(R).eigenvalues().minCoeff(), 0.0);
    }
  }
}

// Torque-free flight with the gimbal and wheel motors working (internal torques): total
// angular momentum about the system centre of mass and about the inertial origin, and total
// linear momentum, are conserved; the centre of mass moves on its inertial line while the
// central body translates. 1000 s at dt = 10 ms (RK4; the fastest motion is ~0.05 rad/s, so
// the per-step truncation ~ (0.05 x 0.01)^5 is far below round-off). Bound: relative drift
// <= 1e-9 (what remains is round-off accumulated over 1e5 steps, ~1e-12 expected).
TEST(Multibody, MomentumConservedUnderInternalTorquesFor1000s) {
  const MultibodyModel m = multibody::make_multibody(gou_li());
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  s.omega_BN_B = Eigen::Vector3d(0.4, -0.3, 0.5) * kDeg;
  s.v_N = {0.002, -0.001, 0.003};
  s.joint_rate_rad_s = {0.02, -0.015, 0.01, 0.025};
  s.h = {2.0, -1.5, 1.0};
  const Eigen::Vector3d Hc0 = multibody::angular_momentum_com_N(m, s, ws);
  const Eigen::Vector3d Ho0 = multibody::angular_momentum_origin_N(m, s, ws);
  const Eigen::Vector3d p0 = multibody::linear_momentum_N(m, s, ws);
  const Eigen::Vector3d c0 = multibody::com_N(m, s, ws);
  const Eigen::Vector3d r0 = s.r_N;
  const double mass = m.total_mass_kg;
  const double dt = 0.01;
  double dHc = 0, dHo = 0, dp = 0, dc = 0, base_offset = 0;
  MultibodyInput in;
  for (int k = 1; k <= 100'000; ++k) {
    const double t = k * dt;
    for (std::size_t j = 0; j < 4; ++j) {
      in.joint_torque_Nm[j] = 0.003 * std::sin(0.05 * t + static_cast<double>(j));
    }
    in.wheel_torque_Nm = {0.01 * std::sin(0.02 * t), -0.008 * std::cos(0.03 * t), 0.005};
    multibody::step(m, s, in, dt, ws);
    if (k % 100 == 0) {
      dHc = std::max(dHc, rel(multibody::angular_momentum_com_N(m, s, ws), Hc0));
      dHo = std::max(dHo, rel(multibody::angular_momentum_origin_N(m, s, ws), Ho0));
      dp = std::max(dp, rel(multibody::linear_momentum_N(m, s, ws), p0));
      // The centre of mass moves at p / m exactly.
      const Eigen::Vector3d c_expect = c0 + p0 / mass * t;
      dc = std::max(dc, (multibody::com_N(m, s, ws) - c_expect).norm());
      base_offset = std::max(base_offset, (s.r_N - r0 - p0 / mass * t).norm());
    }
  }
  EXPECT_LT(dHc, 1e-9);
  EXPECT_LT(dHo, 1e-9);
  EXPECT_LT(dp, 1e-9);
  EXPECT_LT(dc, 1e-9);  // [m] over a 3.7 m path
  // The body itself is pushed around by the antennas (mm), unlike its centre of mass.
  EXPECT_GT(base_offset, 1e-3);
  // The gimbals did move through large angles.
  EXPECT_GT(std::abs(s.joint_angle_rad[0]), 0.5);
}

// Zero motor torques, every joint and the body spinning: kinetic energy and momentum are
// conserved. 1000 s at dt = 10 ms; bound 1e-9 relative (as above).
TEST(Multibody, EnergyConservedWithoutTorquesFor1000s) {
  const MultibodyModel m = multibody::make_multibody(gou_li());
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  s.omega_BN_B = Eigen::Vector3d(-0.5, 0.8, 0.3) * kDeg;
  s.joint_rate_rad_s = {0.03, -0.02, 0.025, 0.04};
  s.joint_angle_rad = {0.3, -0.2, 0.1, 1.0};
  s.h = {1.0, 0.5, -0.7};
  const double e0 = multibody::kinetic_energy(m, s, ws);
  const Eigen::Vector3d Hc0 = multibody::angular_momentum_com_N(m, s, ws);
  double de = 0, dH = 0;
  for (int k = 1; k <= 100'000; ++k) {
    multibody::step(m, s, {}, 0.01, ws);
    if (k % 100 == 0) {
      de = std::max(de, std::abs(multibody::kinetic_energy(m, s, ws) - e0) / e0);
      dH = std::max(dH, rel(multibody::angular_momentum_com_N(m, s, ws), Hc0));
    }
  }
  EXPECT_LT(de, 1e-9);
  EXPECT_LT(dH, 1e-9);
}

// With gimbal torques held constant over each step, the motor work in a step is exactly
// sum_j tau_j (q_j(t+dt) - q_j(t)); the kinetic energy changes by that work. General tree
// (chain, skew axes, rotated mount, offset centre of mass, skew rotors at constant momentum),
// 200 s at dt = 5 ms. Bound: |E - E0 - W| <= 1e-9 E0. Momentum bounds as above.
TEST(Multibody, EnergyChangeEqualsMotorWorkOnAGeneralTree) {
  const MultibodyModel m = multibody::make_multibody(tree());
  ASSERT_EQ(m.joint_count, 6u);
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  s.omega_BN_B = Eigen::Vector3d(0.5, 0.2, -0.4) * kDeg;
  s.v_N = {0.01, 0.02, -0.01};
  s.joint_rate_rad_s = {0.02, 0.0, 0.01, 0.05, -0.02, 0.015};
  s.h = {0.5, -0.4, 0.8};
  const double e0 = multibody::kinetic_energy(m, s, ws);
  const Eigen::Vector3d Hc0 = multibody::angular_momentum_com_N(m, s, ws);
  const Eigen::Vector3d Ho0 = multibody::angular_momentum_origin_N(m, s, ws);
  const Eigen::Vector3d p0 = multibody::linear_momentum_N(m, s, ws);
  double work = 0, derr = 0, dHc = 0, dHo = 0, dp = 0, max_a1 = 0;
  MultibodyInput in;
  const double dt = 0.005;
  for (int k = 1; k <= 40'000; ++k) {
    const double t = k * dt;
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      in.joint_torque_Nm[j] = 0.01 * std::sin(0.07 * t + 1.3 * static_cast<double>(j));
    }
    // a1 is held near 0 by a servo (still an internal, per-step constant torque).
    in.joint_torque_Nm[1] =
        0.005 * std::cos(0.1 * t) - 0.5 * s.joint_angle_rad[1] - 1.0 * s.joint_rate_rad_s[1];
    const auto q_before = s.joint_angle_rad;
    multibody::step(m, s, in, dt, ws);
    for (std::size_t j = 0; j < m.joint_count; ++j) {
      work += in.joint_torque_Nm[j] * (s.joint_angle_rad[j] - q_before[j]);
    }
    max_a1 = std::max(max_a1, std::abs(s.joint_angle_rad[1]));
    if (k % 100 == 0) {
      derr = std::max(derr, std::abs(multibody::kinetic_energy(m, s, ws) - e0 - work) / e0);
      dHc = std::max(dHc, rel(multibody::angular_momentum_com_N(m, s, ws), Hc0));
      dHo = std::max(dHo, rel(multibody::angular_momentum_origin_N(m, s, ws), Ho0));
      dp = std::max(dp, rel(multibody::linear_momentum_N(m, s, ws), p0));
    }
  }
  EXPECT_LT(max_a1, 1.0);                // away from the arm's gimbal lock
  EXPECT_GT(std::abs(work), 1e-3 * e0);  // the motors did real work
  EXPECT_LT(derr, 1e-9);
  EXPECT_LT(dHc, 1e-9);
  EXPECT_LT(dHo, 1e-9);
  EXPECT_LT(dp, 1e-9);
}

// Eq. (10) is the generalized inertia with O held fixed: exactly the plant's M with the
// translation rows and columns deleted, at any gimbal angle. Eq. (11) keeps the motion of O
// (centre of mass fixed): exactly the plant's attitude_joint_inertia(). The comparisons hold
// at large angles because both formulas are exact in the angles; only velocities were assumed
// small in the paper (and they do not enter an inertia). Bound 1e-12 relative to the largest
// element (round-off; the formulas share no code with the plant). Rotors removed: the paper's
// satellite has none.
TEST(Multibody, GeneralizedInertiaMatchesPaperEqs10And11) {
  config::SpacecraftModel sc = gou_li();
  sc.wheels.clear();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyWorkspace ws(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  int discriminating = 0;
  for (int k = 0; k < 200; ++k) {
    const double ax = angle(rng), bx = angle(rng), az = angle(rng), bz = angle(rng);
    MultibodyState s = multibody::make_state(m);
    set_paper_angles(m, s, ax, bx, az, bz);
    const PaperInertia p = paper_inertia(sc, ax, bx, az, bz);
    const Eigen::MatrixXd M = multibody::mass_matrix(m, s, ws);
    Eigen::MatrixXd Mrr(7, 7);  // delete rows/cols 3..5 (v_B)
    const Eigen::Index keep[] = {0, 1, 2, 6, 7, 8, 9};
    for (int a = 0; a < 7; ++a) {
      for (int b = 0; b < 7; ++b) Mrr(a, b) = M(keep[a], keep[b]);
    }
    const double scale = p.eq10.cwiseAbs().maxCoeff();
    EXPECT_LT((to_paper_order(Mrr, m) - p.eq10).cwiseAbs().maxCoeff(), 1e-12 * scale);
    const Eigen::MatrixXd R = multibody::attitude_joint_inertia(m, s, ws);
    EXPECT_LT((to_paper_order(R, m) - p.eq11).cwiseAbs().maxCoeff(), 1e-12 * scale);
    // The comparison does discriminate the sign reading: the printed "+" is off by twice the
    // antenna-antenna block, ~1e-3 kg m^2 or more here (10^9 times the bound above).
    if (p.eq11.block<2, 2>(3, 5).cwiseAbs().maxCoeff() > 1e-3) {
      EXPECT_GT((to_paper_order(R, m) - p.eq11_printed_sign).cwiseAbs().maxCoeff(), 1e-3);
      ++discriminating;
    }
    EXPECT_LT((multibody::composite_body(m, s, ws).com_B_m - p.r_c).norm(), 1e-15);
  }
  EXPECT_GT(discriminating, 100);
}

// At small gimbal angles the plant's exact 7x7 inertia (O moving) is close to the paper's
// simplified eq. (10) (O fixed). The difference is the O-motion terms of eq. (11), which the
// paper drops as small; they are bounded element by element by
//   m |r_c|^2                       attitude block (parallel-axis shift from O to the CoM)
//   m_a |r_c| |rho_a|               attitude-gimbal blocks
//   (m_a m_b / m) |rho_a| |rho_b|   gimbal blocks (a = b included)
// (norm bounds of each term; S_x, S_z have orthonormal columns). With |r_c| = 35 mm and
// |rho_a| = 141 mm these are 0.78, 0.087 and 0.0094 kg m^2: eq. (10) is within 0.5 % of the
// exact attitude inertia (150-224 kg m^2) here. The test checks the plant against eq. (10)
// within exactly those bounds, at zero and at 10 mrad angles.
TEST(Multibody, SmallAngleInertiaAgreesWithPaperEq10WithinTheOMotionTerms) {
  config::SpacecraftModel sc = gou_li();
  sc.wheels.clear();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyWorkspace ws(m);
  const auto& a = sc.appendages[0];
  const double mt = sc.total_mass_kg();
  const double rho = a.com_m.norm();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> small(-0.01, 0.01);
  for (int k = 0; k < 20; ++k) {
    const double ax = k ? small(rng) : 0.0, bx = k ? small(rng) : 0.0;
    const double az = k ? small(rng) : 0.0, bz = k ? small(rng) : 0.0;
    MultibodyState s = multibody::make_state(m);
    set_paper_angles(m, s, ax, bx, az, bz);
    const PaperInertia p = paper_inertia(sc, ax, bx, az, bz);
    const Eigen::Matrix<double, 7, 7> R =
        to_paper_order(multibody::attitude_joint_inertia(m, s, ws), m);
    const double rc = p.r_c.norm();
    const double b_att = mt * rc * rc, b_cpl = a.mass_kg * rc * rho,
                 b_gim = a.mass_kg * a.mass_kg / mt * rho * rho;
    for (int i = 0; i < 7; ++i) {
      for (int j = 0; j < 7; ++j) {
        const double bound = (i < 3 && j < 3) ? b_att : (i < 3 || j < 3) ? b_cpl : b_gim;
        EXPECT_LE(std::abs(R(i, j) - p.eq10(i, j)), bound * (1 + 1e-9)) << i << "," << j;
      }
    }
    EXPECT_LT((R - p.eq10).norm() / p.eq10.norm(), 0.005);
    EXPECT_GT((R - p.eq10).norm(), 0.1);  // but the O motion is not nothing
  }
}

// All joints locked: the spacecraft is one rigid body. Compared with a rigid body (no
// appendages) built from combined mass properties computed here independently (parallel
// axis theorem), same reference point O, same rotors, same inputs: 100 s at dt = 10 ms.
// Bound 1e-10 (relative on rates, absolute on attitude in rad and position in m): the two
// integrate the same equations through different round-off.
TEST(Multibody, LockedJointsMakeOneRigidBody) {
  const config::SpacecraftModel sc = gou_li();
  MultibodyModel m = multibody::make_multibody(sc);
  const double locked[] = {0.4, -0.3, 0.7, 0.2};  // beta_x, alpha_x, alpha_z, beta_z
  for (std::size_t j = 0; j < 4; ++j) multibody::lock_joint(m, j, locked[j]);
  EXPECT_EQ(m.dof_count, 6u);
  MultibodyWorkspace ws(m);

  // Combined mass properties, by hand.
  config::SpacecraftModel rigid;
  rigid.name = "rigid";
  rigid.wheels = sc.wheels;
  std::vector<std::tuple<double, Eigen::Vector3d, Eigen::Matrix3d>> parts;  // mass, CoM, J in B
  parts.emplace_back(sc.mass_kg, sc.com_B_m, sc.inertia_B_kg_m2);
  const auto& ax = sc.appendages[0];
  const auto& az = sc.appendages[1];
  const Eigen::Matrix3d C_ax = ax.mount_dcm_PM * R2(locked[0]) * R1(locked[1]);
  const Eigen::Matrix3d C_az = az.mount_dcm_PM * R1(locked[2]) * R2(locked[3]);
  parts.emplace_back(ax.mass_kg, ax.mount_m + C_ax * ax.com_m,
                     C_ax * ax.inertia_kg_m2 * C_ax.transpose());
  parts.emplace_back(az.mass_kg, az.mount_m + C_az * az.com_m,
                     C_az * az.inertia_kg_m2 * C_az.transpose());
  double mass = 0;
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  for (const auto& [mi, ci, Ji] : parts) {
    mass += mi;
    mc += mi * ci;
  }
  const Eigen::Vector3d c = mc / mass;
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  for (const auto& [mi, ci, Ji] : parts) J += Ji + mi * skew(ci - c) * skew(ci - c).transpose();
  rigid.mass_kg = mass;
  rigid.com_B_m = c;
  rigid.inertia_B_kg_m2 = J;
  const MultibodyModel mr = multibody::make_multibody(rigid);
  MultibodyWorkspace wr(mr);

  MultibodyState s = multibody::make_state(m);
  const multibody::CompositeBody cb = multibody::composite_body(m, s, ws);
  EXPECT_NEAR(cb.mass_kg, mass, 1e-12);
  EXPECT_LT((cb.com_B_m - c).norm(), 1e-15);
  EXPECT_LT((cb.inertia_com_B_kg_m2 - J).cwiseAbs().maxCoeff(), 1e-12);

  s.omega_BN_B = Eigen::Vector3d(1.0, -0.5, 0.7) * kDeg;
  s.v_N = {0.01, 0, -0.02};
  s.h = {1, -2, 0.5};
  MultibodyState sr = multibody::make_state(mr);
  sr.omega_BN_B = s.omega_BN_B;
  sr.v_N = s.v_N;
  sr.h = s.h;
  MultibodyInput in;
  in.wheel_torque_Nm = {0.02, -0.01, 0.015};
  in.tau_ext_B = {0.001, 0, -0.002};
  for (int k = 0; k < 10'000; ++k) {
    multibody::step(m, s, in, 0.01, ws);
    multibody::step(mr, sr, in, 0.01, wr);
  }
  EXPECT_LT((s.omega_BN_B - sr.omega_BN_B).norm() / sr.omega_BN_B.norm(), 1e-10);
  EXPECT_LT(s.q_BN.angularDistance(sr.q_BN), 1e-10);
  EXPECT_LT((s.r_N - sr.r_N).norm(), 1e-10);
  EXPECT_LT((s.v_N - sr.v_N).norm(), 1e-10);
  // Locked joints stay put.
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_EQ(s.joint_angle_rad[j], locked[j]);
    EXPECT_EQ(s.joint_rate_rad_s[j], 0.0);
  }
}

// Locking one joint removes one degree of freedom, and its antenna still moves on the other.
TEST(Multibody, LockingOneJointRemovesOneDof) {
  MultibodyModel m = multibody::make_multibody(gou_li());
  EXPECT_EQ(m.dof_count, 10u);
  const int bx = multibody::joint_index(m, "beta_x");
  ASSERT_GE(bx, 0);
  multibody::lock_joint(m, static_cast<std::size_t>(bx), 0.0);
  EXPECT_EQ(m.dof_count, 9u);
  EXPECT_EQ(m.dof_of_joint[static_cast<std::size_t>(bx)], -1);
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  EXPECT_EQ(multibody::mass_matrix(m, s, ws).rows(), 9);
  MultibodyInput in;
  in.joint_torque_Nm[static_cast<std::size_t>(bx)] = 1.0;  // ignored: locked
  const int axj = multibody::joint_index(m, "alpha_x");
  in.joint_torque_Nm[static_cast<std::size_t>(axj)] = 0.01;
  const Eigen::Vector3d p0 = multibody::linear_momentum_N(m, s, ws);
  for (int k = 0; k < 1000; ++k) multibody::step(m, s, in, 0.01, ws);
  EXPECT_EQ(s.joint_angle_rad[static_cast<std::size_t>(bx)], 0.0);
  EXPECT_GT(s.joint_angle_rad[static_cast<std::size_t>(axj)], 0.01);
  EXPECT_LT((multibody::linear_momentum_N(m, s, ws) - p0).norm(), 1e-12);
  EXPECT_THROW(multibody::lock_joint(m, 4, 0.0), std::invalid_argument);
}

// No appendages: the plant is the gyrostat. Same spacecraft, same inputs (wheel motor
// torques, an external torque), 10 s at dt = 1 ms; once with the centre of mass at O, once
// offset with the body translating (rotation about the centre of mass does not depend on
// either). Bound 1e-12 (relative on rates and momenta, rad on attitude): round-off only.
TEST(Multibody, NoAppendagesMatchesGyrostat) {
  config::SpacecraftModel sc;
  sc.name = "g";
  sc.mass_kg = 200;
  sc.inertia_B_kg_m2 << 120, 1.2, -0.8, 1.2, 100, 0.9, -0.8, 0.9, 80;
  for (int i = 0; i < 2; ++i) {
    config::WheelSpec w;
    w.name = i ? "y" : "x";
    w.axis_B = i ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
    w.inertia_kg_m2 = 0.02;
    w.max_torque_Nm = 0.1;
    w.max_speed_rad_s = 628;
    sc.wheels.push_back(w);
  }
  for (const bool offset : {false, true}) {
    SCOPED_TRACE(offset ? "offset centre of mass" : "centre of mass at O");
    if (offset) sc.com_B_m = {0.12, -0.05, 0.3};
    const auto g = dynamics::make_model(sc);
    const MultibodyModel m = multibody::make_multibody(sc);
    MultibodyWorkspace ws(m);
    dynamics::GyrostatState gs;
    gs.omega_BN_B = Eigen::Vector3d(0.6, -0.5, 0.62).normalized() * kDeg;
    gs.h = {0.6, 0.8};
    MultibodyState s = multibody::make_state(m);
    s.omega_BN_B = gs.omega_BN_B;
    s.h = {0.6, 0.8};
    if (offset) s.v_N = {0.3, -0.2, 0.1};
    for (int k = 0; k < 10'000; ++k) {
      dynamics::GyrostatInput gi;
      gi.wheel_torque_Nm[0] = 0.05 * std::sin(1e-3 * k);
      gi.wheel_torque_Nm[1] = -0.03 * std::cos(2e-3 * k);
      gi.tau_ext_B = {0.001, -0.002, 0.0005};
      MultibodyInput in;
      in.wheel_torque_Nm[0] = gi.wheel_torque_Nm[0];
      in.wheel_torque_Nm[1] = gi.wheel_torque_Nm[1];
      in.tau_ext_B = gi.tau_ext_B;
      dynamics::step(g, gs, gi, 0.001);
      multibody::step(m, s, in, 0.001, ws);
    }
    EXPECT_LT((s.omega_BN_B - gs.omega_BN_B).norm() / gs.omega_BN_B.norm(), 1e-12);
    EXPECT_LT(s.q_BN.angularDistance(gs.q_BN), 1e-12);
    EXPECT_NEAR(s.h[0], gs.h[0], 1e-12);
    EXPECT_NEAR(s.h[1], gs.h[1], 1e-12);
    EXPECT_LT(rel(multibody::angular_momentum_com_N(m, s, ws), dynamics::momentum_N(g, gs)), 1e-12);
    EXPECT_NEAR(
        multibody::kinetic_energy(m, s, ws) -
            0.5 * m.total_mass_kg * (s.v_N + s.q_BN * s.omega_BN_B.cross(sc.com_B_m)).squaredNorm(),
        dynamics::kinetic_energy(g, gs), 1e-12 * dynamics::kinetic_energy(g, gs));
    EXPECT_NEAR(multibody::wheel_speed(m, s, 1), dynamics::wheel_speed(g, gs, 1), 1e-9);
  }
}

// Same model, state and inputs: the same bits.
TEST(Multibody, Deterministic) {
  const MultibodyModel m = multibody::make_multibody(gou_li());
  auto run = [&m] {
    MultibodyWorkspace ws(m);
    MultibodyState s = multibody::make_state(m);
    s.omega_BN_B = {0.01, -0.02, 0.005};
    s.joint_rate_rad_s = {0.01, 0.02, -0.03, 0.04};
    MultibodyInput in;
    for (int k = 0; k < 2000; ++k) {
      in.joint_torque_Nm[0] = 0.01 * std::sin(0.01 * k);
      in.wheel_torque_Nm[2] = 0.02;
      in.point_force_count = 1;
      in.point_forces[0] = {{0.1, 0.2, 0.3}, {0.0, 0.01, 0.0}};
      multibody::step(m, s, in, 0.01, ws);
    }
    return s;
  };
  const MultibodyState a = run(), b = run();
  EXPECT_EQ(a.q_BN.coeffs(), b.q_BN.coeffs());
  EXPECT_EQ(a.r_N, b.r_N);
  EXPECT_EQ(a.v_N, b.v_N);
  EXPECT_EQ(a.omega_BN_B, b.omega_BN_B);
  EXPECT_EQ(a.joint_angle_rad, b.joint_angle_rad);
  EXPECT_EQ(a.joint_rate_rad_s, b.joint_rate_rad_s);
  EXPECT_EQ(a.h, b.h);
}

// Seed 001's jet through the plant: at rest, the single nozzle gives J domega/dt = r x F =
// (-0.275, 0, 0) N m and m dv/dt = F; a couple of the six-jet set gives a pure torque and no
// acceleration of the centre of mass. Bound 1e-12 relative (one linear solve).
TEST(Multibody, ThrustersGiveForceAndTorque) {
  {
    const auto sc = config::load_spacecraft(
        test::source_path("config/spacecraft/zhang_hao_two_wheel_one_jet.yaml"));
    const MultibodyModel m = multibody::make_multibody(sc);
    MultibodyWorkspace ws(m);
    const MultibodyState s = multibody::make_state(m);
    MultibodyInput in;
    in.thrust_N[0] = sc.thrusters[0].thrust_N;
    multibody::VectorDof a;
    multibody::generalized_acceleration(m, s, in, ws, a);
    // Rotor axial inertias are carried by h: at rest with no motor torque the rotors keep
    // their absolute rate (zero), so the body feels J_hat, not J.
    Eigen::Matrix3d J_hat = sc.inertia_B_kg_m2;
    for (const auto& w : sc.wheels) J_hat -= w.inertia_kg_m2 * w.axis_B * w.axis_B.transpose();
    const Eigen::Vector3d tau = J_hat * Eigen::Vector3d(a.head<3>());
    EXPECT_LT((tau - Eigen::Vector3d(-0.275, 0, 0)).norm(), 1e-12 * 0.275);
    EXPECT_LT((sc.mass_kg * Eigen::Vector3d(a.segment<3>(3)) - Eigen::Vector3d(0, 0, -0.5)).norm(),
              1e-12);
  }
  {
    const auto sc =
        config::load_spacecraft(test::source_path("config/spacecraft/zhang_hao_six_jet.yaml"));
    const MultibodyModel m = multibody::make_multibody(sc);
    MultibodyWorkspace ws(m);
    MultibodyState s = multibody::make_state(m);
    s.omega_BN_B = {0.01, 0.02, -0.01};
    MultibodyInput in;
    in.thrust_N[static_cast<std::size_t>(sc.thruster_index("jet_my"))] = 0.25;
    // Linear momentum stays zero while the couple spins the body up: 10 s at 10 ms.
    for (int k = 0; k < 1000; ++k) multibody::step(m, s, in, 0.01, ws);
    EXPECT_LT(multibody::linear_momentum_N(m, s, ws).norm(), 1e-12);
    EXPECT_LT(s.r_N.norm(), 1e-12);
  }
}

// A body-fixed force through the centre of mass of a non-rotating body: p_N = F t exactly
// (RK4 is exact on this linear motion), and no rotation. Bound 1e-12 relative (round-off of
// 1000 additions).
TEST(Multibody, PointForceThroughCentreOfMassTranslates) {
  config::SpacecraftModel sc;
  sc.mass_kg = 50;
  sc.com_B_m = {0.1, 0.2, -0.1};
  sc.inertia_B_kg_m2 = Eigen::Vector3d(5, 6, 7).asDiagonal();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyWorkspace ws(m);
  MultibodyState s = multibody::make_state(m);
  s.q_BN = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 1, 0).normalized()));
  MultibodyInput in;
  in.point_force_count = 1;
  in.point_forces[0] = {sc.com_B_m, {1.0, -2.0, 0.5}};
  for (int k = 0; k < 1000; ++k) multibody::step(m, s, in, 0.01, ws);
  const Eigen::Vector3d F_N = s.q_BN * in.point_forces[0].force_B_N;
  EXPECT_LT((multibody::linear_momentum_N(m, s, ws) - F_N * 10.0).norm(),
            1e-12 * F_N.norm() * 10.0);
  EXPECT_LT(s.omega_BN_B.norm(), 1e-15);
  EXPECT_LT((multibody::com_N(m, s, ws) - s.q_BN * sc.com_B_m - 0.5 * F_N / 50.0 * 100.0).norm(),
            1e-11);
}

// The appendage frames follow the paper's gimbal sequences, and the antenna rates relative to
// the body, in the antenna frame, are the paper's S_x (alpha_x', beta_x') and
// S_z (alpha_z', beta_z'). Rates from a central difference of dcm_BA over +-1e-6 s: bound
// 1e-9 rad/s (O(h^2) truncation ~1e-13, round-off ~1e-10).
TEST(Multibody, AppendageFramesFollowThePapersGimbalSequences) {
  const auto sc = gou_li();
  const MultibodyModel m = multibody::make_multibody(sc);
  const double ax = 0.7, bx = -0.4, az = 1.1, bz = 0.3;
  const double dax = 0.05, dbx = -0.02, daz = 0.03, dbz = 0.04;
  auto pose = [&](double t, std::size_t a) {
    MultibodyState s = multibody::make_state(m);
    set_paper_angles(m, s, ax + dax * t, bx + dbx * t, az + daz * t, bz + dbz * t);
    return multibody::appendage_pose(m, s, a);
  };
  const std::size_t ix = static_cast<std::size_t>(sc.appendage_index("antenna_x"));
  const std::size_t iz = static_cast<std::size_t>(sc.appendage_index("antenna_z"));
  EXPECT_LT((pose(0, ix).dcm_BA - sc.appendages[ix].mount_dcm_PM * R2(bx) * R1(ax)).norm(), 1e-15);
  EXPECT_LT((pose(0, iz).dcm_BA - R1(az) * R2(bz)).norm(), 1e-15);
  EXPECT_EQ(pose(0, ix).r_B_m, sc.appendages[ix].mount_m);
  const double h = 1e-6;
  auto rel_rate_A = [&](std::size_t a) {
    const Eigen::Matrix3d C = pose(0, a).dcm_BA;
    const Eigen::Matrix3d Cdot = (pose(h, a).dcm_BA - pose(-h, a).dcm_BA) / (2 * h);
    const Eigen::Matrix3d W = C.transpose() * Cdot;  // skew(omega_rel_A)
    return Eigen::Vector3d(W(2, 1), W(0, 2), W(1, 0));
  };
  Eigen::Matrix<double, 3, 2> S_x, S_z;
  S_x << 1, 0, 0, std::cos(ax), 0, -std::sin(ax);
  S_z << std::cos(bz), 0, 0, 1, std::sin(bz), 0;
  EXPECT_LT((rel_rate_A(ix) - S_x * Eigen::Vector2d(dax, dbx)).norm(), 1e-9);
  EXPECT_LT((rel_rate_A(iz) - S_z * Eigen::Vector2d(daz, dbz)).norm(), 1e-9);
}

// The sizing argument written in gou_li_three_body.yaml: over the +-90 deg travel the
// attitude-gimbal coupling of eq. (11) stays under 4.84 kg m^2 per gimbal axis and the joint
// inertias under 1.74 kg m^2, so the design profile (3 deg/s, 0.5 deg/s^2) needs at most
// 0.17 N m and 1.0 N m s from the wheels and 0.015 N m from each gimbal motor.
TEST(Multibody, GouLiActuatorSizingHolds) {
  const auto sc = gou_li();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyWorkspace ws(m);
  double coupling = 0, joint_inertia = 0;
  const int n = 9;
  for (int i0 = 0; i0 < n; ++i0)
    for (int i1 = 0; i1 < n; ++i1)
      for (int i2 = 0; i2 < n; ++i2)
        for (int i3 = 0; i3 < n; ++i3) {
          MultibodyState s = multibody::make_state(m);
          const int idx[] = {i0, i1, i2, i3};
          for (std::size_t j = 0; j < 4; ++j) {
            s.joint_angle_rad[j] = -std::numbers::pi / 2 + std::numbers::pi * idx[j] / (n - 1);
          }
          const Eigen::MatrixXd R = multibody::attitude_joint_inertia(m, s, ws);
          for (int j = 0; j < 4; ++j) {
            coupling = std::max(coupling, R.block(0, 3 + j, 3, 1).norm());
            joint_inertia = std::max(joint_inertia, R(3 + j, 3 + j));
          }
        }
  EXPECT_LT(coupling, 4.84);
  EXPECT_LT(joint_inertia, 1.74);
  const double rate = 3 * kDeg, accel = 0.5 * kDeg;
  const double wheel_torque = sc.wheels[0].max_torque_Nm;
  const double wheel_h = sc.wheels[0].inertia_kg_m2 * sc.wheels[0].max_speed_rad_s;
  EXPECT_LT(4 * coupling * accel, wheel_torque);
  EXPECT_LT(4 * coupling * rate, 0.1 * wheel_h);
  const double gimbal = sc.appendages[0].joints[0].max_torque_Nm;
  EXPECT_LT(6 * joint_inertia * accel, gimbal);
  EXPECT_LE(gimbal, 0.5 * wheel_torque);
}

TEST(Multibody, SetUpErrors) {
  config::SpacecraftModel sc;
  sc.mass_kg = 10;
  sc.inertia_B_kg_m2 = Eigen::Vector3d(1, 1, 1).asDiagonal();
  config::WheelSpec w;
  w.name = "big";
  w.inertia_kg_m2 = 1.5;  // more than the body about that axis
  sc.wheels.push_back(w);
  EXPECT_THROW((void)multibody::make_multibody(sc), std::invalid_argument);
  sc.wheels.clear();
  MultibodyModel m = multibody::make_multibody(sc);
  EXPECT_THROW(multibody::lock_joint(m, 0, 0.0), std::invalid_argument);
  EXPECT_EQ(multibody::joint_index(m, "none"), -1);
}

TEST(Multibody, JointLimitsAreReported) {
  const auto sc = gou_li();
  const MultibodyModel m = multibody::make_multibody(sc);
  MultibodyState s = multibody::make_state(m);
  EXPECT_TRUE(multibody::joints_within_limits(sc, s));
  s.joint_angle_rad[2] = 1.6;
  EXPECT_FALSE(multibody::joints_within_limits(sc, s));
}
