// hil: the testbed's command line. `hil run` launches and supervises a scenario; later
// subcommands (compare, monitor, bench, can, fault) join here.
#include <CLI/CLI.hpp>
#include <spdlog/cfg/env.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>

#include "bus/dds/security.hpp"

#include "nodes/hil/bench.hpp"
#include "nodes/hil/dashboard.hpp"
#include "nodes/hil/fault_report.hpp"
#include "nodes/hil/fault_tool.hpp"
#include "nodes/hil/monitor.hpp"
#include "nodes/hil/record_tool.hpp"
#include "nodes/hil/replay.hpp"
#include "nodes/hil/report.hpp"
#include "nodes/common/faults.hpp"
#include "nodes/hil/can_tool.hpp"
#include "nodes/hil/compare.hpp"
#include "nodes/hil/run_scenario.hpp"

int main(int argc, char** argv) {
  CLI::App app{"hil — distributed hardware-in-the-loop testbed for spacecraft attitude control",
               "hil"};
  app.require_subcommand(1);
  std::string log_level;
  app.add_option("--log-level", log_level,
                 "trace|debug|info|warn|error|critical|off (default: SPDLOG_LEVEL or info)");

  hil::launcher::RunOptions run;
  auto* cmd_run = app.add_subcommand(
      "run", "Run a scenario: start every node as a process on one DDS domain, supervise them, "
             "evaluate the pass criteria and write OUT/summary.json. Exit 0 when it passed, 1 when "
             "it failed, 2 for bad input (nothing started), 130 when interrupted.");
  cmd_run->add_option("scenario", run.scenario, "Scenario file (config/scenarios/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd_run->add_option("--out", run.out, "Run directory (default: out/<scenario>-<UTC time>)");
  cmd_run->add_option("--can", run.can,
                      "CAN bus: auto (SocketCAN vcan0 if the kernel has it, else a userspace bus "
                      "private to this run) | socketcan:IFACE | sim:NAME")
      ->capture_default_str();
  cmd_run->add_option("--can-b", run.can_b,
                      "Bus B, for scenarios with can.redundant: auto (vcan1 beside vcan0, else a "
                      "second userspace bus) | socketcan:IFACE | sim:NAME")
      ->capture_default_str();
  cmd_run->add_option("--domain", run.domain, "DDS domain id (0-232)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd_run->add_option("--timeout", run.timeout_s,
                      "Wall-clock limit in seconds (default: 120 + 2 x the scenario's wall duration)");
  cmd_run->add_flag("!--no-progress", run.progress, "Do not print progress lines");
  cmd_run->add_flag("!--no-plots", run.plots, "Do not write PNG plots into OUT/plots (needs gnuplot)");
  cmd_run->add_flag("!--no-record", run.record,
                    "Do not record (OUT/recording.mcap: every DDS topic and CAN frame; CSV per channel in "
                    "OUT/csv; criterion no_lost_samples)");
  cmd_run->add_option("--dashboard", run.dashboard,
                      "Serve the live dashboard at ADDR:PORT while the run goes (as `hil monitor web --listen`; "
                      "e.g. 127.0.0.1:8080)");
  cmd_run->add_option("--secure", run.secure,
                      "Secure mode: join with DDS Security, every node with its own certificate and permissions "
                      "from DIR (made by scripts/dds-security; docs/dds-security.md)")
      ->type_name("DIR")
      ->check(CLI::ExistingDirectory);
  cmd_run->add_option("--hosts", run.hosts,
                      "Multi-host: which host runs which node, and DDS discovery (a file with hosts: and dds:; "
                      "default: the scenario's own hosts:, if any)")
      ->type_name("FILE")
      ->check(CLI::ExistingFile);
  cmd_run->add_option("--host", run.host,
                      "Multi-host: start only this host's nodes, with its DDS configuration; the others run on "
                      "their hosts (each with its own `hil run --host`) and meet over DDS");
  cmd_run->add_option("--baseline", run.baseline,
                      "Another run (summary.json or its out dir): record in this summary the ratio "
                      "baseline / this run of every error and jet-impulse metric both have");

  std::vector<std::filesystem::path> compare_files;
  std::filesystem::path compare_plot;
  auto* cmd_compare = app.add_subcommand(
      "compare", "Print run summaries side by side (criteria, metrics) and the fuel ratio of each "
                 "run to the first. Exit 0, or 2 for a missing or malformed summary.");
  cmd_compare->add_option("summaries", compare_files, "summary.json files or run directories")
      ->required()
      ->expected(2, 16);
  cmd_compare->add_option("--plot", compare_plot,
                          "Also write a PNG of the runs' cumulative jet impulse (needs gnuplot)");

  hil::launcher::BenchOptions bench;
  auto* cmd_bench = app.add_subcommand(
      "bench", "Timing benchmark, in one run on this machine. Floor: cyclictest at 1 ms (SCHED_FIFO 80), "
               "ddsperf ping-pong between two processes (also paced at 100 Hz, and in one process for "
               "reference), a raw CAN frame round trip on the CAN backend. Testbed: zhang_hao_damping "
               "in lockstep (1 kHz physics, 100 Hz control) for --lockstep-sim simulated seconds, and "
               "two_wheel_damping in real time (1 kHz physics; 100 Hz and 1 kHz control) for "
               "--duration seconds each. Writes OUT/bench.json (each figure as a ratio against the "
               "floor, with its target and the raw p50/p99/p99.9/max it came from) and, with gnuplot, "
               "histogram PNGs (wake-up vs cyclictest, tick execution, end-to-end latency). Takes about "
               "7 x --duration plus the lockstep run. Exit 0, 1 when a testbed run failed, 2 for bad input.");
  cmd_bench->add_option("--out", bench.out, "Output directory")->required();
  cmd_bench->add_option("--duration", bench.duration_s,
                        "Wall seconds of each floor measurement (ddsperf: at least 3, the CAN round trip: at "
                        "most 5) and of each real-time run")
      ->check(CLI::Range(1.0, 3600.0))
      ->capture_default_str();
  cmd_bench->add_option("--lockstep-sim", bench.lockstep_sim_s, "Simulated seconds of the lockstep run")
      ->check(CLI::Range(1.0, 100000.0))
      ->capture_default_str();
  cmd_bench->add_option("--can", bench.can, "CAN backend: auto | socketcan:IFACE | sim:NAME")->capture_default_str();
  cmd_bench->add_option("--secure", bench.secure,
                        "Also measure DDS Security's cost: the lockstep run and the ddsperf ping-pong again with the "
                        "certificates in DIR (scripts/dds-security, with the nodes of zhang_hao_damping, hil and recorder)")
      ->type_name("DIR")
      ->check(CLI::ExistingDirectory);
  cmd_bench->add_option("--domain", bench.domain, "DDS domain id of ddsperf and the runs (0-232)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();

  auto* cmd_can = app.add_subcommand("can", "CAN bus tools against a running bench");
  cmd_can->require_subcommand(1);
  hil::launcher::CanSdoOptions sdo;
  auto* cmd_sdo = cmd_can->add_subcommand(
      "sdo", "SDO access to one CANopen device: `read NODE INDEX SUB` or `write NODE INDEX SUB "
             "VALUE`. Exit 0 done, 1 the device aborted the transfer or did not answer, 2 bad input.");
  std::string sdo_op;
  cmd_sdo->add_option("operation", sdo_op, "read | write")->required()->check(CLI::IsMember({"read", "write"}));
  cmd_sdo->add_option("node", sdo.node, "CANopen node id, 1..127 (e.g. 0x11)")->required();
  cmd_sdo->add_option("index", sdo.index, "object index (e.g. 0x1018)")->required();
  cmd_sdo->add_option("sub", sdo.sub, "sub-index (e.g. 1)")->required();
  std::string sdo_value;
  auto* value_opt = cmd_sdo->add_option("value", sdo_value, "write: value (integer, 0x hex, float or text)");
  cmd_sdo->add_option("--can", sdo.can,
                      "The bench's CAN bus: sim:NAME (the userspace bus `hil run` prints) | "
                      "socketcan:IFACE | auto (vcan0 when the kernel has it)")
      ->capture_default_str();
  cmd_sdo->add_option("--type", sdo.type, "u8|u16|u32|i8|i16|i32|f32|str (write: the value's size; "
                                          "default from --eds)");
  cmd_sdo->add_option("--eds", sdo.eds, "The device's EDS file: object names and types")->check(CLI::ExistingFile);
  cmd_sdo->add_option("--timeout-ms", sdo.timeout_ms, "Wait this long for each answer")
      ->check(CLI::Range(10, 60000))
      ->capture_default_str();

  auto* cmd_fault = app.add_subcommand("fault", "Faults against a running bench");
  cmd_fault->require_subcommand(1);
  hil::launcher::FaultInjectOptions inject;
  std::string kinds;
  for (const auto& k : hil::config::fault_kinds()) kinds += (kinds.empty() ? "" : ", ") + k;
  auto* cmd_inject = cmd_fault->add_subcommand(
      "inject", "Inject a fault now, over DDS: the kind's owner (the CAN gateway for device and CAN faults, "
                "the sensors node for sensor faults, `hil run` for process faults) checks it as it would a "
                "scenario's fault and injects it at the next tick, or rejects it with the reason and does "
                "nothing. Exit 0 injected, 1 rejected or no answer, 2 bad input.");
  cmd_inject->add_option("target", inject.target,
                         "What to break, as the scenario names it: a wheel, thruster or joint, 'bus', 'gyro' or "
                         "'star_tracker', or a node name")
      ->required();
  cmd_inject->add_option("kind", inject.kind, "Fault kind: " + kinds)->required();
  cmd_inject->add_option("--param", inject.params, "KEY=VALUE parameter of the kind (repeat), e.g. factor=5");
  cmd_inject->add_option("--for", inject.for_s, "Clear it after this many sim seconds (0: it stays)")
      ->check(CLI::Range(0.0, 1e9))
      ->capture_default_str();
  cmd_inject->add_option("--name", inject.name, "Fault name in the events and the summary (default live-PID)");
  cmd_inject->add_option("--domain", inject.domain, "DDS domain of the running bench (0-232)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd_inject->add_option("--scenario", inject.scenario, "Check against this scenario before sending")
      ->check(CLI::ExistingFile);
  cmd_inject->add_option("--timeout", inject.timeout_s, "Wait this long for the bench's answer [s]")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();

  hil::launcher::FaultReportOptions report;
  auto* cmd_report = cmd_fault->add_subcommand(
      "report", "The fault table of a finished run: fault, injected at, detected at, latency, detected by, the "
                "flight software's reaction, outcome. Exit 0 printed, 2 no or bad summary.");
  cmd_report->add_option("run_dir", report.run_dir, "A `hil run` out dir, or its summary.json")->required();
  cmd_report->add_flag("--markdown", report.markdown, "Print a Markdown table");
  cmd_fault->alias("faults");

  std::string report_dir;
  auto* cmd_html = app.add_subcommand(
      "report", "Write RUN_DIR/report.html again from RUN_DIR/summary.json (`hil run` writes it after every run): "
                "the verdict, the criteria, the plots, the faults, the timing, the nodes and the metrics. Exit 0 "
                "written, 2 no or bad summary.");
  cmd_html->add_option("run_dir", report_dir, "A `hil run` out dir, or its summary.json")->required();

  std::string record_file, record_out;
  auto* cmd_record = app.add_subcommand(
      "record", "A run's recording (RUN_DIR/recording.mcap: every DDS topic and CAN frame, MCAP, opens in Foxglove "
                "and PlotJuggler), closed or cut short by a killed recorder");
  cmd_record->require_subcommand(1);
  auto* cmd_record_info = cmd_record->add_subcommand(
      "info", "Channels, message counts and spans; whether the file was closed. Exit 0 readable, 2 not.");
  cmd_record_info->add_option("file", record_file, "The recording, or a `hil run` out dir")->required();
  auto* cmd_record_export = cmd_record->add_subcommand(
      "export", "One CSV per channel (fields flattened: a.b, name[0]). Exit 0 exported, 2 not readable.");
  cmd_record_export->add_option("file", record_file, "The recording, or a `hil run` out dir")->required();
  cmd_record_export->add_option("--out", record_out, "Directory for the CSV files")->required();

  hil::launcher::ReplayOptions replay;
  auto* cmd_replay = app.add_subcommand(
      "replay", "Feed one node, alone on its own DDS domain, every input a lockstep run recorded (all it did not "
                "write itself), paced as recorded, and compare its outputs with the run's. Exit 0 all matched, 1 an "
                "output differed or did not come, 2 bad input.");
  cmd_replay->add_option("run_dir", replay.run_dir, "A `hil run` out dir (recording.mcap, summary.json)")->required();
  cmd_replay->add_option("--node", replay.node, "The node to replay (an adcs or sensors node of the scenario)")
      ->required();
  cmd_replay->add_option("--out", replay.out, "Where its log and replay.json go (default: RUN_DIR/replay-NODE)");
  cmd_replay->add_option("--scenario", replay.scenario, "The scenario file (default: the one the run's summary names)");
  cmd_replay->add_option("--domain", replay.domain, "DDS domain of the replay (0-232); nothing else should use it")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd_replay->add_option("--tolerance", replay.tolerance, "Largest |difference| of a numeric field that matches")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd_replay->add_flag("!--no-progress", replay.progress, "Do not print progress lines");

  hil::launcher::MonitorOptions mon;
  auto* cmd_monitor = app.add_subcommand(
      "monitor", "Look at a running bench over DDS only (this host or another on the domain): its participants "
                 "and topics, a topic's rate or samples, the nodes' and devices' health");
  cmd_monitor->require_subcommand(1);
  auto domain_opt = [&](CLI::App* c) {
    c->add_option("--domain", mon.domain, "DDS domain of the bench (0-232)")
        ->check(CLI::Range(0, 232))
        ->capture_default_str();
  };
  auto* cmd_topics = cmd_monitor->add_subcommand(
      "topics", "Participants (node name, host, pid) and topics (writers, readers, rate measured while listening) "
                "discovered through DDS's built-in topics. Exit 0, 1 when no other participant is on the domain.");
  domain_opt(cmd_topics);
  cmd_topics->add_option("--wait", mon.wait_s, "Listen this long before printing [s]")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  auto* cmd_hz = cmd_monitor->add_subcommand(
      "hz", "The rate of one topic, one line per window, and the total at the end. Exit 0, 1 when no sample came.");
  cmd_hz->add_option("topic", mon.topic, "Topic: " + hil::launcher::monitor_topic_names())->required();
  domain_opt(cmd_hz);
  cmd_hz->add_option("--window", mon.window_s, "Window of each line [s]")->check(CLI::Range(0.1, 600.0))->capture_default_str();
  cmd_hz->add_option("--duration", mon.duration_s, "Stop after this long [s] (0: at Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  auto* cmd_echo = cmd_monitor->add_subcommand(
      "echo", "The samples of one topic as JSON lines ({\"topic\": ..., \"sample\": {...}}), the latest kept "
              "value first. Exit 0, 1 when no sample came.");
  cmd_echo->add_option("topic", mon.topic, "Topic: " + hil::launcher::monitor_topic_names())->required();
  domain_opt(cmd_echo);
  cmd_echo->add_option("--count", mon.count, "Stop after this many samples (0: no limit)")->capture_default_str();
  cmd_echo->add_option("--duration", mon.duration_s, "Stop after this long [s] (0: at Ctrl-C or --count)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  auto* cmd_health = cmd_monitor->add_subcommand(
      "health", "Live table of the nodes (state, sim time, report age, errors, deadline misses) and CAN devices "
                "(NMT state, heartbeat, timeouts, last EMCY), and the last fault events; refreshed every second. "
                "Exit 0, 1 when no health report came.");
  domain_opt(cmd_health);
  cmd_health->add_option("--duration", mon.duration_s, "Stop after this long [s] (0: at Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cmd_health->add_flag("--once", mon.once, "Print one table after --wait seconds and exit");
  cmd_health->add_option("--wait", mon.wait_s, "With --once: listen this long first [s]")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();

  hil::launcher::DashboardOptions web;
  auto* cmd_web = cmd_monitor->add_subcommand(
      "web", "Live web dashboard: serves a page (attitude, rates, wheels, gimbals, thrusters, DDS traffic, timing, "
             "node and device health, fault events) updated while the bench runs, an event stream (/events) and "
             "the latest values as JSON (/api/snapshot). Prints `dashboard: http://ADDR:PORT/` once it serves. "
             "Exit 0 (after --duration), 1 when --duration ended with no sample, 2 bad input, 130 interrupted.");
  cmd_web->add_option("--listen", web.listen, "ADDR:PORT to serve on ([::1]:PORT for IPv6; port 0: any free port; "
                                              "0.0.0.0:PORT: every interface)")
      ->capture_default_str();
  cmd_web->add_option("--domain", web.domain, "DDS domain of the bench (0-232)")
      ->check(CLI::Range(0, 232))
      ->capture_default_str();
  cmd_web->add_option("--rate", web.rate_hz, "Updates pushed to each browser per second, at most")
      ->check(CLI::Range(0.1, 100.0))
      ->capture_default_str();
  cmd_web->add_option("--duration", web.duration_s, "Stop after this long [s] (0: at Ctrl-C)")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();

  // Secure mode for the tools that join a running bench's domain: one identity of DIR.
  std::filesystem::path secure_dir;
  std::string identity = "hil";
  for (CLI::App* c : {cmd_inject, cmd_topics, cmd_hz, cmd_echo, cmd_health, cmd_web}) {
    c->add_option("--secure", secure_dir,
                  "Join a secured bench's domain with DDS Security, as --identity from DIR (scripts/dds-security)")
        ->type_name("DIR")
        ->check(CLI::ExistingDirectory);
    c->add_option("--identity", identity, "With --secure: whose certificate and permissions to use")
        ->capture_default_str();
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();
  if (!log_level.empty()) spdlog::set_level(spdlog::level::from_str(log_level));
  run.log_level = log_level;

  inject.secure = !secure_dir.empty();
  if (!secure_dir.empty()) {
    try {
      const std::string uri = hil::dds::secure_uri(secure_dir, identity, hil::dds::plain_config());
      ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
    } catch (const std::runtime_error& e) {
      std::cerr << "hil: --secure: " << e.what() << "\n";
      return 2;
    }
  }
  if (*cmd_run) return hil::launcher::run_scenario(run);
  if (*cmd_replay) return hil::launcher::run_replay(replay, std::cout, std::cerr);
  if (*cmd_record_info) return hil::launcher::record_info(record_file, std::cout, std::cerr);
  if (*cmd_record_export) return hil::launcher::record_export(record_file, record_out, std::cout, std::cerr);
  if (*cmd_bench) return hil::launcher::run_bench(bench);
  if (*cmd_inject) return hil::launcher::run_fault_inject(inject);
  if (*cmd_report) return hil::launcher::run_fault_report(report);
  if (*cmd_html) return hil::launcher::run_report(report_dir, std::cout, std::cerr);
  if (*cmd_topics) return hil::launcher::monitor_topics(mon, std::cout, std::cerr);
  if (*cmd_hz) return hil::launcher::monitor_hz(mon, std::cout, std::cerr);
  if (*cmd_echo) return hil::launcher::monitor_echo(mon, std::cout, std::cerr);
  if (*cmd_health) return hil::launcher::monitor_health(mon, std::cout, std::cerr);
  if (*cmd_web) return hil::launcher::monitor_web(web, std::cout, std::cerr);
  if (*cmd_sdo) {
    sdo.write = sdo_op == "write";
    if (*value_opt) sdo.value = sdo_value;
    if (!sdo.write && sdo.value) {
      std::cerr << "hil can sdo read: takes no VALUE\n";
      return 2;
    }
    return hil::launcher::can_sdo(sdo, std::cout, std::cerr);
  }
  if (*cmd_compare) {
    return hil::launcher::compare_summaries(compare_files, std::cout, std::cerr, compare_plot);
  }
  return 2;
}
