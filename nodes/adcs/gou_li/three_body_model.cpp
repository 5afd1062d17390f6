#include "nodes/adcs/gou_li/three_body_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>
#include <string>

namespace hil::adcs::gou_li {

namespace {

constexpr double kMm = 1e-3;                  // [m] per mm
constexpr double kSymmetryTolerance = 1e-9;   // relative, for inertia and DCM checks
constexpr double kTriangleTolerance = 1e-12;  // relative slack on I1 <= I2 + I3

[[noreturn]] void fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument("three-body model parameter '" + field + "': " + why);
}

template <class Derived>
void check_finite(const std::string& field, const Eigen::MatrixBase<Derived>& v) {
  if (!v.allFinite()) fail(field, "must be finite");
}

void check_body(const std::string& name, const RigidBodyMass& b) {
  if (!std::isfinite(b.mass_kg) || b.mass_kg <= 0.0) {
    fail(name + ".mass_kg", "must be positive and finite, got " + std::to_string(b.mass_kg));
  }
  check_finite(name + ".com_m", b.com_m);
  const std::string field = name + ".inertia_com_kg_m2";
  const Eigen::Matrix3d& J = b.inertia_com_kg_m2;
  check_finite(field, J);
  const double scale = J.cwiseAbs().maxCoeff();
  if (scale <= 0.0) fail(field, "must not be zero");
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > kSymmetryTolerance * scale) {
    fail(field, "must be symmetric");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(J);
  const Eigen::Vector3d l = eig.eigenvalues();  // ascending
  if (l(0) <= 0.0) fail(field, "must be positive definite");
  // A rigid body's principal moments obey the triangle inequality (each is a sum of two of the
  // three second moments of the mass distribution).
  if (l(2) > (l(0) + l(1)) * (1.0 + kTriangleTolerance)) {
    fail(field, "principal moments violate the triangle inequality I3 <= I1 + I2");
  }
}

void check_rotation(const std::string& field, const Eigen::Matrix3d& C) {
  check_finite(field, C);
  const double orth = (C.transpose() * C - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > kSymmetryTolerance || std::abs(C.determinant() - 1.0) > kSymmetryTolerance) {
    fail(field, "must be a proper rotation matrix (orthonormal, determinant +1)");
  }
}

}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& a) noexcept {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

Eigen::Matrix3d point_mass_inertia(double mass_kg, const Eigen::Vector3d& d_m) noexcept {
  return mass_kg * (d_m.squaredNorm() * Eigen::Matrix3d::Identity() - d_m * d_m.transpose());
}

Eigen::Matrix3d rot1(double angle_rad) noexcept {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  r << 1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c;
  return r;
}

Eigen::Matrix3d rot2(double angle_rad) noexcept {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  Eigen::Matrix3d r;
  r << c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c;
  return r;
}

Eigen::Matrix3d dcm_Ax0_Ax(double alpha_x_rad, double beta_x_rad) noexcept {
  return rot2(beta_x_rad) * rot1(alpha_x_rad);
}

Eigen::Matrix3d dcm_Az0_Az(double alpha_z_rad, double beta_z_rad) noexcept {
  return rot1(alpha_z_rad) * rot2(beta_z_rad);
}

RateMap rate_map_x(double alpha_x_rad) noexcept {
  RateMap s;
  s << 1.0, 0.0, 0.0, std::cos(alpha_x_rad), 0.0, -std::sin(alpha_x_rad);
  return s;
}

RateMap rate_map_z(double beta_z_rad) noexcept {
  RateMap s;
  s << std::cos(beta_z_rad), 0.0, 0.0, 1.0, std::sin(beta_z_rad), 0.0;
  return s;
}

ThreeBodyParams paper_section3_params() {
  ThreeBodyParams p;
  p.body.mass_kg = 597.0;
  p.body.com_m = Eigen::Vector3d(-88.6, -0.4, -3.0) * kMm;
  p.body.inertia_com_kg_m2 << 150.4, 7.3, 5.7, 7.3, 154.1, 3.7, 5.7, 3.7, 159.1;
  RigidBodyMass antenna;
  antenna.mass_kg = 17.5;
  antenna.com_m = Eigen::Vector3d(11.7, 3.1, 140.0) * kMm;
  antenna.inertia_com_kg_m2 = Eigen::Vector3d(1.4, 1.4, 0.7).asDiagonal();
  p.antenna_x = antenna;
  p.antenna_z = antenna;
  p.r_PxO_B_m = Eigen::Vector3d(800.4, 2.3, -946.0) * kMm;
  p.r_PzO_B_m = Eigen::Vector3d(800.4, 2.3, 934.0) * kMm;
  // epsilon_ax^0: z parallel to OX, x parallel to OY, hence y = z x x parallel to OZ.
  p.dcm_B_Ax0 << 0.0, 0.0, 1.0,  //
      1.0, 0.0, 0.0,             //
      0.0, 1.0, 0.0;
  p.dcm_B_Az0.setIdentity();
  return p;
}

ThreeBodyModel::ThreeBodyModel(const ThreeBodyParams& params) : params_(params) {
  check_body("body", params_.body);
  check_body("antenna_x", params_.antenna_x);
  check_body("antenna_z", params_.antenna_z);
  check_finite("r_PxO_B_m", params_.r_PxO_B_m);
  check_finite("r_PzO_B_m", params_.r_PzO_B_m);
  check_rotation("dcm_B_Ax0", params_.dcm_B_Ax0);
  check_rotation("dcm_B_Az0", params_.dcm_B_Az0);

  m_ = params_.body.mass_kg + params_.antenna_x.mass_kg + params_.antenna_z.mass_kg;
  // Parallel-axis theorem: the body about O, each antenna about its mount centre.
  I_body_O_ =
      params_.body.inertia_com_kg_m2 + point_mass_inertia(params_.body.mass_kg, params_.body.com_m);
  I_ax_P_ = params_.antenna_x.inertia_com_kg_m2 +
            point_mass_inertia(params_.antenna_x.mass_kg, params_.antenna_x.com_m);
  I_az_P_ = params_.antenna_z.inertia_com_kg_m2 +
            point_mass_inertia(params_.antenna_z.mass_kg, params_.antenna_z.com_m);
}

ConfigurationTerms ThreeBodyModel::terms(const Vector7d& q) const noexcept {
  const ThreeBodyParams& p = params_;
  ConfigurationTerms t;
  t.C_ax = p.dcm_B_Ax0 * dcm_Ax0_Ax(q(kAlphaX), q(kBetaX));
  t.C_az = p.dcm_B_Az0 * dcm_Az0_Az(q(kAlphaZ), q(kBetaZ));
  t.S_x = rate_map_x(q(kAlphaX));
  t.S_z = rate_map_z(q(kBetaZ));
  t.I_ax = I_ax_P_;
  t.I_az = I_az_P_;

  const double m_x = p.antenna_x.mass_kg;
  const double m_z = p.antenna_z.mass_kg;
  const Eigen::Vector3d rho_x_B = t.C_ax * p.antenna_x.com_m;  // C_ax rho_axc
  const Eigen::Vector3d rho_z_B = t.C_az * p.antenna_z.com_m;
  const Eigen::Vector3d R_x = p.r_PxO_B_m + rho_x_B;  // X antenna centre of mass from O
  const Eigen::Vector3d R_z = p.r_PzO_B_m + rho_z_B;

  // Eq. (4).
  t.r_c = (p.body.mass_kg * p.body.com_m + m_x * R_x + m_z * R_z) / m_;

  // Eq. (3): each antenna's central inertia rotated into B plus its parallel-axis term.
  t.I = I_body_O_ + t.C_ax * p.antenna_x.inertia_com_kg_m2 * t.C_ax.transpose() +
        point_mass_inertia(m_x, R_x) + t.C_az * p.antenna_z.inertia_com_kg_m2 * t.C_az.transpose() +
        point_mass_inertia(m_z, R_z);

  // Eqs. (5)/(6): integral of (r + rho)~ rho~^T dm, split at the mount centre, then right-
  // multiplied by C so the columns are antenna-frame components:
  //   I_cax = m_ax r~_ax C_ax rho~_axc^T + C_ax I_ax(P_x).
  t.I_cax =
      m_x * skew(p.r_PxO_B_m) * t.C_ax * skew(p.antenna_x.com_m).transpose() + t.C_ax * I_ax_P_;
  t.I_caz =
      m_z * skew(p.r_PzO_B_m) * t.C_az * skew(p.antenna_z.com_m).transpose() + t.C_az * I_az_P_;
  return t;
}

Eigen::Vector3d ThreeBodyModel::system_com_B(const Vector7d& q) const noexcept {
  const ThreeBodyParams& p = params_;
  const Eigen::Vector3d R_x =
      p.r_PxO_B_m + p.dcm_B_Ax0 * dcm_Ax0_Ax(q(kAlphaX), q(kBetaX)) * p.antenna_x.com_m;
  const Eigen::Vector3d R_z =
      p.r_PzO_B_m + p.dcm_B_Az0 * dcm_Az0_Az(q(kAlphaZ), q(kBetaZ)) * p.antenna_z.com_m;
  return (p.body.mass_kg * p.body.com_m + p.antenna_x.mass_kg * R_x + p.antenna_z.mass_kg * R_z) /
         m_;
}

namespace {

// Writes the upper blocks and mirrors them: the matrix is symmetric by construction.
Matrix7d assemble(const Eigen::Matrix3d& cc, const Eigen::Matrix<double, 3, 2>& cx,
                  const Eigen::Matrix<double, 3, 2>& cz, const Eigen::Matrix2d& xx,
                  const Eigen::Matrix2d& xz, const Eigen::Matrix2d& zz) noexcept {
  Matrix7d M;
  M.block<3, 3>(0, 0) = 0.5 * (cc + cc.transpose());
  M.block<3, 2>(0, 3) = cx;
  M.block<3, 2>(0, 5) = cz;
  M.block<2, 3>(3, 0) = cx.transpose();
  M.block<2, 3>(5, 0) = cz.transpose();
  M.block<2, 2>(3, 3) = 0.5 * (xx + xx.transpose());
  M.block<2, 2>(3, 5) = xz;
  M.block<2, 2>(5, 3) = xz.transpose();
  M.block<2, 2>(5, 5) = 0.5 * (zz + zz.transpose());
  return M;
}

}  // namespace

Matrix7d ThreeBodyModel::inertia_simplified(const Vector7d& q) const noexcept {
  const ConfigurationTerms t = terms(q);
  // Eq. (10): [[I, I_cax S_x, I_caz S_z], [S_x^T I_axc, S_x^T I_ax S_x, 0],
  //            [S_z^T I_azc, 0, S_z^T I_az S_z]].
  return assemble(t.I, t.I_cax * t.S_x, t.I_caz * t.S_z, t.S_x.transpose() * t.I_ax * t.S_x,
                  Eigen::Matrix2d::Zero(), t.S_z.transpose() * t.I_az * t.S_z);
}

Matrix7d ThreeBodyModel::inertia_full(const Vector7d& q) const noexcept {
  const ConfigurationTerms t = terms(q);
  const double m_x = params_.antenna_x.mass_kg;
  const double m_z = params_.antenna_z.mass_kg;
  const Eigen::Matrix3d rc = skew(t.r_c);
  const Eigen::Matrix3d px = skew(params_.antenna_x.com_m);  // rho~_axc, in Ax
  const Eigen::Matrix3d pz = skew(params_.antenna_z.com_m);  // rho~_azc, in Az
  // Eq. (11), with m_az in block (1,3) and a minus sign in block (2,3) (see README).
  const Eigen::Matrix3d cc = t.I - m_ * rc * rc.transpose();
  const Eigen::Matrix<double, 3, 2> cx = (t.I_cax - m_x * rc * t.C_ax * px.transpose()) * t.S_x;
  const Eigen::Matrix<double, 3, 2> cz = (t.I_caz - m_z * rc * t.C_az * pz.transpose()) * t.S_z;
  const Eigen::Matrix2d xx =
      t.S_x.transpose() * (t.I_ax - (m_x * m_x / m_) * px * px.transpose()) * t.S_x;
  const Eigen::Matrix2d zz =
      t.S_z.transpose() * (t.I_az - (m_z * m_z / m_) * pz * pz.transpose()) * t.S_z;
  const Eigen::Matrix2d xz = -(m_x * m_z / m_) * t.S_x.transpose() * px * t.C_ax.transpose() *
                             t.C_az * pz.transpose() * t.S_z;
  return assemble(cc, cx, cz, xx, xz, zz);
}

Matrix7d ThreeBodyModel::inertia(const Vector7d& q, InertiaModel kind) const noexcept {
  return kind == InertiaModel::kFull ? inertia_full(q) : inertia_simplified(q);
}

}  // namespace hil::adcs::gou_li
