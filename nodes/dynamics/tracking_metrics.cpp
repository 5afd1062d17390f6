#include "nodes/dynamics/tracking_metrics.hpp"

#include <cmath>
#include <numbers>

namespace hil::dynamics {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
const char* kDofNames[7] = {"phi", "theta", "psi", "alpha_x", "beta_x", "alpha_z", "beta_z"};
}  // namespace

TrackingMetrics::TrackingMetrics(adcs::gou_li::CommandGenerator command,
                                 std::array<int, 4> joint_of_dof, const std::filesystem::path& out)
    : command_(std::move(command)), joint_of_dof_(joint_of_dof) {
  if (out.empty()) return;
  csv_ = std::fopen((out / "tracking.csv").c_str(), "w");
  if (!csv_) return;
  std::fprintf(csv_, "t_s");
  for (const char* n : kDofNames) std::fprintf(csv_, ",%s_cmd_deg,%s_error_deg", n, n);
  std::fprintf(csv_, "\n");
}

TrackingMetrics::~TrackingMetrics() {
  if (csv_) std::fclose(csv_);
}

void TrackingMetrics::observe(double t_s, const Eigen::Vector3d& body, const double* joints) {
  const adcs::gou_li::GeneralizedSetpoint cmd = command_.at(t_s);
  std::array<double, 7> err{};
  for (int i = 0; i < 3; ++i) err[static_cast<std::size_t>(i)] = (body[i] - cmd.q_rad[i]) * kDeg;
  for (std::size_t d = 0; d < 4; ++d) {
    err[3 + d] = (joints[joint_of_dof_[d]] - cmd.q_rad[static_cast<Eigen::Index>(3 + d)]) * kDeg;
    sum_sq_gimbal_ += err[3 + d] * err[3 + d];
  }
  for (std::size_t i = 0; i < 7; ++i) max_err_deg_[i] = std::max(max_err_deg_[i], std::abs(err[i]));
  ++samples_;
  if (csv_) {
    std::fprintf(csv_, "%.6f", t_s);
    for (std::size_t i = 0; i < 7; ++i) {
      std::fprintf(csv_, ",%.9g,%.6e", cmd.q_rad[static_cast<Eigen::Index>(i)] * kDeg, err[i]);
    }
    std::fprintf(csv_, "\n");
  }
}

void TrackingMetrics::write(node::MetricsFile& m) const {
  double body = 0.0, gimbal = 0.0;
  for (std::size_t i = 0; i < 7; ++i) {
    m.metric(std::string("max_error_deg_") + kDofNames[i], max_err_deg_[i]);
    (i < 3 ? body : gimbal) = std::max(i < 3 ? body : gimbal, max_err_deg_[i]);
  }
  m.metric("max_attitude_error_deg", body);
  m.metric("max_tracking_error_deg", gimbal);
  m.metric("rms_tracking_error_deg",
           samples_ ? std::sqrt(sum_sq_gimbal_ / (4.0 * static_cast<double>(samples_))) : 0.0);
}

}  // namespace hil::dynamics
