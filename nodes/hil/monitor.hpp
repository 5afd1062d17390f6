#pragma once
/// @file monitor.hpp
/// `hil monitor`: look at a running bench from outside, over DDS only (this host or another on
/// the domain), as `ros2 topic list/hz/echo` would:
///  - topics: the participants and topics discovered through DDS's built-in topics, with each
///    topic's writers, readers and measured rate;
///  - hz TOPIC: the rate of one topic, window by window;
///  - echo TOPIC: its samples as JSON lines;
///  - health: the nodes' and CAN devices' health, and the fault events, as a live table.
/// With nothing running each says so (and hz/echo/health exit 1 after their duration).

#include <iosfwd>
#include <string>

namespace hil::launcher {

struct MonitorOptions {
  unsigned domain = 0;
  std::string topic;        ///< hz, echo
  double wait_s = 2.0;      ///< topics, health --once: how long to listen before printing
  double duration_s = 0.0;  ///< hz, echo, health: stop after this long (0: until Ctrl-C)
  double window_s = 1.0;    ///< hz: one line per window
  unsigned count = 0;       ///< echo: stop after this many samples (0: no limit)
  bool once = false;        ///< health: one table after wait_s, then exit
};

/// Exit codes: 0, 1 (nothing seen: no bench on the domain, no sample of the topic), 2 (bad
/// input: an unknown topic), 130 (interrupted, after printing what was seen).
/// The monitor's commands stop on SIGINT/SIGTERM (exit 130): catch_interrupts() installs the
/// handlers and clears the flag, interrupted() reads it.
void catch_interrupts();
[[nodiscard]] bool interrupted() noexcept;

int monitor_topics(const MonitorOptions& o, std::ostream& out, std::ostream& err);
int monitor_hz(const MonitorOptions& o, std::ostream& out, std::ostream& err);
int monitor_echo(const MonitorOptions& o, std::ostream& out, std::ostream& err);
int monitor_health(const MonitorOptions& o, std::ostream& out, std::ostream& err);

/// The testbed's topic names, in the order of bus/dds/topics.hpp.
std::string monitor_topic_names();

}  // namespace hil::launcher
