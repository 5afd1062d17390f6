// The process family: process faults, injected by the launcher (`hil run`).
#include <stdexcept>

#include "nodes/common/faults_family.hpp"

namespace hil::config::faults_detail {

const std::vector<FaultKindInfo>& process_fault_kinds() {
  static const std::vector<FaultKindInfo> kinds{};
  return kinds;
}

void resolve_process_fault(FaultSpec& spec, const FaultEntry&) {
  throw std::logic_error("no process fault kind '" + spec.kind + "'");
}

}  // namespace hil::config::faults_detail
