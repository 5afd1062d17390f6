// report.html from a summary: every section there, failures marked, text escaped, and a
// summary that is not one refused with the reason.
#include "nodes/hil/report.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tests/support/temp_dir.hpp"

namespace {

using nlohmann::json;

json summary() {
  return json::parse(R"({
    "scenario": "wheel_faults", "description": "seized <wheel> & power cut", "passed": false,
    "failure": "criterion all_detected failed", "file": "config/scenarios/faults/wheel_faults.yaml",
    "time_mode": "lockstep", "can": "sim:hil-1", "dds_domain": 7,
    "criteria": [
      {"name": "all_detected", "metric": "faults_detected", "op": ">=", "value": 1.0, "limit": 2, "passed": false},
      {"name": "momentum_conserved", "metric": "momentum_drift_rel", "op": "<=", "value": 1.0567e-13, "limit": 1e-6, "passed": true},
      {"name": "missing", "metric": "nope", "op": ">=", "value": null, "limit": 1, "passed": false, "reason": "metric 'nope' was not produced"}],
    "plots": ["plots/rates.png"],
    "faults": [{"fault": "rw_y_seizes", "kind": "wheel_seized", "target": "rw_y", "injected_at_s": 20.0,
                "detected_at_s": 20.3, "detection_latency_s": 0.3, "detected_by": "adcs: wheel_bearing_residual",
                "reaction": "wheel rw_y isolated", "outcome": "detected"}],
    "fault_events": [{"t_s": 20.0, "what": "injected", "node": "can-gateway", "target": "rw_y", "kind": "wheel_seized", "message": "0x2203.1 = 1"}],
    "timing": {"adcs": {"law_exec": {"kind": "loop_exec", "count": 10, "p50_us": 0.2, "p99_us": 1.5, "p999_us": 3.0, "max_us": 4.0}}},
    "nodes": [{"name": "adcs", "type": "adcs", "pid": 12, "status": "exited with code 0", "exit_code": 0},
              {"name": "rw-y", "type": "rw-driver", "pid": 13, "status": "killed by signal 9", "exit_code": 137}],
    "metrics": {"faults_detected": 1.0, "rate_reduction": 42.123456789}
  })");
}

TEST(Report, EverySectionOfTheSummaryIsOnThePage) {
  const std::string page = hil::launcher::render_report(summary());
  EXPECT_NE(page.find("<title>wheel_faults: FAILED</title>"), std::string::npos);
  EXPECT_NE(page.find("<span id=\"verdict\" class=\"fail\">FAILED</span> &mdash; criterion all_detected failed"),
            std::string::npos);
  EXPECT_NE(page.find("seized &lt;wheel&gt; &amp; power cut"), std::string::npos) << "text is escaped";
  EXPECT_NE(page.find("<td class=\"fail\">FAIL</td><td>all_detected</td><td>faults_detected</td><td class=\"num\">1</td>"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("<td class=\"pass\">pass</td><td>momentum_conserved</td>"), std::string::npos);
  EXPECT_NE(page.find("1.0567e-13"), std::string::npos);
  EXPECT_NE(page.find("metric 'nope' was not produced"), std::string::npos);
  EXPECT_NE(page.find("<img src=\"plots/rates.png\""), std::string::npos);
  EXPECT_NE(page.find("<td>rw_y_seizes</td><td>wheel_seized</td><td>rw_y</td><td class=\"num\">20</td>"),
            std::string::npos)
      << page;
  EXPECT_NE(page.find("adcs: wheel_bearing_residual"), std::string::npos);
  EXPECT_NE(page.find("0x2203.1 = 1"), std::string::npos);
  EXPECT_NE(page.find("<td>adcs</td><td>law_exec</td><td>loop_exec</td>"), std::string::npos);
  EXPECT_NE(page.find("<td class=\"fail\">killed by signal 9</td>"), std::string::npos);
  EXPECT_NE(page.find("42.1235"), std::string::npos) << "6 significant digits";
  EXPECT_EQ(page.find("<script"), std::string::npos) << "no script: a static page";
}

TEST(Report, SectionsNotInTheSummaryAreLeftOut) {
  const std::string page = hil::launcher::render_report(json{{"scenario", "x"}, {"passed", true}});
  EXPECT_NE(page.find("class=\"pass\">PASSED"), std::string::npos);
  for (const char* id : {"criteria", "faults", "timing", "nodes", "plots"}) {
    EXPECT_EQ(page.find(std::string("id=\"") + id + "\""), std::string::npos) << id;
  }
  // Values of the wrong type are shown, not thrown on.
  EXPECT_NO_THROW((void)hil::launcher::render_report(json{{"criteria", json::array({json{{"value", "x"}}, 3})}}));
}

TEST(Report, WrittenBesideTheSummaryOrRefusedWithTheReason) {
  hil::test::TempDir dir;
  EXPECT_NE(hil::launcher::write_report(dir.path()).find("no "), std::string::npos);
  dir.write("summary.json", "{not json");
  EXPECT_NE(hil::launcher::write_report(dir.path()).find("not JSON"), std::string::npos);
  dir.write("summary.json", summary().dump());
  std::ostringstream out, err;
  EXPECT_EQ(hil::launcher::run_report(dir.path() / "summary.json", out, err), 0) << err.str();
  EXPECT_EQ(out.str(), (dir.path() / "report.html").string() + "\n");
  EXPECT_NE(hil::test::read_text(dir.path() / "report.html").find("wheel_faults"), std::string::npos);
}

}  // namespace
