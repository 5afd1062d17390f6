// The in-plane rotation of eqs. (24), (28), (30): the axis lies in the x-y plane, the turn
// carries a onto b, the printed component formulas are reproduced, degenerate cases are
// handled, and Eigen's quaternion convention is pinned to v_N = R(q_BN) v_B.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <numbers>
#include <random>

#include "nodes/adcs/zhang_hao/in_plane_rotation.hpp"

namespace hil::adcs::zhang_hao {
namespace {

constexpr double kTol = 1e-12;
constexpr double kPi = std::numbers::pi;

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

TEST(Conventions, EigenQuaternionRotatesBodyToInertial) {
  // q_BN for a body turned +90 deg about inertial z: body x points along inertial y.
  const Eigen::Quaterniond q_BN(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()));
  EXPECT_NEAR(q_BN.w(), std::sqrt(0.5), kTol);  // scalar first in the constructor (w, x, y, z)
  EXPECT_LE((q_BN * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), kTol);
  EXPECT_LE((q_BN.toRotationMatrix().col(0) - Eigen::Vector3d::UnitY()).norm(), kTol);
  // A body-axis turn composes on the right: q' = q (x) q_turn.
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitX()));
  EXPECT_LE(((q_BN * turn) * Eigen::Vector3d::UnitY() - q_BN * Eigen::Vector3d::UnitZ()).norm(),
            kTol);
}

TEST(InPlaneRotation, CarriesAOntoBAboutAnAxisInTheWheelPlane) {
  std::mt19937_64 rng(24);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector3d a = random_unit(rng), b = random_unit(rng);
    const InPlaneRotation r = in_plane_rotation(a, b);
    EXPECT_NEAR(r.axis_B.z(), 0.0, kTol);
    EXPECT_NEAR(r.axis_B.norm(), 1.0, kTol);
    EXPECT_GE(r.angle_rad, 0.0);
    EXPECT_LE(r.angle_rad, kPi);
    EXPECT_LE((Eigen::AngleAxisd(r.angle_rad, r.axis_B) * a - b).norm(), 1e-9) << k;
  }
}

TEST(InPlaneRotation, GeneralPlaneNormal) {
  std::mt19937_64 rng(28);
  const Eigen::Vector3d n = Eigen::Vector3d(0.012, -0.008, 1.0).normalized();
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d a = random_unit(rng), b = random_unit(rng);
    const InPlaneRotation r = in_plane_rotation(a, b, n);
    EXPECT_NEAR(r.axis_B.dot(n), 0.0, kTol);
    EXPECT_LE((Eigen::AngleAxisd(r.angle_rad, r.axis_B) * a - b).norm(), 1e-9) << k;
  }
}

TEST(InPlaneRotation, ReproducesEquation24And28) {
  // Eq. (24)/(28) with m = e_x: q = (h_y, 1 - h_x, 0) for unit h, up to sign and length.
  std::mt19937_64 rng(2428);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d h = random_unit(rng);
    const Eigen::Vector3d paper(h.y(), 1.0 - h.x(), 0.0);
    const InPlaneRotation r = in_plane_rotation(Eigen::Vector3d::UnitX(), h);
    EXPECT_LE(r.axis_B.cross(paper.normalized()).norm(), 1e-9) << k;
  }
}

TEST(InPlaneRotation, ReproducesEquation30) {
  // Eq. (30) with e_y: q = (1 - e_yfy, e_yfx, 0).
  std::mt19937_64 rng(30);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Vector3d f = random_unit(rng);
    const Eigen::Vector3d paper(1.0 - f.y(), f.x(), 0.0);
    const InPlaneRotation r = in_plane_rotation(Eigen::Vector3d::UnitY(), f);
    EXPECT_LE(r.axis_B.cross(paper.normalized()).norm(), 1e-9) << k;
  }
}

TEST(InPlaneRotation, QuarterTurnInThePlaneIsAHalfTurnAboutTheBisector) {
  // x onto y cannot be a turn about z: it is a half turn about (1, 1, 0)/sqrt(2).
  const InPlaneRotation r = in_plane_rotation(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY());
  EXPECT_NEAR(r.angle_rad, kPi, 1e-12);
  EXPECT_NEAR(std::abs(r.axis_B.dot(Eigen::Vector3d(1, 1, 0).normalized())), 1.0, kTol);
}

TEST(InPlaneRotation, DegenerateCases) {
  const Eigen::Vector3d a = Eigen::Vector3d(1, 2, 0.5).normalized();
  // b = a: no turn.
  const InPlaneRotation same = in_plane_rotation(a, a);
  EXPECT_EQ(same.angle_rad, 0.0);
  EXPECT_NEAR(same.axis_B.z(), 0.0, kTol);
  // b the mirror of a in the plane: a turn about the in-plane axis perpendicular to a.
  const Eigen::Vector3d mirror(a.x(), a.y(), -a.z());
  const InPlaneRotation m = in_plane_rotation(a, mirror);
  EXPECT_NEAR(m.axis_B.dot(a), 0.0, kTol);
  EXPECT_LE((Eigen::AngleAxisd(m.angle_rad, m.axis_B) * a - mirror).norm(), 1e-12);
  // a along z onto -z: a half turn about an in-plane axis.
  const InPlaneRotation flip =
      in_plane_rotation(Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ());
  EXPECT_NEAR(flip.angle_rad, kPi, 1e-12);
  EXPECT_NEAR(flip.axis_B.z(), 0.0, kTol);
}

TEST(SignedAngleAbout, SignAndRange) {
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(signed_angle_about(z, Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()), kPi / 2,
              kTol);
  EXPECT_NEAR(signed_angle_about(z, Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitX()), -kPi / 2,
              kTol);
  EXPECT_EQ(signed_angle_about(z, z, Eigen::Vector3d::UnitX()), 0.0);
  EXPECT_NEAR(angle_between(Eigen::Vector3d(1, 1e-9, 0), Eigen::Vector3d::UnitX()), 1e-9, 1e-20);
}

}  // namespace
}  // namespace hil::adcs::zhang_hao
