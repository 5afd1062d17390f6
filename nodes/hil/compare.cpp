#include "nodes/hil/compare.hpp"

#include <cstdio>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <set>
#include <sstream>

namespace hil::launcher {

namespace {

std::string fmt(const nlohmann::json& v) {
  if (v.is_null()) return "-";
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number()) {
    std::ostringstream os;
    os << std::setprecision(6) << v.get<double>();
    return os.str();
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

}  // namespace

int compare_summaries(const std::vector<std::filesystem::path>& files, std::ostream& out,
                      std::ostream& err, const std::filesystem::path& plot) {
  std::vector<nlohmann::json> runs;
  std::vector<std::filesystem::path> dirs;
  for (auto f : files) {
    if (std::filesystem::is_directory(f)) f /= "summary.json";
    std::ifstream in(f);
    if (!in) {
      err << "hil compare: cannot read " << f.string() << "\n";
      return 2;
    }
    try {
      runs.push_back(nlohmann::json::parse(in));
    } catch (const std::exception& e) {
      err << "hil compare: " << f.string() << ": not a summary (" << e.what() << ")\n";
      return 2;
    }
    if (!runs.back().is_object() || !runs.back().contains("metrics")) {
      err << "hil compare: " << f.string() << ": not a summary.json of hil run (no metrics)\n";
      return 2;
    }
    dirs.push_back(f.parent_path());
  }
  const int w = 30, c = 18;
  auto row = [&](const std::string& name, const std::vector<std::string>& cells) {
    out << std::left << std::setw(w) << name;
    for (const auto& x : cells) out << std::right << std::setw(c) << x;
    out << "\n";
  };
  std::vector<std::string> head, passed;
  for (const auto& r : runs) {
    head.push_back(fmt(r.value("scenario", nlohmann::json("?"))));
    passed.push_back(r.value("passed", false) ? "PASSED" : "FAILED");
  }
  row("", head);
  row("result", passed);
  // Criteria by name, then metrics by name, in first-seen order.
  std::vector<std::string> crit_names;
  std::set<std::string> seen;
  for (const auto& r : runs) {
    for (const auto& k : r.value("criteria", nlohmann::json::array())) {
      const std::string n = k.value("name", "");
      if (seen.insert(n).second) crit_names.push_back(n);
    }
  }
  out << "criteria\n";
  for (const auto& n : crit_names) {
    std::vector<std::string> cells;
    for (const auto& r : runs) {
      std::string cell = "-";
      for (const auto& k : r.value("criteria", nlohmann::json::array())) {
        if (k.value("name", "") == n) {
          cell = fmt(k.value("value", nlohmann::json())) + (k.value("passed", false) ? " ok" : " FAIL");
        }
      }
      cells.push_back(cell);
    }
    row("  " + n, cells);
  }
  std::set<std::string> metric_names;
  for (const auto& r : runs) {
    for (const auto& [k, v] : r["metrics"].items()) metric_names.insert(k);
  }
  out << "metrics\n";
  for (const auto& n : metric_names) {
    std::vector<std::string> cells;
    for (const auto& r : runs) cells.push_back(fmt(r["metrics"].value(n, nlohmann::json())));
    row("  " + n, cells);
  }
  // Fuel: the jets' torque impulse of each run against the first.
  const auto& m0 = runs.front()["metrics"];
  if (m0.contains("jet_impulse_Nms") && m0["jet_impulse_Nms"].get<double>() > 0.0) {
    const double j0 = m0["jet_impulse_Nms"].get<double>();
    for (std::size_t i = 1; i < runs.size(); ++i) {
      const auto& m = runs[i]["metrics"];
      if (!m.contains("jet_impulse_Nms")) continue;
      const double j = m["jet_impulse_Nms"].get<double>();
      out << "fuel ratio " << fmt(runs[i]["scenario"]) << " / " << fmt(runs[0]["scenario"]) << ": "
          << std::setprecision(4) << j / j0 << " (" << j << " / " << j0 << " N m s, "
          << std::setprecision(3) << 100.0 * (j / j0 - 1.0) << " % more)\n";
    }
  }
  // Tracking (seed 000): how much each run's errors differ from the first's — with the
  // feedforward run first, the feedforward's gain.
  for (const char* key : {"max_tracking_error_deg", "max_attitude_error_deg", "rms_tracking_error_deg"}) {
    if (!m0.contains(key) || !(m0[key].get<double>() > 0.0)) continue;
    for (std::size_t i = 1; i < runs.size(); ++i) {
      const auto& m = runs[i]["metrics"];
      if (!m.contains(key)) continue;
      out << key << " ratio " << fmt(runs[i]["scenario"]) << " / " << fmt(runs[0]["scenario"]) << ": "
          << std::setprecision(4) << m[key].get<double>() / m0[key].get<double>() << "\n";
    }
  }
  if (!plot.empty()) {
    std::ostringstream gp;
    gp << "set terminal pngcairo size 900,520 noenhanced\nset output '" << plot.string()
       << "'\nset datafile separator ','\nset grid\nset key autotitle columnhead\n"
          "set xlabel 'time [s]'\nset ylabel 'cumulative jet torque impulse [N m s]'\n"
          "set title 'jet impulse'\nplot ";
    for (std::size_t i = 0; i < runs.size(); ++i) {
      gp << (i ? ", " : "") << "'" << (dirs[i] / "truth.csv").string()
         << "' using 1:'jet_impulse_Nms' with lines lw 2 title '" << fmt(runs[i]["scenario"]) << "'";
    }
    gp << "\n";
    std::FILE* p = popen("gnuplot", "w");
    if (!p) {
      err << "hil compare: cannot run gnuplot for --plot\n";
      return 2;
    }
    std::fputs(gp.str().c_str(), p);
    if (pclose(p) != 0) {
      err << "hil compare: gnuplot failed for --plot " << plot.string() << "\n";
      return 2;
    }
    out << "plot: " << plot.string() << "\n";
  }
  return 0;
}

}  // namespace hil::launcher
