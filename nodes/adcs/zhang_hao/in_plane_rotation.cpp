#include "nodes/adcs/zhang_hao/in_plane_rotation.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace hil::adcs::zhang_hao {

double signed_angle_about(const Eigen::Vector3d& u, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b) noexcept {
  const Eigen::Vector3d ap = a - a.dot(u) * u, bp = b - b.dot(u) * u;
  if (ap.isZero(0.0) || bp.isZero(0.0)) return 0.0;
  return std::atan2(u.dot(ap.cross(bp)), ap.dot(bp));
}

double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

InPlaneRotation in_plane_rotation(const Eigen::Vector3d& a_B, const Eigen::Vector3d& b_B,
                                  const Eigen::Vector3d& n_B) noexcept {
  InPlaneRotation out;
  const Eigen::Vector3d a = a_B.normalized(), b = b_B.normalized();
  // In-plane unit perpendicular to a's in-plane part (fallback axis for degenerate cases).
  auto perpendicular_to_a = [&] {
    const Eigen::Vector3d v = n_B.cross(a);
    if (v.norm() > 1e-12) return Eigen::Vector3d(v.normalized());
    // a along n: any in-plane axis; the body x axis projected into the plane.
    Eigen::Vector3d x = Eigen::Vector3d::UnitX() - n_B.x() * n_B;
    if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - n_B.y() * n_B;
    return Eigen::Vector3d(x.normalized());
  };

  const Eigen::Vector3d d = b - a;
  Eigen::Vector3d q = n_B.cross(d);
  if (q.norm() <= 1e-12 * (1.0 + d.norm())) {
    // b = a, or b - a along n (b the mirror of a): every in-plane axis keeps q.a = q.b.
    q = perpendicular_to_a();
  } else {
    q.normalize();
  }
  double angle = signed_angle_about(q, a, b);
  if (angle < 0.0) {
    angle = -angle;
    q = -q;
  }
  out.axis_B = q;
  out.angle_rad = angle;
  return out;
}

}  // namespace hil::adcs::zhang_hao
