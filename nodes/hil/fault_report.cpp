#include "nodes/hil/fault_report.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

namespace hil::launcher {

namespace {

std::string num(const nlohmann::json& row, const char* key, const char* unit = "") {
  if (!row.contains(key) || !row[key].is_number()) return "-";
  return fmt::format("{:.2f}{}", row[key].get<double>(), unit);
}

std::string str(const nlohmann::json& row, const char* key) {
  if (!row.contains(key)) return "-";
  if (row[key].is_string()) return row[key].get<std::string>();
  if (row[key].is_number()) return fmt::format("{:g}", row[key].get<double>());
  return row[key].dump();
}

}  // namespace

int run_fault_report(const FaultReportOptions& o) {
  const auto file = std::filesystem::is_directory(o.run_dir) ? o.run_dir / "summary.json" : o.run_dir;
  std::ifstream in(file);
  if (!in) {
    std::fprintf(stderr, "hil fault report: cannot open %s (give a `hil run` out dir)\n", file.c_str());
    return 2;
  }
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    std::fprintf(stderr, "hil fault report: %s: not JSON: %s\n", file.c_str(), e.what());
    return 2;
  }
  if (!s.is_object() || !s.contains("scenario")) {
    std::fprintf(stderr, "hil fault report: %s: not a run summary (no 'scenario')\n", file.c_str());
    return 2;
  }
  const auto faults = s.value("faults", nlohmann::json::array());
  const auto metrics = s.value("metrics", nlohmann::json::object());
  const std::string scenario = s["scenario"].is_string() ? s["scenario"].get<std::string>() : "?";
  if (!faults.is_array() || faults.empty()) {
    std::printf("%s: no faults injected in this run\n", scenario.c_str());
    return 0;
  }
  struct Row {
    std::string fault, kind, target, injected, detected, latency, by, reaction, outcome;
  };
  std::vector<Row> rows;
  for (const auto& r : faults) {
    const std::string planned = str(r, "planned_at_s");
    rows.push_back({str(r, "fault"), str(r, "kind"), str(r, "target"),
                    r.contains("injected_at_s") ? num(r, "injected_at_s") : (planned == "live" ? "live" : "-"),
                    num(r, "detected_at_s"), num(r, "detection_latency_s"), str(r, "detected_by"),
                    r.contains("reaction") ? num(r, "reaction_at_s") + ": " + str(r, "reaction") : "-",
                    str(r, "outcome")});
  }
  if (o.markdown) {
    std::printf("| fault | kind | target | injected [s] | detected [s] | latency [s] | detected by | reaction | outcome |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : rows) {
      std::printf("| %s | `%s` | %s | %s | %s | %s | %s | %s | %s |\n", r.fault.c_str(), r.kind.c_str(), r.target.c_str(),
                  r.injected.c_str(), r.detected.c_str(), r.latency.c_str(), r.by.c_str(), r.reaction.c_str(),
                  r.outcome.c_str());
    }
  } else {
    std::printf("%s: %zu fault(s)\n", scenario.c_str(), rows.size());
    std::printf("  %-22s %-24s %-10s %9s %9s %8s  %-34s %s\n", "fault", "kind", "target", "injected", "detected",
                "latency", "detected by", "outcome");
    for (const auto& r : rows) {
      std::printf("  %-22s %-24s %-10s %9s %9s %8s  %-34s %s\n", r.fault.c_str(), r.kind.c_str(), r.target.c_str(),
                  r.injected.c_str(), r.detected.c_str(), r.latency.c_str(), r.by.c_str(), r.outcome.c_str());
      if (r.reaction != "-") std::printf("    reaction at %s\n", r.reaction.c_str());
    }
  }
  auto metric = [&](const char* k) { return metrics.contains(k) && metrics[k].is_number() ? metrics[k].get<double>() : -1.0; };
  std::printf("%sinjected %g, detected %g, worst latency %.2f s, unexplained detections %g; run %s\n",
              o.markdown ? "\n" : "  ", metric("faults_injected"), metric("faults_detected"),
              metric("fault_detection_latency_max_s"), metric("fault_detections_unexpected"),
              s.value("passed", false) ? "passed" : "FAILED");
  return 0;
}

}  // namespace hil::launcher
