#pragma once
/// @file tracking_metrics.hpp
/// Tracking errors of the seed 000 satellite against the command the flight software was
/// given (the same Fig. 2 command generator, built from the same scenario): per degree of
/// freedom (body phi, theta, psi; alpha_x, beta_x, alpha_z, beta_z) the largest error and the
/// RMS over the gimbal axes, plus a CSV time series for the Fig. 3 error curves.

#include <array>
#include <cstdio>
#include <filesystem>
#include <string>

#include "nodes/adcs/gou_li/slew_profile.hpp"
#include "nodes/common/node_runtime.hpp"

namespace hil::dynamics {

class TrackingMetrics {
 public:
  /// joint_of_dof: spacecraft joint index of alpha_x, beta_x, alpha_z, beta_z.
  TrackingMetrics(adcs::gou_li::CommandGenerator command, std::array<int, 4> joint_of_dof,
                  const std::filesystem::path& out);
  ~TrackingMetrics();
  TrackingMetrics(const TrackingMetrics&) = delete;
  TrackingMetrics& operator=(const TrackingMetrics&) = delete;

  /// Body attitude angles [rad] (rotation vector of q_BN) and the joint angles at time t_s.
  void observe(double t_s, const Eigen::Vector3d& body_angles_rad, const double* joint_angle_rad);
  void write(node::MetricsFile& m) const;

 private:
  adcs::gou_li::CommandGenerator command_;
  std::array<int, 4> joint_of_dof_;
  std::array<double, 7> max_err_deg_{};
  double sum_sq_gimbal_ = 0.0;
  uint64_t samples_ = 0;
  std::FILE* csv_ = nullptr;
};

}  // namespace hil::dynamics
