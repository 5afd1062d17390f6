// Three-body generalized inertia of Gou & Li (seed 000), eqs. (3)-(12): kinematics against
// finite differences, both inertia matrices against an independent assembly from per-body
// Jacobians, the zero-angle case against the parallel-axis theorem, and the structure of the
// (1,1) element that eq. (12) describes.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <array>
#include <cmath>
#include <complex>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/adcs/gou_li/three_body_model.hpp"

namespace hil::adcs::gou_li {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kExact = 1e-12;            // relative: closed forms that must agree exactly
constexpr double kFiniteDifference = 1e-8;  // absolute, central differences with h = 1e-6
constexpr double kFdStep = 1e-6;            // [rad]
constexpr unsigned kSeed = 20040401u;       // fixed: the paper's submission date
constexpr int kSweep = 400;                 // random configurations per sweep

Eigen::Vector3d vee(const Eigen::Matrix3d& s) {
  return {0.5 * (s(2, 1) - s(1, 2)), 0.5 * (s(0, 2) - s(2, 0)), 0.5 * (s(1, 0) - s(0, 1))};
}

Vector7d random_configuration(std::mt19937& rng) {
  std::uniform_real_distribution<double> big(-kPi, kPi);
  std::uniform_real_distribution<double> small(-0.05, 0.05);
  Vector7d q;
  for (int i = 0; i < kAlphaX; ++i) q(i) = small(rng);
  for (int i = kAlphaX; i < kDof; ++i) q(i) = big(rng);
  return q;
}

double rel_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// ---------------------------------------------------------------------------------------------
// Kinematics

TEST(GouLiKinematics, ElementaryRotationsAreRightHanded) {
  const double a = 0.3;
  EXPECT_LT(
      (rot1(a) * Eigen::Vector3d::UnitY() - Eigen::Vector3d(0, std::cos(a), std::sin(a))).norm(),
      kExact);
  EXPECT_LT(
      (rot2(a) * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(std::sin(a), 0, std::cos(a))).norm(),
      kExact);
  EXPECT_NEAR(rot1(a).determinant(), 1.0, kExact);
  EXPECT_NEAR(rot2(a).determinant(), 1.0, kExact);
  EXPECT_LT((skew(Eigen::Vector3d(1, 2, 3)) * Eigen::Vector3d(-4, 5, 0.5) -
             Eigen::Vector3d(1, 2, 3).cross(Eigen::Vector3d(-4, 5, 0.5)))
                .norm(),
            kExact);
}

TEST(GouLiKinematics, GimbalOrderOfEachAntenna) {
  // X antenna: 2(beta_x) first, then 1(alpha_x) about the new x axis, which therefore depends on
  // beta_x only. Z antenna: 1(alpha_z) first, then 2(beta_z): the final y axis depends on
  // alpha_z only.
  for (double alpha : {-1.0, 0.2, 2.5}) {
    for (double beta : {-0.7, 0.4, 3.0}) {
      const Eigen::Vector3d x_axis = dcm_Ax0_Ax(alpha, beta).col(0);
      EXPECT_LT((x_axis - Eigen::Vector3d(std::cos(beta), 0, -std::sin(beta))).norm(), kExact);
      const Eigen::Vector3d y_axis = dcm_Az0_Az(alpha, beta).col(1);
      EXPECT_LT((y_axis - Eigen::Vector3d(0, std::cos(alpha), std::sin(alpha))).norm(), kExact);
    }
  }
}

TEST(GouLiKinematics, PaperMountFrames) {
  const ThreeBodyParams p = paper_section3_params();
  // epsilon_ax^0: z along OX, x along OY.
  EXPECT_EQ(p.dcm_B_Ax0 * Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(p.dcm_B_Ax0 * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  EXPECT_EQ(p.dcm_B_Ax0 * Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(p.dcm_B_Ax0.determinant(), 1.0, kExact);
  EXPECT_EQ(p.dcm_B_Az0, Eigen::Matrix3d::Identity());
}

// omega_rel in the antenna frame is vee(C^T dC/dt); dC/dt by central differences along the
// joint-rate direction. Neither S_x nor S_z is used to build the truth.
TEST(GouLiKinematics, RateMapsMatchFiniteDifferencesOfTheRotations) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  std::uniform_real_distribution<double> rate(-1.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < kSweep; ++n) {
    const double a = ang(rng), b = ang(rng), da = rate(rng), db = rate(rng);
    const double h = kFdStep;
    const Eigen::Matrix3d Cx = dcm_Ax0_Ax(a, b);
    const Eigen::Matrix3d dCx =
        (dcm_Ax0_Ax(a + h * da, b + h * db) - dcm_Ax0_Ax(a - h * da, b - h * db)) / (2 * h);
    const Eigen::Vector3d wx = vee(Cx.transpose() * dCx);
    const Eigen::Vector3d wx_map = rate_map_x(a) * Eigen::Vector2d(da, db);
    const Eigen::Matrix3d Cz = dcm_Az0_Az(a, b);
    const Eigen::Matrix3d dCz =
        (dcm_Az0_Az(a + h * da, b + h * db) - dcm_Az0_Az(a - h * da, b - h * db)) / (2 * h);
    const Eigen::Vector3d wz = vee(Cz.transpose() * dCz);
    const Eigen::Vector3d wz_map = rate_map_z(b) * Eigen::Vector2d(da, db);
    worst = std::max({worst, (wx - wx_map).norm(), (wz - wz_map).norm()});
    // C^T dC/dt must be skew: the difference quotient is the derivative of a rotation.
    ASSERT_LT((Cx.transpose() * dCx + dCx.transpose() * Cx).norm(), kFiniteDifference);
  }
  EXPECT_LT(worst, kFiniteDifference);
  std::printf("[ rate maps ] worst |S Theta' - vee(C^T C')| = %.3g rad/s\n", worst);
}

// ---------------------------------------------------------------------------------------------
// Independent truth: the 10-coordinate free-floating system (v_O, omega, Theta_x, Theta_z),
// T = 1/2 sum over bodies of (m |v_com|^2 + w^T I w), with each body's centre-of-mass velocity
// and angular velocity (in B) built from first principles; the antenna's relative motion comes
// from central differences of its rotation matrix and of its centre-of-mass position, so neither
// the rate maps nor any block formula of eqs. (5)-(11) is used.

struct BodyJacobians {
  Eigen::Matrix<double, 3, 10> Jv;  // centre-of-mass velocity
  Eigen::Matrix<double, 3, 10> Jw;  // angular velocity
};

Eigen::Matrix<double, 10, 10> free_floating_inertia(const ThreeBodyParams& p, const Vector7d& q) {
  Eigen::Matrix<double, 10, 10> M = Eigen::Matrix<double, 10, 10>::Zero();
  auto add = [&](double m, const Eigen::Matrix3d& I_com_B, const BodyJacobians& J) {
    M += m * J.Jv.transpose() * J.Jv + J.Jw.transpose() * I_com_B * J.Jw;
  };
  // Body: v = v_O + omega x rho_c, w = omega.
  BodyJacobians jb;
  jb.Jv.setZero();
  jb.Jw.setZero();
  jb.Jv.block<3, 3>(0, 0).setIdentity();
  jb.Jv.block<3, 3>(0, 3) = -skew(p.body.com_m);
  jb.Jw.block<3, 3>(0, 3).setIdentity();
  add(p.body.mass_kg, p.body.inertia_com_kg_m2, jb);

  auto antenna = [&](const RigidBodyMass& a, const Eigen::Vector3d& r_mount,
                     const Eigen::Matrix3d& dcm_mount, bool is_x, int col) {
    auto dcm = [&](double u, double v) -> Eigen::Matrix3d {
      return dcm_mount * (is_x ? rot2(v) * rot1(u) : rot1(u) * rot2(v));
    };
    const int iu = is_x ? kAlphaX : kAlphaZ;  // first joint column: alpha, then beta
    const double u = q(iu), v = q(iu + 1);
    const Eigen::Matrix3d C = dcm(u, v);
    const Eigen::Vector3d R = r_mount + C * a.com_m;
    BodyJacobians j;
    j.Jv.setZero();
    j.Jw.setZero();
    j.Jv.block<3, 3>(0, 0).setIdentity();
    j.Jv.block<3, 3>(0, 3) = -skew(R);
    j.Jw.block<3, 3>(0, 3).setIdentity();
    const double h = kFdStep;
    for (int k = 0; k < 2; ++k) {
      const double du = k == 0 ? h : 0.0, dv = k == 1 ? h : 0.0;
      const Eigen::Matrix3d dC = (dcm(u + du, v + dv) - dcm(u - du, v - dv)) / (2 * h);
      j.Jw.col(col + k) = vee(dC * C.transpose());  // relative angular velocity, in B
      j.Jv.col(col + k) = dC * a.com_m;
    }
    add(a.mass_kg, C * a.inertia_com_kg_m2 * C.transpose(), j);
  };
  antenna(p.antenna_x, p.r_PxO_B_m, p.dcm_B_Ax0, true, 6);
  antenna(p.antenna_z, p.r_PzO_B_m, p.dcm_B_Az0, false, 8);
  return M;
}

// Generalized velocities of the 10-coordinate system are (v_O, Theta_c', Theta_x', Theta_z'),
// the order of q behind the translation.
Matrix7d truth_simplified(const ThreeBodyParams& p, const Vector7d& q) {
  return free_floating_inertia(p, q).block<7, 7>(3, 3);  // O held fixed: v_O = 0
}

Matrix7d truth_full(const ThreeBodyParams& p, const Vector7d& q) {
  // No external force: the translation is eliminated (total momentum zero), which is the
  // Schur complement of the translational block.
  const Eigen::Matrix<double, 10, 10> M = free_floating_inertia(p, q);
  const Eigen::Matrix3d Mtt = M.block<3, 3>(0, 0);
  const Eigen::Matrix<double, 3, 7> Mtq = M.block<3, 7>(0, 3);
  return M.block<7, 7>(3, 3) - Mtq.transpose() * Mtt.inverse() * Mtq;
}

TEST(GouLiInertia, BothModelsMatchTheIndependentAssemblyOverASweep) {
  const ThreeBodyParams p = paper_section3_params();
  const ThreeBodyModel model(p);
  std::mt19937 rng(kSeed);
  double worst_s = 0.0, worst_f = 0.0;
  for (int n = 0; n < kSweep; ++n) {
    const Vector7d q = random_configuration(rng);
    worst_s = std::max(
        worst_s, (model.inertia_simplified(q) - truth_simplified(p, q)).cwiseAbs().maxCoeff());
    worst_f = std::max(worst_f, (model.inertia_full(q) - truth_full(p, q)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(worst_s, kFiniteDifference);
  EXPECT_LT(worst_f, kFiniteDifference);
  std::printf("[ inertia ] worst |M - truth|: eq.(10) %.3g, eq.(11) %.3g kg m^2\n", worst_s,
              worst_f);
}

TEST(GouLiInertia, ArbitraryMountFramesAndInertiasAlsoMatch) {
  ThreeBodyParams p = paper_section3_params();
  p.antenna_x.inertia_com_kg_m2 << 1.3, 0.05, -0.02, 0.05, 1.1, 0.03, -0.02, 0.03, 0.6;
  p.antenna_z.mass_kg = 11.0;
  p.antenna_z.com_m = Eigen::Vector3d(-0.02, 0.05, 0.2);
  p.dcm_B_Ax0 = rot1(0.3) * rot2(-1.1) * p.dcm_B_Ax0;
  p.dcm_B_Az0 = rot2(0.4) * rot1(0.2);
  const ThreeBodyModel model(p);
  std::mt19937 rng(kSeed + 1);
  for (int n = 0; n < kSweep / 4; ++n) {
    const Vector7d q = random_configuration(rng);
    ASSERT_LT((model.inertia_simplified(q) - truth_simplified(p, q)).cwiseAbs().maxCoeff(),
              kFiniteDifference);
    ASSERT_LT((model.inertia_full(q) - truth_full(p, q)).cwiseAbs().maxCoeff(), kFiniteDifference);
  }
}

TEST(GouLiInertia, SymmetricPositiveDefiniteOverASweepOfGimbalAngles) {
  const ThreeBodyModel model(paper_section3_params());
  std::mt19937 rng(kSeed + 2);
  double min_eig = 1e300;
  for (int n = 0; n < kSweep; ++n) {
    const Vector7d q = random_configuration(rng);
    for (InertiaModel kind : {InertiaModel::kSimplified, InertiaModel::kFull}) {
      const Matrix7d M = model.inertia(q, kind);
      ASSERT_EQ(M, M.transpose());  // exactly: assembled from mirrored blocks
      const Eigen::SelfAdjointEigenSolver<Matrix7d> eig(M);
      ASSERT_GT(eig.eigenvalues()(0), 0.0);
      min_eig = std::min(min_eig, eig.eigenvalues()(0));
    }
  }
  std::printf("[ inertia ] smallest eigenvalue over the sweep: %.4f kg m^2\n", min_eig);
  // Bounded away from zero: at alpha_x = +-90 deg the beta_x axis lies along the X antenna's
  // boresight, whose inertia about the mount is 0.7 + 17.5 (0.0117^2 + 0.0031^2) kg m^2.
  EXPECT_GT(min_eig, 0.6);
}

TEST(GouLiInertia, TimeVaryingInGimbalAnglesOnlyNotInBodyAngles) {
  const ThreeBodyModel model(paper_section3_params());
  Vector7d q = Vector7d::Zero();
  q(kAlphaX) = 0.4;
  q(kBetaZ) = -1.2;
  Vector7d q_body = q;
  q_body.head<3>() = Eigen::Vector3d(0.03, -0.02, 0.01);
  EXPECT_EQ(model.inertia_full(q), model.inertia_full(q_body));
  EXPECT_EQ(model.inertia_simplified(q), model.inertia_simplified(q_body));
  Vector7d q2 = q;
  q2(kBetaX) = 1.0;
  EXPECT_GT((model.inertia_full(q) - model.inertia_full(q2)).cwiseAbs().maxCoeff(), 0.1);
}

// Zero gimbal angles: everything by hand from the section 3 numbers and the parallel-axis
// theorem, written out without the model's helpers.
TEST(GouLiInertia, ZeroAnglesEqualTheCompositeRigidBodyInertia) {
  const double mc = 597.0, ma = 17.5, m = mc + 2 * ma;
  const Eigen::Vector3d rho_c(-0.0886, -0.0004, -0.0030);
  Eigen::Matrix3d Ic;
  Ic << 150.4, 7.3, 5.7, 7.3, 154.1, 3.7, 5.7, 3.7, 159.1;
  auto pa = [](double mass, const Eigen::Vector3d& d) {  // parallel-axis term
    Eigen::Matrix3d t;
    t << d.y() * d.y() + d.z() * d.z(), -d.x() * d.y(), -d.x() * d.z(),  //
        -d.x() * d.y(), d.x() * d.x() + d.z() * d.z(), -d.y() * d.z(),   //
        -d.x() * d.z(), -d.y() * d.z(), d.x() * d.x() + d.y() * d.y();
    return Eigen::Matrix3d(mass * t);
  };
  // X antenna at zero angles: its (x, y, z) axes are the body's (Y, Z, X), so its centre of mass
  // (11.7, 3.1, 140) mm sits at (140, 11.7, 3.1) mm from its mount, and its inertia
  // diag(1.4, 1.4, 0.7) becomes diag(0.7, 1.4, 1.4) in B. The Z antenna is aligned with B.
  const Eigen::Vector3d Rx =
      Eigen::Vector3d(0.8004, 0.0023, -0.9460) + Eigen::Vector3d(0.1400, 0.0117, 0.0031);
  const Eigen::Vector3d Rz =
      Eigen::Vector3d(0.8004, 0.0023, 0.9340) + Eigen::Vector3d(0.0117, 0.0031, 0.1400);
  const Eigen::Matrix3d Ix_B = Eigen::Vector3d(0.7, 1.4, 1.4).asDiagonal();
  const Eigen::Matrix3d Iz_B = Eigen::Vector3d(1.4, 1.4, 0.7).asDiagonal();
  const Eigen::Matrix3d I_O = Ic + pa(mc, rho_c) + Ix_B + pa(ma, Rx) + Iz_B + pa(ma, Rz);
  const Eigen::Vector3d rc = (mc * rho_c + ma * Rx + ma * Rz) / m;
  const Eigen::Matrix3d I_G = I_O - pa(m, rc);  // about the system centre of mass

  const ThreeBodyModel model(paper_section3_params());
  const Vector7d q0 = Vector7d::Zero();
  EXPECT_LT(rel_diff(model.inertia_simplified(q0).block<3, 3>(0, 0), I_O), kExact);
  EXPECT_LT(rel_diff(model.inertia_full(q0).block<3, 3>(0, 0), I_G), kExact);
  EXPECT_LT((model.system_com_B(q0) - rc).norm(), kExact);
  EXPECT_NEAR(rc.x(), -0.0351669, 1e-7);  // the reference point O is 35 mm off the CoM in x

  // Each antenna about its mount: its joint axes at zero angles are its own x and y axes.
  const Eigen::Vector3d rho_a(0.0117, 0.0031, 0.1400);
  const Eigen::Matrix3d Ia_P =
      Eigen::Vector3d(1.4, 1.4, 0.7).asDiagonal().toDenseMatrix() + pa(ma, rho_a);
  const Matrix7d Ms = model.inertia_simplified(q0);
  EXPECT_LT(rel_diff(Ms.block<2, 2>(kAlphaX, kAlphaX), Ia_P.block<2, 2>(0, 0)), kExact);
  EXPECT_LT(rel_diff(Ms.block<2, 2>(kAlphaZ, kAlphaZ), Ia_P.block<2, 2>(0, 0)), kExact);
  const Eigen::Matrix2d xz = Ms.block<2, 2>(kAlphaX, kAlphaZ);
  EXPECT_EQ(xz, Eigen::Matrix2d::Zero());  // eq. (10): the antennas are uncoupled
  // Z antenna, alpha_z about X_B through the mount: the coupling to roll is the antenna's
  // inertia about X_B through the mount plus the transfer term m_a r_z x (e_x x rho_a).
  const Eigen::Vector3d r_z(0.8004, 0.0023, 0.9340);
  const Eigen::Vector3d col = Ia_P.col(0) + ma * r_z.cross(Eigen::Vector3d::UnitX().cross(rho_a));
  EXPECT_LT((Ms.block<3, 1>(0, kAlphaZ) - col).norm(), kExact * 10);
}

// Eq. (11) with the printed plus sign on the antenna-antenna block would not be the inertia of
// the system: it is the Schur complement (momentum balance) only with the minus sign.
TEST(GouLiInertia, AntennaCouplingSignOfEquation11FollowsTheMomentumBalance) {
  const ThreeBodyParams p = paper_section3_params();
  const ThreeBodyModel model(p);
  Vector7d q = Vector7d::Zero();
  q(kAlphaX) = 0.7;
  q(kBetaX) = -0.4;
  q(kAlphaZ) = 1.1;
  q(kBetaZ) = 0.3;
  const Matrix7d M = model.inertia_full(q);
  const Matrix7d truth = truth_full(p, q);
  Matrix7d printed = M;
  printed.block<2, 2>(kAlphaX, kAlphaZ) *= -1.0;
  printed.block<2, 2>(kAlphaZ, kAlphaX) *= -1.0;
  EXPECT_LT((M - truth).cwiseAbs().maxCoeff(), kFiniteDifference);
  EXPECT_GT((printed - truth).cwiseAbs().maxCoeff(), 1e-3);
  // The block is the reduced-mass coupling -(m_x m_z / m) (rho_x x)^T (rho_z x): nonzero.
  const Eigen::Matrix2d xz = M.block<2, 2>(kAlphaX, kAlphaZ);
  EXPECT_GT(xz.cwiseAbs().maxCoeff(), 1e-3);
}

// The full matrix removes exactly (1/m) B^T B from eq. (10), B the map from rates to linear
// momentum relative to O: the centre of mass of the whole satellite does not move.
TEST(GouLiInertia, FullModelKeepsTheSystemCentreOfMassFixed) {
  const ThreeBodyParams p = paper_section3_params();
  const ThreeBodyModel model(p);
  std::mt19937 rng(kSeed + 3);
  for (int n = 0; n < 20; ++n) {
    const Vector7d q = random_configuration(rng);
    const Matrix7d diff = model.inertia_simplified(q) - model.inertia_full(q);
    // Positive semi-definite of rank <= 3.
    const Eigen::SelfAdjointEigenSolver<Matrix7d> eig(diff);
    EXPECT_GT(eig.eigenvalues()(0), -1e-10);
    EXPECT_LT(std::abs(eig.eigenvalues()(3)), 1e-10);
  }
}

// Eq. (12): e_11 is a trigonometric polynomial of degree <= 2 in each gimbal angle. A 5^4 DFT
// recovers all of it (checked off-grid) and counts its terms in the paper's real form
// sum a sin(i ax + j az + k bx + l bz) + b cos(...). The full model has 73 terms - the paper
// counts "as many as 74" -, the simplified one 27 (its X and Z antenna terms do not mix).
struct Harmonics {
  std::vector<std::array<int, 4>> index;
  std::vector<std::complex<double>> coeff;
};

Harmonics e11_harmonics(const ThreeBodyModel& model, InertiaModel kind) {
  constexpr int N = 5;
  std::vector<double> v(N * N * N * N);
  auto at = [](int a, int b, int c, int d) { return ((a * N + b) * N + c) * N + d; };
  for (int a = 0; a < N; ++a)
    for (int b = 0; b < N; ++b)
      for (int c = 0; c < N; ++c)
        for (int d = 0; d < N; ++d) {
          Vector7d q = Vector7d::Zero();
          q(kAlphaX) = 2 * kPi * a / N;
          q(kAlphaZ) = 2 * kPi * b / N;
          q(kBetaX) = 2 * kPi * c / N;
          q(kBetaZ) = 2 * kPi * d / N;
          v[static_cast<std::size_t>(at(a, b, c, d))] = model.inertia(q, kind)(0, 0);
        }
  Harmonics h;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      for (int k = -2; k <= 2; ++k)
        for (int l = -2; l <= 2; ++l) {
          std::complex<double> s = 0.0;
          for (int a = 0; a < N; ++a)
            for (int b = 0; b < N; ++b)
              for (int c = 0; c < N; ++c)
                for (int d = 0; d < N; ++d) {
                  const double ph = 2 * kPi * (i * a + j * b + k * c + l * d) / N;
                  s += v[static_cast<std::size_t>(at(a, b, c, d))] * std::polar(1.0, -ph);
                }
          h.index.push_back({i, j, k, l});
          h.coeff.push_back(s / double(N * N * N * N));
        }
  return h;
}

int count_real_terms(const Harmonics& h, double tol) {
  int n = 0;
  for (std::size_t t = 0; t < h.index.size(); ++t) {
    const auto& ix = h.index[t];
    const std::array<int, 4> neg{-ix[0], -ix[1], -ix[2], -ix[3]};
    if (ix < neg) continue;  // count each +-n pair once
    const bool constant = ix == neg;
    const double cos_c = constant ? h.coeff[t].real() : 2 * h.coeff[t].real();
    const double sin_c = constant ? 0.0 : -2 * h.coeff[t].imag();
    n += (std::abs(cos_c) > tol) + (std::abs(sin_c) > tol);
  }
  return n;
}

TEST(GouLiInertia, Equation12StructureOfTheFirstElement) {
  const ThreeBodyModel model(paper_section3_params());
  std::mt19937 rng(kSeed + 4);
  for (InertiaModel kind : {InertiaModel::kSimplified, InertiaModel::kFull}) {
    const Harmonics h = e11_harmonics(model, kind);
    for (int n = 0; n < 50; ++n) {  // off-grid reconstruction: no harmonic above 2 exists
      const Vector7d q = random_configuration(rng);
      std::complex<double> f = 0.0;
      for (std::size_t t = 0; t < h.index.size(); ++t) {
        const auto& ix = h.index[t];
        f += h.coeff[t] * std::polar(1.0, ix[0] * q(kAlphaX) + ix[1] * q(kAlphaZ) +
                                              ix[2] * q(kBetaX) + ix[3] * q(kBetaZ));
      }
      ASSERT_NEAR(f.real(), model.inertia(q, kind)(0, 0), 1e-10);
    }
    const int terms = count_real_terms(h, 1e-9);
    std::printf("[ eq. 12 ] e_11 of eq. (%d): %d trigonometric terms\n",
                kind == InertiaModel::kFull ? 11 : 10, terms);
    EXPECT_EQ(terms, kind == InertiaModel::kFull ? 73 : 27);
  }
}

// ---------------------------------------------------------------------------------------------
// Parameters and their errors

TEST(GouLiParams, Section3Values) {
  const ThreeBodyParams p = paper_section3_params();
  EXPECT_EQ(p.body.mass_kg, 597.0);
  EXPECT_EQ(p.body.inertia_com_kg_m2(1, 1), 154.1);
  EXPECT_EQ(p.body.inertia_com_kg_m2(0, 2), 5.7);
  EXPECT_NEAR(p.body.com_m.x(), -0.0886, 1e-15);
  EXPECT_NEAR(p.r_PxO_B_m.z(), -0.946, 1e-15);
  EXPECT_NEAR(p.r_PzO_B_m.z(), 0.934, 1e-15);
  EXPECT_EQ(p.antenna_x.mass_kg, 17.5);
  EXPECT_NEAR(p.antenna_z.com_m.z(), 0.140, 1e-15);
  EXPECT_EQ(p.antenna_z.inertia_com_kg_m2(2, 2), 0.7);
  EXPECT_NEAR(ThreeBodyModel(p).total_mass_kg(), 632.0, 1e-12);
}

void expect_rejected(const ThreeBodyParams& p, const std::string& field) {
  try {
    const ThreeBodyModel m(p);
    ADD_FAILURE() << "accepted bad " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(GouLiParams, EveryNonPhysicalParameterIsRejectedByName) {
  const ThreeBodyParams good = paper_section3_params();
  EXPECT_NO_THROW(ThreeBodyModel{good});
  ThreeBodyParams p = good;
  p.antenna_x.mass_kg = 0.0;
  expect_rejected(p, "antenna_x.mass_kg");
  p = good;
  p.body.mass_kg = std::nan("");
  expect_rejected(p, "body.mass_kg");
  p = good;
  p.body.inertia_com_kg_m2(0, 1) = 7.4;  // not symmetric
  expect_rejected(p, "body.inertia_com_kg_m2");
  p = good;
  p.antenna_z.inertia_com_kg_m2 = Eigen::Vector3d(1.4, -1.4, 0.7).asDiagonal();
  expect_rejected(p, "antenna_z.inertia_com_kg_m2");
  p = good;
  p.antenna_z.inertia_com_kg_m2 = Eigen::Vector3d(0.5, 0.5, 1.5).asDiagonal();  // triangle
  expect_rejected(p, "antenna_z.inertia_com_kg_m2");
  p = good;
  p.antenna_x.com_m.y() = std::numeric_limits<double>::infinity();
  expect_rejected(p, "antenna_x.com_m");
  p = good;
  p.r_PzO_B_m.x() = std::nan("");
  expect_rejected(p, "r_PzO_B_m");
  p = good;
  p.dcm_B_Ax0.col(0) *= -1.0;  // a reflection
  expect_rejected(p, "dcm_B_Ax0");
  p = good;
  p.dcm_B_Az0(0, 0) = 1.1;
  expect_rejected(p, "dcm_B_Az0");
}

}  // namespace
}  // namespace hil::adcs::gou_li
