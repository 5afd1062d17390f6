#include "nodes/adcs/law_factory.hpp"

#include <vector>

#include "nodes/adcs/damping_law.hpp"
#include "nodes/common/yaml_reader.hpp"

namespace hil::adcs {

namespace {

/// Eq. (16) of seed 001 on every wheel of the spacecraft.
class TwoWheelDampingLaw final : public ControlLaw {
 public:
  explicit TwoWheelDampingLaw(std::vector<DampingWheel> wheels) : wheels_(std::move(wheels)) {}
  [[nodiscard]] LawNeeds needs() const noexcept override { return {}; }
  void step(const AdcsInput& in, AdcsOutput& out) noexcept override {
    if (!in.omega_valid) return;  // no rate: zero command rather than act on garbage
    two_wheel_damping(in.omega_BN_B, wheels_,
                      std::span<double>(out.wheel_torque_Nm.data(), wheels_.size()));
  }
  [[nodiscard]] std::string_view mode() const noexcept override { return "damping"; }

 private:
  std::vector<DampingWheel> wheels_;
};

}  // namespace

std::unique_ptr<ControlLaw> make_law(const config::Scenario& s, const config::NodeEntry& n) {
  const auto& sc = s.spacecraft;
  if (n.adcs.law == "two_wheel_damping") {
    std::vector<DampingWheel> wheels;
    for (std::size_t i = 0; i < sc.wheels.size(); ++i) {
      wheels.push_back({sc.wheels[i].axis_B, n.adcs.damping_gain[i], sc.wheels[i].max_torque_Nm});
    }
    return std::make_unique<TwoWheelDampingLaw>(std::move(wheels));
  }
  throw config::ConfigError(s.file.string() + ": unknown control law '" + n.adcs.law + "'");
}

}  // namespace hil::adcs
