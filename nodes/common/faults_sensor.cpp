// The sensor family: sensor faults, injected by the sensors node.
#include <stdexcept>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

const std::vector<FaultKindInfo>& sensor_fault_kinds() {
  static const std::vector<FaultKindInfo> kinds{};
  return kinds;
}

void resolve_sensor_fault(FaultSpec& spec, const FaultEntry&) {
  throw std::logic_error("no sensor fault kind '" + spec.kind + "'");
}

}  // namespace hil::config::faults_detail
