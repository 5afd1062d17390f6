// The can family: CAN faults (bus and frame level), injected by the CAN gateway.
#include <stdexcept>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

const std::vector<FaultKindInfo>& can_fault_kinds() {
  static const std::vector<FaultKindInfo> kinds{};
  return kinds;
}

void resolve_can_fault(FaultSpec& spec, const FaultEntry&) {
  throw std::logic_error("no can fault kind '" + spec.kind + "'");
}

}  // namespace hil::config::faults_detail
