// report.html from a run's summary.json (report.hpp).
#include "nodes/hil/report.hpp"

#include <fmt/format.h>

#include <fstream>
#include <ostream>
#include <sstream>

namespace hil::launcher {
namespace {

using nlohmann::json;

std::string esc(std::string_view s) {
  std::string o;
  o.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': o += "&amp;"; break;
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// A JSON value as table text: numbers to 6 significant digits, strings as they are.
std::string cell(const json& v) {
  if (v.is_null()) return "-";
  if (v.is_string()) return esc(v.get<std::string>());
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  if (v.is_number_float()) return fmt::format("{:.6g}", v.get<double>());
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return esc(v.dump());
}

// True when o[key] is the boolean true (no conversion: a missing or odd value is false).
bool is_true(const json& o, const char* key) {
  return o.is_object() && o.contains(key) && o[key].is_boolean() && o[key] == true;
}

std::string text(const json& o, const char* key) {
  return o.is_object() && o.contains(key) ? cell(o[key]) : std::string("-");
}

constexpr const char* kStyle = R"(
body { font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }
h1 { font-size: 1.4em; margin-bottom: 0.2em; }
h2 { font-size: 1.1em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #0a6b0a; font-weight: bold; }
.fail { color: #b00020; font-weight: bold; }
.verdict { font-size: 1.2em; }
img { max-width: 48%; margin: 0.3em; border: 1px solid #ddd; }
.meta { color: #555; }
)";

}  // namespace

std::string render_report(const json& s) {
  std::ostringstream h;
  const bool passed = is_true(s, "passed");
  const std::string name = s.contains("scenario") ? cell(s["scenario"]) : "run";
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << name << ": "
    << (passed ? "PASSED" : "FAILED") << "</title><style>" << kStyle << "</style></head><body>\n";
  h << "<h1>" << name << "</h1>\n";
  if (s.contains("description")) h << "<p>" << cell(s["description"]) << "</p>\n";
  h << "<p class=\"verdict\"><span id=\"verdict\" class=\"" << (passed ? "pass\">PASSED" : "fail\">FAILED")
    << "</span>";
  if (s.contains("failure")) h << " &mdash; " << cell(s["failure"]);
  h << "</p>\n<p class=\"meta\">file " << text(s, "file") << " &middot; time " << text(s, "time_mode")
    << " &middot; CAN " << text(s, "can") << " &middot; DDS domain " << text(s, "dds_domain") << "</p>\n";

  if (s.contains("criteria") && s["criteria"].is_array()) {
    h << "<h2>Criteria</h2>\n<table id=\"criteria\"><tr><th></th><th>criterion</th><th>metric</th><th>value</th>"
         "<th>op</th><th>limit</th><th>note</th></tr>\n";
    for (const auto& c : s["criteria"]) {
      const bool ok = is_true(c, "passed");
      h << "<tr><td class=\"" << (ok ? "pass\">pass" : "fail\">FAIL") << "</td><td>" << text(c, "name") << "</td><td>"
        << text(c, "metric") << "</td><td class=\"num\">" << text(c, "value") << "</td><td>" << text(c, "op")
        << "</td><td class=\"num\">" << text(c, "limit") << "</td><td>" << (c.contains("reason") ? cell(c["reason"]) : "")
        << "</td></tr>\n";
    }
    h << "</table>\n";
  }

  if (s.contains("plots") && s["plots"].is_array() && !s["plots"].empty()) {
    h << "<h2>Plots</h2>\n<div id=\"plots\">\n";
    for (const auto& p : s["plots"]) {
      if (!p.is_string()) continue;
      const std::string f = esc(p.get<std::string>());
      h << "<a href=\"" << f << "\"><img src=\"" << f << "\" alt=\"" << f << "\"></a>\n";
    }
    h << "</div>\n";
  }

  if (s.contains("faults") && s["faults"].is_array() && !s["faults"].empty()) {
    h << "<h2>Faults</h2>\n<table id=\"faults\"><tr><th>fault</th><th>kind</th><th>target</th><th>injected [s]</th>"
         "<th>detected [s]</th><th>latency [s]</th><th>detected by</th><th>reaction</th><th>outcome</th></tr>\n";
    for (const auto& f : s["faults"]) {
      h << "<tr><td>" << text(f, "fault") << "</td><td>" << text(f, "kind") << "</td><td>" << text(f, "target")
        << "</td><td class=\"num\">" << text(f, "injected_at_s") << "</td><td class=\"num\">" << text(f, "detected_at_s")
        << "</td><td class=\"num\">" << text(f, "detection_latency_s") << "</td><td>" << text(f, "detected_by")
        << "</td><td>" << text(f, "reaction") << "</td><td>" << text(f, "outcome") << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (s.contains("unexplained_detections") && s["unexplained_detections"].is_array() &&
      !s["unexplained_detections"].empty()) {
    h << "<h2 class=\"fail\">Detections no fault explains</h2>\n<table><tr><th>t [s]</th><th>node</th><th>kind</th>"
         "<th>target</th><th>message</th></tr>\n";
    for (const auto& u : s["unexplained_detections"]) {
      h << "<tr><td class=\"num\">" << text(u, "t_s") << "</td><td>" << text(u, "node") << "</td><td>" << text(u, "kind")
        << "</td><td>" << text(u, "target") << "</td><td>" << text(u, "message") << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  if (s.contains("fault_events") && s["fault_events"].is_array() && !s["fault_events"].empty()) {
    h << "<h2>Fault events</h2>\n<table id=\"fault_events\"><tr><th>t [s]</th><th>what</th><th>node</th>"
         "<th>target</th><th>kind</th><th>message</th></tr>\n";
    for (const auto& e : s["fault_events"]) {
      h << "<tr><td class=\"num\">" << text(e, "t_s") << "</td><td>" << text(e, "what") << "</td><td>" << text(e, "node")
        << "</td><td>" << text(e, "target") << "</td><td>" << text(e, "kind") << "</td><td>" << text(e, "message")
        << "</td></tr>\n";
    }
    h << "</table>\n";
  }

  if (s.contains("timing") && s["timing"].is_object() && !s["timing"].empty()) {
    h << "<h2>Timing</h2>\n<table id=\"timing\"><tr><th>node</th><th>path</th><th>kind</th><th>count</th>"
         "<th>p50 [us]</th><th>p99 [us]</th><th>p99.9 [us]</th><th>max [us]</th></tr>\n";
    for (const auto& [node, paths] : s["timing"].items()) {
      if (!paths.is_object()) continue;
      for (const auto& [path, t] : paths.items()) {
        h << "<tr><td>" << esc(node) << "</td><td>" << esc(path) << "</td><td>" << text(t, "kind")
          << "</td><td class=\"num\">" << text(t, "count") << "</td><td class=\"num\">" << text(t, "p50_us")
          << "</td><td class=\"num\">" << text(t, "p99_us") << "</td><td class=\"num\">" << text(t, "p999_us")
          << "</td><td class=\"num\">" << text(t, "max_us") << "</td></tr>\n";
      }
    }
    h << "</table>\n";
  }

  if (s.contains("nodes") && s["nodes"].is_array()) {
    h << "<h2>Nodes</h2>\n<table id=\"nodes\"><tr><th>node</th><th>type</th><th>pid</th><th>status</th></tr>\n";
    for (const auto& n : s["nodes"]) {
      const bool ok = n.is_object() && n.contains("exit_code") && n["exit_code"].is_number() && n["exit_code"] == 0;
      h << "<tr><td>" << text(n, "name") << "</td><td>" << text(n, "type") << "</td><td class=\"num\">" << text(n, "pid")
        << "</td><td class=\"" << (ok ? "pass" : "fail") << "\">" << text(n, "status") << "</td></tr>\n";
    }
    h << "</table>\n";
  }

  if (s.contains("metrics") && s["metrics"].is_object()) {
    h << "<h2>Metrics</h2>\n<table id=\"metrics\"><tr><th>metric</th><th>value</th></tr>\n";
    for (const auto& [k, v] : s["metrics"].items()) {
      h << "<tr><td>" << esc(k) << "</td><td class=\"num\">" << cell(v) << "</td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "<p class=\"meta\">summary.json beside this page has every figure; logs/ has each node's log.</p>\n";
  h << "</body></html>\n";
  return h.str();
}

std::string write_report(const std::filesystem::path& run_dir, const json* summary) {
  json loaded;
  if (summary == nullptr) {
    std::ifstream f(run_dir / "summary.json");
    if (!f) return "no " + (run_dir / "summary.json").string();
    try {
      f >> loaded;
    } catch (const std::exception& e) {
      return (run_dir / "summary.json").string() + ": not JSON (" + e.what() + ")";
    }
    if (!loaded.is_object()) return (run_dir / "summary.json").string() + ": not a run summary";
    summary = &loaded;
  }
  std::ofstream o(run_dir / "report.html");
  o << render_report(*summary);
  if (!o) return "cannot write " + (run_dir / "report.html").string();
  return "";
}

int run_report(const std::filesystem::path& run_dir, std::ostream& out, std::ostream& err) {
  std::filesystem::path dir = run_dir;
  if (dir.filename() == "summary.json") dir = dir.parent_path();
  if (const std::string why = write_report(dir); !why.empty()) {
    err << "hil report: " << why << "\n";
    return 2;
  }
  out << (dir / "report.html").string() << "\n";
  return 0;
}

}  // namespace hil::launcher
