#pragma once
/// @file in_plane_rotation.hpp
/// The geometric core of seed 001's wheel laws: with wheels only in the body x-y plane (the
/// paper's "xoy plane"), the body can be turned only about axes in that plane. For two unit
/// directions a and b (body frame) the rotation axes q that carry a onto b are those with
/// q . a = q . b; requiring q_z = 0 leaves one axis,
///   q ~ e_z x (b - a).
/// With a = e_x this is the paper's eq. (24) (b = H/|H|, "q_x = h_y, q_y = 1 - h_x" once H is
/// normalised; the printed |H|^2 is read as |H| so that q is dimensionless), eq. (28)
/// (b = e_xf) and, with a = e_y, eq. (30) (b = e_yf): q = (1 - e_yfy, e_yfx, 0).
///
/// The plane may be given by another normal n (the wheel-rate plane of a body with products of
/// inertia, see body_model.hpp): q ~ n x (b - a).
///
/// Sign convention: the BODY turns by +angle about +axis (right hand, axis fixed in the body),
/// R(axis, angle) a = b in current body coordinates; after the turn the inertially fixed
/// direction that read b reads a. The axis sign is chosen so that angle is in [0, pi].
///
/// Real-time note: pure, no allocation.

#include <Eigen/Core>

namespace hil::adcs::zhang_hao {

struct InPlaneRotation {
  Eigen::Vector3d axis_B = Eigen::Vector3d::UnitX();  ///< unit, perpendicular to the plane normal
  double angle_rad = 0.0;                             ///< [rad] in [0, pi]
};

/// Rotation about an in-plane axis (plane normal n_B, default the body z axis) that turns the
/// body so that a_B is carried onto b_B. a_B, b_B need not be unit but must be non-zero;
/// n_B must be unit. Degenerate cases: b = a gives angle 0 (axis: in-plane, perpendicular to a,
/// or x); b the mirror image of a in the plane (b - a along n) admits every in-plane axis; the
/// one perpendicular to a's in-plane part is returned (x if a is along n).
[[nodiscard]] InPlaneRotation in_plane_rotation(
    const Eigen::Vector3d& a_B, const Eigen::Vector3d& b_B,
    const Eigen::Vector3d& n_B = Eigen::Vector3d::UnitZ()) noexcept;

/// [rad] Signed angle of the rotation about unit axis u that carries the part of a
/// perpendicular to u onto the part of b perpendicular to u, in (-pi, pi]. 0 if either part is
/// zero.
[[nodiscard]] double signed_angle_about(const Eigen::Vector3d& u, const Eigen::Vector3d& a,
                                        const Eigen::Vector3d& b) noexcept;

/// [rad] Angle between two non-zero vectors, in [0, pi] (atan2 form, accurate near 0 and pi).
[[nodiscard]] double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept;

}  // namespace hil::adcs::zhang_hao
