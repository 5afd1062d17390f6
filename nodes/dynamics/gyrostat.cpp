#include "nodes/dynamics/gyrostat.hpp"

#include <Eigen/Eigenvalues>
#include <stdexcept>

namespace hil::dynamics {

GyrostatModel make_model(const config::SpacecraftModel& sc) {
  GyrostatModel m;
  m.J_hat = sc.inertia_B_kg_m2;
  m.wheel_count = sc.wheels.size();
  if (m.wheel_count > kMaxWheels) throw std::invalid_argument("too many wheels");
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    m.axis_B[i] = sc.wheels[i].axis_B.normalized();
    m.rotor_inertia[i] = sc.wheels[i].inertia_kg_m2;
    m.J_hat -= m.rotor_inertia[i] * m.axis_B[i] * m.axis_B[i].transpose();
  }
  if (!(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m.J_hat).eigenvalues().minCoeff() > 0.0)) {
    throw std::invalid_argument("body inertia without rotors is not positive definite");
  }
  m.J_hat_inv = m.J_hat.inverse();
  return m;
}

namespace {

struct Derivative {
  Eigen::Vector4d q_dot;  // (w, x, y, z)
  Eigen::Vector3d omega_dot;
  std::array<double, kMaxWheels> h_dot{};
};

Eigen::Vector3d momentum_B_of(const GyrostatModel& m, const Eigen::Vector3d& omega,
                              const std::array<double, kMaxWheels>& h) {
  Eigen::Vector3d H = m.J_hat * omega;
  for (std::size_t i = 0; i < m.wheel_count; ++i) H += h[i] * m.axis_B[i];
  return H;
}

Derivative derivative(const GyrostatModel& m, const Eigen::Vector4d& q, const Eigen::Vector3d& w,
                      const std::array<double, kMaxWheels>& h, const GyrostatInput& in) {
  Derivative d;
  const Eigen::Vector3d H = momentum_B_of(m, w, h);
  Eigen::Vector3d rhs = -w.cross(H) + in.tau_ext_B;
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    rhs -= in.wheel_torque_Nm[i] * m.axis_B[i];
    d.h_dot[i] = in.wheel_torque_Nm[i];
  }
  d.omega_dot = m.J_hat_inv * rhs;
  // q_dot = 1/2 q (x) (0, w), Hamilton product, scalar first.
  const double qw = q[0], qx = q[1], qy = q[2], qz = q[3];
  d.q_dot << 0.5 * (-qx * w.x() - qy * w.y() - qz * w.z()),
      0.5 * (qw * w.x() + qy * w.z() - qz * w.y()),
      0.5 * (qw * w.y() + qz * w.x() - qx * w.z()),
      0.5 * (qw * w.z() + qx * w.y() - qy * w.x());
  return d;
}

}  // namespace

void step(const GyrostatModel& m, GyrostatState& s, const GyrostatInput& in, double dt) {
  const Eigen::Vector4d q0(s.q_BN.w(), s.q_BN.x(), s.q_BN.y(), s.q_BN.z());
  const Eigen::Vector3d w0 = s.omega_BN_B;
  const auto h0 = s.h;
  const std::size_t n = m.wheel_count;

  auto add = [n](const std::array<double, kMaxWheels>& a, const std::array<double, kMaxWheels>& b,
                 double k) {
    std::array<double, kMaxWheels> r{};
    for (std::size_t i = 0; i < n; ++i) r[i] = a[i] + k * b[i];
    return r;
  };

  const Derivative k1 = derivative(m, q0, w0, h0, in);
  const Derivative k2 = derivative(m, q0 + 0.5 * dt * k1.q_dot, w0 + 0.5 * dt * k1.omega_dot,
                                   add(h0, k1.h_dot, 0.5 * dt), in);
  const Derivative k3 = derivative(m, q0 + 0.5 * dt * k2.q_dot, w0 + 0.5 * dt * k2.omega_dot,
                                   add(h0, k2.h_dot, 0.5 * dt), in);
  const Derivative k4 =
      derivative(m, q0 + dt * k3.q_dot, w0 + dt * k3.omega_dot, add(h0, k3.h_dot, dt), in);

  const double c = dt / 6.0;
  Eigen::Vector4d q = q0 + c * (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot);
  q.normalize();
  s.q_BN = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  s.omega_BN_B = w0 + c * (k1.omega_dot + 2.0 * k2.omega_dot + 2.0 * k3.omega_dot + k4.omega_dot);
  for (std::size_t i = 0; i < n; ++i) {
    s.h[i] = h0[i] + c * (k1.h_dot[i] + 2.0 * k2.h_dot[i] + 2.0 * k3.h_dot[i] + k4.h_dot[i]);
  }
}

Eigen::Vector3d momentum_B(const GyrostatModel& m, const GyrostatState& s) {
  return momentum_B_of(m, s.omega_BN_B, s.h);
}

Eigen::Vector3d momentum_N(const GyrostatModel& m, const GyrostatState& s) {
  return s.q_BN * momentum_B(m, s);
}

Eigen::Vector3d body_momentum_B(const GyrostatModel& m, const GyrostatState& s) {
  Eigen::Vector3d H = m.J_hat * s.omega_BN_B;
  for (std::size_t i = 0; i < m.wheel_count; ++i) {
    H += m.rotor_inertia[i] * m.axis_B[i] * m.axis_B[i].dot(s.omega_BN_B);
  }
  return H;
}

double kinetic_energy(const GyrostatModel& m, const GyrostatState& s) {
  double e = 0.5 * s.omega_BN_B.dot(m.J_hat * s.omega_BN_B);
  for (std::size_t i = 0; i < m.wheel_count; ++i) e += 0.5 * s.h[i] * s.h[i] / m.rotor_inertia[i];
  return e;
}

double wheel_speed(const GyrostatModel& m, const GyrostatState& s, std::size_t i) {
  return s.h[i] / m.rotor_inertia[i] - m.axis_B[i].dot(s.omega_BN_B);
}

double wheel_momentum_for_speed(const GyrostatModel& m, const Eigen::Vector3d& omega,
                                std::size_t i, double speed) {
  return m.rotor_inertia[i] * (speed + m.axis_B[i].dot(omega));
}

}  // namespace hil::dynamics
