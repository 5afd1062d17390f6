#include "nodes/dynamics/multibody/multibody.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <stdexcept>

namespace hil::multibody {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// Spatial inertia about a frame's origin of a body of mass m, centre of mass c and inertia
// J_c about c (all in that frame): [J_c + m c~ c~^T, m c~; m c~^T, m 1] (Featherstone 2.63).
Matrix6d spatial_inertia(double m, const Eigen::Vector3d& c, const Eigen::Matrix3d& J_c) {
  const Eigen::Matrix3d cx = skew(c);
  Matrix6d I;
  I.topLeftCorner<3, 3>() = J_c + m * cx * cx.transpose();
  I.topRightCorner<3, 3>() = m * cx;
  I.bottomLeftCorner<3, 3>() = m * cx.transpose();
  I.bottomRightCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  return I;
}

// Plucker transform of motion vectors from the parent frame P into the link frame L:
// [E 0; -E r~ E], E = dcm_LP, r = link origin from the parent origin in P.
Matrix6d plucker(const Eigen::Matrix3d& E, const Eigen::Vector3d& r) {
  Matrix6d X;
  X.topLeftCorner<3, 3>() = E;
  X.topRightCorner<3, 3>().setZero();
  X.bottomLeftCorner<3, 3>() = -E * skew(r);
  X.bottomRightCorner<3, 3>() = E;
  return X;
}

// v x m for spatial motion vectors ([angular; linear]).
Vector6d cross_motion(const Vector6d& v, const Vector6d& m) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(m.head<3>());
  out.tail<3>() = v.head<3>().cross(m.tail<3>()) + v.tail<3>().cross(m.head<3>());
  return out;
}

// v x* f for a spatial force f.
Vector6d cross_force(const Vector6d& v, const Vector6d& f) {
  Vector6d out;
  out.head<3>() = v.head<3>().cross(f.head<3>()) + v.tail<3>().cross(f.tail<3>());
  out.tail<3>() = v.head<3>().cross(f.tail<3>());
  return out;
}

// Joint geometry of every link at the given angles: ws.dcm_LP, ws.r_P, ws.X.
void kinematics(const MultibodyModel& m, const std::array<double, kMaxJoints>& angle,
                MultibodyWorkspace& ws) {
  for (std::size_t i = 1; i < m.links.size(); ++i) {
    const Link& L = m.links[i];
    const auto j = static_cast<std::size_t>(L.joint);
    const double q = m.locked[j] ? m.locked_angle_rad[j] : angle[j];
    // dcm_PL = dcm_PM R(axis, q): the joint turns the frame by +q about its axis.
    const Eigen::Matrix3d dcm_PL = L.dcm_PM * Eigen::AngleAxisd(q, L.axis).toRotationMatrix();
    ws.dcm_LP[i] = dcm_PL.transpose();
    ws.r_P[i] = L.r_P_m;
    ws.X[i] = plucker(ws.dcm_LP[i], ws.r_P[i]);
  }
}

// Composite inertias: ws.Ic[i] = inertia of the subtree rooted at link i, about its origin.
void composite_inertias(const MultibodyModel& m, MultibodyWorkspace& ws) {
  for (std::size_t i = 0; i < m.links.size(); ++i) ws.Ic[i] = m.links[i].inertia;
  for (std::size_t i = m.links.size() - 1; i > 0; --i) {
    const auto p = static_cast<std::size_t>(m.links[i].parent);
    ws.Ic[p].noalias() += ws.X[i].transpose() * ws.Ic[i] * ws.X[i];
  }
}

// CRBA (Featherstone table 6.2, floating base): ws.M, needs kinematics().
void mass_matrix_into(const MultibodyModel& m, MultibodyWorkspace& ws) {
  composite_inertias(m, ws);
  const auto n = static_cast<Eigen::Index>(m.dof_count);
  ws.M.setZero(n, n);
  // X^T I X accumulates round-off asymmetry (1e-16 relative); M is symmetric by definition.
  ws.M.topLeftCorner<6, 6>() = 0.5 * (ws.Ic[0] + ws.Ic[0].transpose());
  for (std::size_t i = 1; i < m.links.size(); ++i) {
    const Link& L = m.links[i];
    const int di = m.dof_of_joint[static_cast<std::size_t>(L.joint)];
    if (di < 0) continue;                          // locked: no column of its own
    Vector6d F = ws.Ic[i].leftCols<3>() * L.axis;  // Ic S, S = (axis, 0)
    ws.M(di, di) = L.axis.dot(F.head<3>());
    std::size_t k = i;
    while (m.links[k].parent > 0) {
      F = ws.X[k].transpose() * F;
      k = static_cast<std::size_t>(m.links[k].parent);
      const int dk = m.dof_of_joint[static_cast<std::size_t>(m.links[k].joint)];
      if (dk >= 0) {
        ws.M(dk, di) = m.links[k].axis.dot(F.head<3>());
        ws.M(di, dk) = ws.M(dk, di);
      }
    }
    F = ws.X[k].transpose() * F;  // into the central body frame
    ws.M.block<6, 1>(0, di) = F;
    ws.M.block<1, 6>(di, 0) = F.transpose();
  }
}

double joint_rate(const MultibodyModel& m, const MultibodyState& s, std::size_t j) {
  return m.locked[j] ? 0.0 : s.joint_rate_rad_s[j];
}

// Spatial velocities of every link (ws.V), needs kinematics().
void velocities(const MultibodyModel& m, const MultibodyState& s, MultibodyWorkspace& ws) {
  const Eigen::Vector3d v_B = s.q_BN.normalized().conjugate() * s.v_N;
  ws.V[0] << s.omega_BN_B, v_B;
  for (std::size_t i = 1; i < m.links.size(); ++i) {
    const Link& L = m.links[i];
    const double qd = joint_rate(m, s, static_cast<std::size_t>(L.joint));
    ws.V[i].noalias() = ws.X[i] * ws.V[static_cast<std::size_t>(L.parent)];
    ws.V[i].head<3>() += qd * L.axis;
  }
}

Eigen::Vector3d rotor_momentum_B(const MultibodyModel& m, const MultibodyState& s) {
  Eigen::Vector3d h = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m.wheel_count; ++i) h += s.h[i] * m.wheel_axis_B[i];
  return h;
}

// Total spatial momentum at O in B components, (H_O_B, p_B); needs velocities().
Vector6d momentum_B(const MultibodyModel& m, const MultibodyState& s, MultibodyWorkspace& ws) {
  for (std::size_t i = 0; i < m.links.size(); ++i) ws.f[i].noalias() = m.links[i].inertia * ws.V[i];
  for (std::size_t i = m.links.size() - 1; i > 0; --i) {
    ws.f[static_cast<std::size_t>(m.links[i].parent)].noalias() += ws.X[i].transpose() * ws.f[i];
  }
  Vector6d h = ws.f[0];
  h.head<3>() += rotor_momentum_B(m, s);
  return h;
}

// External wrench on the central body at O, B components.
Vector6d external_wrench_B(const MultibodyModel& m, const MultibodyInput& in) {
  Vector6d f = Vector6d::Zero();
  f.head<3>() = in.tau_ext_B;
  for (std::size_t i = 0; i < m.thruster_count; ++i) {
    const double T = in.thrust_N[i];
    const Eigen::Vector3d F = T * m.thruster_force_dir_B[i];
    f.head<3>() += m.thruster_point_B_m[i].cross(F) + T * m.thruster_couple_B_m[i];
    f.tail<3>() += F;
  }
  const std::size_t np =
      in.point_force_count < kMaxPointForces ? in.point_force_count : kMaxPointForces;
  for (std::size_t i = 0; i < np; ++i) {
    const PointForce& p = in.point_forces[i];
    f.head<3>() += p.point_B_m.cross(p.force_B_N);
    f.tail<3>() += p.force_B_N;
  }
  return f;
}

// RNEA with zero generalized acceleration gives the bias C; ws.rhs = tau - C, then solves
// M nu_dot = rhs in place (ws.rhs becomes nu_dot). Needs kinematics() and mass_matrix_into().
void solve_acceleration(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& in,
                        MultibodyWorkspace& ws) {
  velocities(m, s, ws);
  ws.A[0].setZero();
  const Eigen::Vector3d h_rot = rotor_momentum_B(m, s);
  {
    Vector6d I0V0 = m.links[0].inertia * ws.V[0];
    I0V0.head<3>() += h_rot;
    ws.f[0] = cross_force(ws.V[0], I0V0) - external_wrench_B(m, in);
    // The motors' reaction on the body: d/dt of the rotors' momentum, sum tau_i a_i.
    for (std::size_t i = 0; i < m.wheel_count; ++i) {
      ws.f[0].head<3>() += in.wheel_torque_Nm[i] * m.wheel_axis_B[i];
    }
  }
  for (std::size_t i = 1; i < m.links.size(); ++i) {
    const Link& L = m.links[i];
    const auto p = static_cast<std::size_t>(L.parent);
    const double qd = joint_rate(m, s, static_cast<std::size_t>(L.joint));
    Vector6d vJ = Vector6d::Zero();
    vJ.head<3>() = qd * L.axis;
    ws.A[i].noalias() = ws.X[i] * ws.A[p];
    ws.A[i] += cross_motion(ws.V[i], vJ);
    const Vector6d IV = L.inertia * ws.V[i];
    ws.f[i].noalias() = L.inertia * ws.A[i];
    ws.f[i] += cross_force(ws.V[i], IV);
  }
  const auto n = static_cast<Eigen::Index>(m.dof_count);
  ws.rhs.setZero(n);
  for (std::size_t i = m.links.size() - 1; i > 0; --i) {
    const Link& L = m.links[i];
    const auto j = static_cast<std::size_t>(L.joint);
    const int d = m.dof_of_joint[j];
    if (d >= 0) ws.rhs(d) = in.joint_torque_Nm[j] - L.axis.dot(ws.f[i].head<3>());
    ws.f[static_cast<std::size_t>(L.parent)].noalias() += ws.X[i].transpose() * ws.f[i];
  }
  ws.rhs.head<6>() = -ws.f[0];
  ws.llt.compute(ws.M);
  ws.llt.solveInPlace(ws.rhs);
}

struct StateDot {
  Eigen::Vector4d q = Eigen::Vector4d::Zero();  // (w, x, y, z)
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  std::array<double, kMaxJoints> angle{};
  std::array<double, kMaxJoints> rate{};
  std::array<double, kMaxWheels> h{};
};

void derivative(const MultibodyModel& m, const MultibodyState& s, const MultibodyInput& in,
                MultibodyWorkspace& ws, StateDot& d) {
  kinematics(m, s.joint_angle_rad, ws);
  mass_matrix_into(m, ws);
  solve_acceleration(m, s, in, ws);
  const Eigen::Vector3d& w = s.omega_BN_B;
  // The stage quaternions of RK4 are not exactly unit: rotate with the normalised one (the
  // extended vector field is smooth and equals the true one on the unit sphere).
  const Eigen::Quaterniond qn = s.q_BN.normalized();
  const Eigen::Vector3d v_B = qn.conjugate() * s.v_N;
  d.w = ws.rhs.head<3>();
  // d(v_N)/dt = R (d(v_B)/dt + omega x v_B).
  d.v = qn * (Eigen::Vector3d(ws.rhs.segment<3>(3)) + w.cross(v_B));
  d.r = s.v_N;
  // q_dot = 1/2 q (x) (0, w), Hamilton product, scalar first.
  const double qw = s.q_BN.w(), qx = s.q_BN.x(), qy = s.q_BN.y(), qz = s.q_BN.z();
  d.q << 0.5 * (-qx * w.x() - qy * w.y() - qz * w.z()),
      0.5 * (qw * w.x() + qy * w.z() - qz * w.y()), 0.5 * (qw * w.y() + qz * w.x() - qx * w.z()),
      0.5 * (qw * w.z() + qx * w.y() - qy * w.x());
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    const int dof = m.dof_of_joint[j];
    d.angle[j] = dof >= 0 ? s.joint_rate_rad_s[j] : 0.0;
    d.rate[j] = dof >= 0 ? ws.rhs(dof) : 0.0;
  }
  for (std::size_t i = 0; i < m.wheel_count; ++i) d.h[i] = in.wheel_torque_Nm[i];
}

// out = s0 + k d (quaternion not normalised: an RK stage).
void advance(const MultibodyModel& m, const MultibodyState& s0, const StateDot& d, double k,
             MultibodyState& out) {
  const Eigen::Vector4d q(s0.q_BN.w(), s0.q_BN.x(), s0.q_BN.y(), s0.q_BN.z());
  const Eigen::Vector4d q1 = q + k * d.q;
  out.q_BN = Eigen::Quaterniond(q1[0], q1[1], q1[2], q1[3]);
  out.r_N = s0.r_N + k * d.r;
  out.v_N = s0.v_N + k * d.v;
  out.omega_BN_B = s0.omega_BN_B + k * d.w;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    out.joint_angle_rad[j] = s0.joint_angle_rad[j] + k * d.angle[j];
    out.joint_rate_rad_s[j] = s0.joint_rate_rad_s[j] + k * d.rate[j];
  }
  for (std::size_t i = 0; i < m.wheel_count; ++i) out.h[i] = s0.h[i] + k * d.h[i];
}

}  // namespace

MultibodyModel make_multibody(const config::SpacecraftModel& sc) {
  MultibodyModel m;
  if (sc.wheels.size() > kMaxWheels) throw std::invalid_argument("too many wheels");
  if (sc.thrusters.size() > kMaxThrusters) throw std::invalid_argument("too many thrusters");
  if (sc.joint_count() > kMaxJoints) throw std::invalid_argument("too many joints");

  // Central body: rotor axial inertias removed, they are carried by the states h (gyrostat).
  Eigen::Matrix3d J_hat = sc.inertia_B_kg_m2;
  m.wheel_count = sc.wheels.size();
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    m.wheel_axis_B[i] = sc.wheels[i].axis_B.normalized();
    m.rotor_inertia_kg_m2[i] = sc.wheels[i].inertia_kg_m2;
    J_hat -= m.rotor_inertia_kg_m2[i] * m.wheel_axis_B[i] * m.wheel_axis_B[i].transpose();
  }
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(J_hat).eigenvalues().minCoeff() > 0.0)) {
    throw std::invalid_argument("body inertia without rotors is not positive definite");
  }
  Link body;
  body.mass_kg = sc.mass_kg;
  body.com_m = sc.com_B_m;
  body.inertia = spatial_inertia(sc.mass_kg, sc.com_B_m, J_hat);
  m.links.push_back(body);
  m.total_mass_kg = sc.mass_kg;

  m.thruster_count = sc.thrusters.size();
  for (std::size_t i = 0; i < m.thruster_count; ++i) {
    const auto& t = sc.thrusters[i];
    if (t.kind == config::ThrusterSpec::Kind::kForce) {
      m.thruster_point_B_m[i] = t.position_B_m;
      m.thruster_force_dir_B[i] = t.direction_B.normalized();
      m.thruster_couple_B_m[i].setZero();
    } else {
      m.thruster_point_B_m[i].setZero();
      m.thruster_force_dir_B[i].setZero();
      m.thruster_couple_B_m[i] = t.arm_m * t.torque_direction_B.normalized();
    }
  }

  // Appendages, parents before children (file order otherwise kept).
  const std::size_t na = sc.appendages.size();
  m.joint_count = sc.joint_count();
  m.last_link_of_appendage.assign(na, -1);
  m.appendage_names.resize(na);
  m.joint_names.resize(m.joint_count);
  std::size_t placed = 0;
  while (placed < na) {
    const std::size_t before = placed;
    for (std::size_t a = 0; a < na; ++a) {
      const auto& ap = sc.appendages[a];
      if (m.last_link_of_appendage[a] >= 0) continue;
      int parent_link = 0;
      if (ap.parent_index >= 0) {
        parent_link = m.last_link_of_appendage[static_cast<std::size_t>(ap.parent_index)];
        if (parent_link < 0) continue;  // parent not placed yet
      }
      if (ap.joints.empty())
        throw std::invalid_argument("appendage '" + ap.name + "' has no joint");
      for (std::size_t k = 0; k < ap.joints.size(); ++k) {
        Link L;
        L.parent = parent_link;
        L.r_P_m = k == 0 ? ap.mount_m : Eigen::Vector3d::Zero();
        L.dcm_PM = k == 0 ? ap.mount_dcm_PM : Eigen::Matrix3d::Identity();
        L.axis = ap.joints[k].axis.normalized();
        L.joint = static_cast<int>(ap.first_joint + k);
        if (k + 1 == ap.joints.size()) {
          L.appendage = static_cast<int>(a);
          L.mass_kg = ap.mass_kg;
          L.com_m = ap.com_m;
          L.inertia = spatial_inertia(ap.mass_kg, ap.com_m, ap.inertia_kg_m2);
        }
        parent_link = static_cast<int>(m.links.size());
        m.links.push_back(L);
        const auto j = static_cast<std::size_t>(L.joint);
        m.link_of_joint[j] = parent_link;
        m.appendage_of_joint[j] = static_cast<int>(a);
        m.joint_names[j] = ap.joints[k].name;
      }
      m.last_link_of_appendage[a] = parent_link;
      m.appendage_names[a] = ap.name;
      m.total_mass_kg += ap.mass_kg;
      ++placed;
    }
    if (placed == before) throw std::invalid_argument("cycle in the appendage tree");
  }
  // Nothing locked yet: every joint is a degree of freedom, in joint order.
  m.dof_count = 6;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    m.dof_of_joint[j] = static_cast<int>(m.dof_count++);
  }
  return m;
}

void lock_joint(MultibodyModel& m, std::size_t joint, double angle_rad) {
  if (joint >= m.joint_count) {
    throw std::invalid_argument("lock_joint: no joint " + std::to_string(joint) + " (model has " +
                                std::to_string(m.joint_count) + ")");
  }
  m.locked[joint] = true;
  m.locked_angle_rad[joint] = angle_rad;
  m.dof_count = 6;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    m.dof_of_joint[j] = m.locked[j] ? -1 : static_cast<int>(m.dof_count++);
  }
}

int joint_index(const MultibodyModel& m, const std::string& name) {
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (m.joint_names[j] == name) return static_cast<int>(j);
  }
  return -1;
}

MultibodyState make_state(const MultibodyModel& m) {
  MultibodyState s;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (m.locked[j]) s.joint_angle_rad[j] = m.locked_angle_rad[j];
  }
  return s;
}

MultibodyWorkspace::MultibodyWorkspace(const MultibodyModel& model)
    : dcm_LP(model.links.size(), Eigen::Matrix3d::Identity()),
      r_P(model.links.size(), Eigen::Vector3d::Zero()),
      X(model.links.size(), Matrix6d::Identity()),
      V(model.links.size(), Vector6d::Zero()),
      A(model.links.size(), Vector6d::Zero()),
      f(model.links.size(), Vector6d::Zero()),
      Ic(model.links.size(), Matrix6d::Zero()),
      M(MatrixDof::Identity(static_cast<Eigen::Index>(model.dof_count),
                            static_cast<Eigen::Index>(model.dof_count))),
      rhs(VectorDof::Zero(static_cast<Eigen::Index>(model.dof_count))),
      llt(static_cast<Eigen::Index>(model.dof_count)) {}

void step(const MultibodyModel& m, MultibodyState& s, const MultibodyInput& in, double dt,
          MultibodyWorkspace& ws) {
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (m.locked[j]) {
      s.joint_angle_rad[j] = m.locked_angle_rad[j];
      s.joint_rate_rad_s[j] = 0.0;
    }
  }
  StateDot k1, k2, k3, k4;
  MultibodyState tmp = s;
  derivative(m, s, in, ws, k1);
  advance(m, s, k1, 0.5 * dt, tmp);
  derivative(m, tmp, in, ws, k2);
  advance(m, s, k2, 0.5 * dt, tmp);
  derivative(m, tmp, in, ws, k3);
  advance(m, s, k3, dt, tmp);
  derivative(m, tmp, in, ws, k4);

  StateDot sum;
  sum.q = k1.q + 2.0 * k2.q + 2.0 * k3.q + k4.q;
  sum.r = k1.r + 2.0 * k2.r + 2.0 * k3.r + k4.r;
  sum.v = k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v;
  sum.w = k1.w + 2.0 * k2.w + 2.0 * k3.w + k4.w;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    sum.angle[j] = k1.angle[j] + 2.0 * k2.angle[j] + 2.0 * k3.angle[j] + k4.angle[j];
    sum.rate[j] = k1.rate[j] + 2.0 * k2.rate[j] + 2.0 * k3.rate[j] + k4.rate[j];
  }
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    sum.h[i] = k1.h[i] + 2.0 * k2.h[i] + 2.0 * k3.h[i] + k4.h[i];
  }
  advance(m, s, sum, dt / 6.0, tmp);
  tmp.q_BN.normalize();
  s = tmp;
}

void generalized_acceleration(const MultibodyModel& m, const MultibodyState& s,
                              const MultibodyInput& in, MultibodyWorkspace& ws, VectorDof& nu_dot) {
  kinematics(m, s.joint_angle_rad, ws);
  mass_matrix_into(m, ws);
  solve_acceleration(m, s, in, ws);
  nu_dot = ws.rhs;
}

VectorDof generalized_velocity(const MultibodyModel& m, const MultibodyState& s) {
  VectorDof nu = VectorDof::Zero(static_cast<Eigen::Index>(m.dof_count));
  nu.head<3>() = s.omega_BN_B;
  nu.segment<3>(3) = s.q_BN.normalized().conjugate() * s.v_N;
  for (std::size_t j = 0; j < m.joint_count; ++j) {
    if (m.dof_of_joint[j] >= 0) nu(m.dof_of_joint[j]) = s.joint_rate_rad_s[j];
  }
  return nu;
}

Eigen::Vector3d linear_momentum_N(const MultibodyModel& m, const MultibodyState& s,
                                  MultibodyWorkspace& ws) {
  kinematics(m, s.joint_angle_rad, ws);
  velocities(m, s, ws);
  const Vector6d h = momentum_B(m, s, ws);
  return s.q_BN.normalized() * Eigen::Vector3d(h.tail<3>());
}

CompositeBody composite_body(const MultibodyModel& m, const MultibodyState& s,
                             MultibodyWorkspace& ws) {
  kinematics(m, s.joint_angle_rad, ws);
  composite_inertias(m, ws);
  CompositeBody c;
  const Matrix6d& I = ws.Ic[0];
  c.mass_kg = I(3, 3);
  const Eigen::Matrix3d mcx = I.topRightCorner<3, 3>();  // m c~
  c.com_B_m = Eigen::Vector3d(mcx(2, 1), mcx(0, 2), mcx(1, 0)) / c.mass_kg;
  const Eigen::Matrix3d cx = skew(c.com_B_m);
  c.inertia_com_B_kg_m2 = I.topLeftCorner<3, 3>() - c.mass_kg * cx * cx.transpose();
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    c.inertia_com_B_kg_m2 +=
        m.rotor_inertia_kg_m2[i] * m.wheel_axis_B[i] * m.wheel_axis_B[i].transpose();
  }
  return c;
}

Eigen::Vector3d com_N(const MultibodyModel& m, const MultibodyState& s, MultibodyWorkspace& ws) {
  const CompositeBody c = composite_body(m, s, ws);
  return s.r_N + s.q_BN.normalized() * c.com_B_m;
}

Eigen::Vector3d angular_momentum_com_N(const MultibodyModel& m, const MultibodyState& s,
                                       MultibodyWorkspace& ws) {
  const CompositeBody c = composite_body(m, s, ws);  // also fills the kinematics
  velocities(m, s, ws);
  const Vector6d h = momentum_B(m, s, ws);
  const Eigen::Vector3d H_c_B =
      Eigen::Vector3d(h.head<3>()) - c.com_B_m.cross(Eigen::Vector3d(h.tail<3>()));
  return s.q_BN.normalized() * H_c_B;
}

Eigen::Vector3d angular_momentum_origin_N(const MultibodyModel& m, const MultibodyState& s,
                                          MultibodyWorkspace& ws) {
  kinematics(m, s.joint_angle_rad, ws);
  velocities(m, s, ws);
  const Vector6d h = momentum_B(m, s, ws);
  const Eigen::Quaterniond q = s.q_BN.normalized();
  return q * Eigen::Vector3d(h.head<3>()) + s.r_N.cross(q * Eigen::Vector3d(h.tail<3>()));
}

double kinetic_energy(const MultibodyModel& m, const MultibodyState& s, MultibodyWorkspace& ws) {
  kinematics(m, s.joint_angle_rad, ws);
  velocities(m, s, ws);
  double e = 0.0;
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    e += 0.5 * ws.V[i].dot(m.links[i].inertia * ws.V[i]);
  }
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    e += 0.5 * s.h[i] * s.h[i] / m.rotor_inertia_kg_m2[i];
  }
  return e;
}

AppendagePose appendage_pose(const MultibodyModel& m, const MultibodyState& s,
                             std::size_t appendage) {
  AppendagePose pose;
  if (appendage >= m.last_link_of_appendage.size()) return pose;
  std::array<int, kMaxLinks> chain{};
  std::size_t depth = 0;
  for (int k = m.last_link_of_appendage[appendage]; k > 0 && depth < kMaxLinks;
       k = m.links[static_cast<std::size_t>(k)].parent) {
    chain[depth++] = k;
  }
  // Compose from the central body outwards.
  while (depth > 0) {
    const Link& L = m.links[static_cast<std::size_t>(chain[--depth])];
    const auto j = static_cast<std::size_t>(L.joint);
    const double q = m.locked[j] ? m.locked_angle_rad[j] : s.joint_angle_rad[j];
    pose.r_B_m += pose.dcm_BA * L.r_P_m;
    pose.dcm_BA = pose.dcm_BA * L.dcm_PM * Eigen::AngleAxisd(q, L.axis).toRotationMatrix();
  }
  return pose;
}

Eigen::MatrixXd mass_matrix(const MultibodyModel& m, const MultibodyState& s,
                            MultibodyWorkspace& ws) {
  kinematics(m, s.joint_angle_rad, ws);
  mass_matrix_into(m, ws);
  return ws.M;
}

Eigen::MatrixXd attitude_joint_inertia(const MultibodyModel& m, const MultibodyState& s,
                                       MultibodyWorkspace& ws) {
  const Eigen::MatrixXd M = mass_matrix(m, s, ws);
  const Eigen::Index n = M.rows() - 6;
  // Reorder to r = (omega, joint rates) and v = (v_B).
  Eigen::MatrixXd Mrr(3 + n, 3 + n), Mrv(3 + n, 3);
  std::vector<Eigen::Index> r_idx = {0, 1, 2};
  for (Eigen::Index i = 0; i < n; ++i) r_idx.push_back(6 + i);
  for (Eigen::Index a = 0; a < 3 + n; ++a) {
    for (Eigen::Index b = 0; b < 3 + n; ++b) {
      Mrr(a, b) = M(r_idx[static_cast<std::size_t>(a)], r_idx[static_cast<std::size_t>(b)]);
    }
    for (Eigen::Index b = 0; b < 3; ++b) Mrv(a, b) = M(r_idx[static_cast<std::size_t>(a)], 3 + b);
  }
  const Eigen::Matrix3d Mvv = M.block<3, 3>(3, 3);  // m 1
  return Mrr - Mrv * Mvv.inverse() * Mrv.transpose();
}

double wheel_speed(const MultibodyModel& m, const MultibodyState& s, std::size_t i) {
  return s.h[i] / m.rotor_inertia_kg_m2[i] - m.wheel_axis_B[i].dot(s.omega_BN_B);
}

bool joints_within_limits(const config::SpacecraftModel& sc, const MultibodyState& s) {
  for (const auto& a : sc.appendages) {
    for (std::size_t k = 0; k < a.joints.size(); ++k) {
      const double q = s.joint_angle_rad[a.first_joint + k];
      if (q < a.joints[k].min_rad || q > a.joints[k].max_rad) return false;
    }
  }
  return true;
}

}  // namespace hil::multibody
