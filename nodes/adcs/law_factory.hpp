#pragma once
/// @file law_factory.hpp
/// Builds the scenario's control law (adcs.law) from the scenario and spacecraft configuration.
/// Set-up only: throws config::ConfigError for parameters the law rejects.

#include <memory>

#include "nodes/adcs/control_law.hpp"
#include "nodes/common/scenario.hpp"

namespace hil::adcs {

[[nodiscard]] std::unique_ptr<ControlLaw> make_law(const config::Scenario& s,
                                                   const config::NodeEntry& adcs_node);

}  // namespace hil::adcs
