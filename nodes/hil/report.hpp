#pragma once
/// @file report.hpp
/// `report.html`: the page a user opens first after a run. Made from the run's summary.json
/// alone (so `hil report RUN_DIR` can make it again): the scenario and verdict, the criteria
/// (value against limit), the plots the run wrote, the fault table and events, the timing of
/// every measured path, the nodes and how they ended, and every metric. One self-contained HTML
/// file (no script, no network); the plots are the PNGs beside it, by relative path.

#include <filesystem>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <string>

namespace hil::launcher {

/// The page for `summary` (a summary.json of `hil run`). Missing sections are left out; values of
/// the wrong type are shown as they are, never thrown on.
std::string render_report(const nlohmann::json& summary);

/// Writes DIR/report.html from DIR/summary.json (or from `summary` when given). Returns "" or the
/// reason it could not (no or bad summary, unwritable file).
std::string write_report(const std::filesystem::path& run_dir, const nlohmann::json* summary = nullptr);

/// `hil report RUN_DIR`: exit 0 written (its path printed), 2 no or bad summary.
int run_report(const std::filesystem::path& run_dir, std::ostream& out, std::ostream& err);

}  // namespace hil::launcher
