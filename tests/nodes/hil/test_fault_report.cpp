// `hil fault report`: the fault table of a run summary, as text and Markdown, and clear refusals
// of what is not a run summary.
#include "nodes/hil/fault_report.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "tests/support/temp_dir.hpp"

namespace hil::launcher {
namespace {

const char* kSummary = R"({
  "scenario": "demo", "passed": true,
  "metrics": {"faults_injected": 2, "faults_detected": 1, "fault_detection_latency_max_s": 0.3,
              "fault_detections_unexpected": 0},
  "faults": [
    {"fault": "rw_s_seizes", "kind": "wheel_seized", "target": "rw_s", "device": "rw_s", "planned_at_s": 5.0,
     "injected_at_s": 5.0, "detected_at_s": 5.3, "detection_latency_s": 0.3,
     "detected_by": "adcs: wheel_bearing_residual", "reaction_at_s": 5.3,
     "reaction": "wheel rw_s isolated; wheels left: rw_x, rw_y, rw_z", "outcome": "detected"},
    {"fault": "late", "kind": "valve_stuck_open", "target": "jet_y", "device": "jets", "planned_at_s": "live",
     "rejected": "unknown target", "outcome": "rejected"}
  ]})";

std::string run(const FaultReportOptions& o, int& rc) {
  testing::internal::CaptureStdout();
  rc = run_fault_report(o);
  std::fflush(stdout);
  return testing::internal::GetCapturedStdout();
}

TEST(FaultReport, PrintsEveryFaultWithItsDetectionAndReaction) {
  hil::test::TempDir dir;
  dir.write("summary.json", kSummary);
  int rc = -1;
  const std::string out = run({dir.path(), false}, rc);
  EXPECT_EQ(rc, 0);
  EXPECT_NE(out.find("demo: 2 fault(s)"), std::string::npos) << out;
  EXPECT_NE(out.find("rw_s_seizes"), std::string::npos);
  EXPECT_NE(out.find("5.30"), std::string::npos);
  EXPECT_NE(out.find("0.30"), std::string::npos);
  EXPECT_NE(out.find("adcs: wheel_bearing_residual"), std::string::npos);
  EXPECT_NE(out.find("reaction at 5.30: wheel rw_s isolated"), std::string::npos);
  EXPECT_NE(out.find("live"), std::string::npos);
  EXPECT_NE(out.find("rejected"), std::string::npos);
  EXPECT_NE(out.find("injected 2, detected 1, worst latency 0.30 s, unexplained detections 0; run passed"),
            std::string::npos) << out;
}

TEST(FaultReport, MarkdownTableHasOneRowPerFault) {
  hil::test::TempDir dir;
  const auto file = dir.write("summary.json", kSummary);
  int rc = -1;
  const std::string out = run({file, true}, rc);  // the file itself is accepted too
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(out.find("| fault | kind | target |"), 0u) << out;
  EXPECT_NE(out.find("| rw_s_seizes | `wheel_seized` | rw_s | 5.00 | 5.30 | 0.30 |"), std::string::npos) << out;
  EXPECT_NE(out.find("| late | `valve_stuck_open` | jet_y | live | - | - |"), std::string::npos) << out;
}

TEST(FaultReport, RunWithoutFaultsSaysSo) {
  hil::test::TempDir dir;
  dir.write("summary.json", R"({"scenario": "nominal", "passed": true, "faults": []})");
  int rc = -1;
  EXPECT_NE(run({dir.path(), false}, rc).find("nominal: no faults injected"), std::string::npos);
  EXPECT_EQ(rc, 0);
}

TEST(FaultReport, RefusesWhatIsNotARunSummary) {
  hil::test::TempDir dir;
  int rc = -1;
  (void)run({dir.path() / "missing", false}, rc);
  EXPECT_EQ(rc, 2);
  dir.write("bad/summary.json", "{not json");
  (void)run({dir.path() / "bad", false}, rc);
  EXPECT_EQ(rc, 2);
  dir.write("other/summary.json", R"({"criteria": []})");
  (void)run({dir.path() / "other", false}, rc);
  EXPECT_EQ(rc, 2);
}

}  // namespace
}  // namespace hil::launcher
