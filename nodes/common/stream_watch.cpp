#include "nodes/common/stream_watch.hpp"

#include <algorithm>

namespace hil::node {

std::chrono::nanoseconds watched_deadline(const config::Scenario& sc) {
  if (sc.time.mode == config::TimeMode::lockstep) return std::chrono::nanoseconds::max();
  const double wall_period_ns = static_cast<double>(sc.time.control_period_ns) / sc.time.time_scale;
  return std::chrono::nanoseconds(std::max<int64_t>(500'000'000, static_cast<int64_t>(5.0 * wall_period_ns)));
}

dds::QosProfile watched_qos(dds::QosProfile base, const config::Scenario& sc, bool with_deadline) {
  base.liveliness_lease = kWatchedLease;
  if (with_deadline) base.deadline = watched_deadline(sc);
  return base;
}

const char* StreamWatch::kind(Change c) noexcept {
  switch (c) {
    case Change::deadline_missed: return "dds_deadline_missed";
    case Change::stream_back: return "dds_stream_back";
    case Change::liveliness_lost: return "dds_liveliness_lost";
    case Change::liveliness_back: return "dds_liveliness_back";
  }
  return "?";
}

}  // namespace hil::node
