#pragma once
/// @file law_factory.hpp
/// Builds the scenario's control law (adcs.law) from the scenario and spacecraft configuration.
/// Set-up only: throws config::ConfigError for parameters the law rejects.

#include <memory>

#include "nodes/adcs/control_law.hpp"
#include "nodes/adcs/gou_li/slew_profile.hpp"
#include "nodes/common/scenario.hpp"

namespace hil::adcs {

[[nodiscard]] std::unique_ptr<ControlLaw> make_law(const config::Scenario& s,
                                                   const config::NodeEntry& adcs_node);

/// The seed 000 command of the scenario (adcs.command), or the paper's section 3 command when
/// the scenario gives none. Throws config::ConfigError for parameters the profile rejects.
[[nodiscard]] gou_li::CommandGenerator make_gou_li_command(const config::Scenario& s,
                                                           const config::AdcsParams& a);

}  // namespace hil::adcs
