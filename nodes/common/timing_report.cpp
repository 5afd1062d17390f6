#include "nodes/common/timing_report.hpp"

namespace hil::node {

namespace {

const char* kind_name(msg::TimingKind k) {
  switch (k) {
    case msg::TimingKind::loop_wake: return "loop_wake";
    case msg::TimingKind::loop_exec: return "loop_exec";
    case msg::TimingKind::dds_hop: return "dds_hop";
    case msg::TimingKind::can_hop: return "can_hop";
    case msg::TimingKind::end_to_end: return "end_to_end";
    case msg::TimingKind::loop_period: return "loop_period";
  }
  return "?";
}

}  // namespace

TimingReport::TimingReport(dds::Participant& participant, std::string node, int64_t period_ns)
    : writer_(participant), node_(std::move(node)), period_ns_(period_ns) {
  paths_.reserve(16);
}

void TimingReport::add(const std::string& path, msg::TimingKind kind, const LatencyHistogram& h) {
  paths_.push_back({path, kind, &h, nullptr});
}

void TimingReport::add_loop(const std::string& name, const LoopTimer& loop) {
  paths_.push_back({name + "_wake", msg::TimingKind::loop_wake, &loop.wake(), &loop});
  paths_.push_back({name + "_exec", msg::TimingKind::loop_exec, &loop.exec(), &loop});
}

void TimingReport::fill(const Path& p, int64_t sim_t_ns, msg::TimingStats& s) const noexcept {
  msg::set_text(s.node, node_);
  msg::set_text(s.path, p.name);
  s.t_ns = sim_t_ns;
  s.kind = p.kind;
  s.count = p.h->count();
  s.p50_us = static_cast<double>(p.h->percentile(0.50)) * 1e-3;
  s.p99_us = static_cast<double>(p.h->percentile(0.99)) * 1e-3;
  s.p999_us = static_cast<double>(p.h->percentile(0.999)) * 1e-3;
  s.max_us = static_cast<double>(p.h->max()) * 1e-3;
  s.deadline_misses = p.loop ? p.loop->deadline_misses() : 0;
  s.overruns = p.loop ? p.loop->overruns() : 0;
}

void TimingReport::poll(int64_t sim_t_ns) noexcept {
  const int64_t now = monotonic_ns();
  if (now < next_ns_) return;
  next_ns_ = now + period_ns_;
  publish(sim_t_ns);
}

void TimingReport::publish(int64_t sim_t_ns) noexcept {
  for (const auto& p : paths_) {
    msg::TimingStats s{};
    fill(p, sim_t_ns, s);
    if (writer_.write(s)) ++published_;
  }
}

void TimingReport::write(MetricsFile& m) const {
  for (const auto& p : paths_) {
    msg::TimingStats s{};
    fill(p, 0, s);
    nlohmann::json j{{"kind", kind_name(p.kind)}, {"p50_us", s.p50_us}, {"p99_us", s.p99_us},
                     {"p999_us", s.p999_us}, {"max_us", s.max_us}, {"count", s.count}};
    if (p.loop) {
      j["deadline_misses"] = s.deadline_misses;
      j["overruns"] = s.overruns;
    }
    m.timing(p.name, std::move(j));
    m.histogram(p.name, p.h->buckets_json(), p.h->count());
  }
}

}  // namespace hil::node
