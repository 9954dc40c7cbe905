// Pieces of drivecal-monitor's pipeline (docs/monitor.md, "Local virtual-tnc", "Summary"): the
// cutting job built from the process header, the program's TNC path, and the summary's
// classification of detections against the scripted events.

#include "drivecal/monitor/monitor_command.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "drivecal/core/error.hpp"
#include "synthetic_process.hpp"

namespace drivecal::monitor {
namespace {

using nlohmann::json;
using testing::synthetic_process;

process::ProcessHeader header() {
  auto h = synthetic_process().header;
  h.program_name = "fig3-slot_1000rpm.nc";
  h.material.name = "Al7075-T6";
  h.material.Ktc_N_per_m2 = 796e6;
  h.material.Krc_N_per_m2 = 168e6;
  h.material.Kte_N_per_m = 27.7e3;
  h.tool.json = R"({"id": 1, "type": "flat", "diameter_mm": 20.0, "flutes": 4,
                    "helix_deg": 30.0, "flute_length_mm": 38.0})";
  h.stock.min_m = Eigen::Vector3d(0, 0, -0.03);
  h.stock.max_m = Eigen::Vector3d(0.12, 0.06, 0);
  return h;
}

TEST(CuttingJob, IsBuiltFromTheProcessHeaderInTheJobsUnits) {
  const json job = cutting_job_from_process(header(), "", nullptr, ".");
  EXPECT_EQ(job["format"], "drivecal-cutting-job");
  EXPECT_EQ(job["stock_mm"], json::parse("[0, 0, -30, 120, 60, 0]"));
  EXPECT_EQ(job["material"], "Al7075-T6");
  EXPECT_NEAR(job["coefficients"]["Ktc_N_per_mm2"].get<double>(), 796.0, 1e-9);
  EXPECT_NEAR(job["coefficients"]["Kte_N_per_mm"].get<double>(), 27.7, 1e-9);
  EXPECT_NEAR(job["resolution_mm"].get<double>(), 0.25, 1e-12);
  ASSERT_EQ(job["tools"]["tools"].size(), 1u);
  EXPECT_EQ(job["tools"]["tools"][0]["flutes"], 4);
  EXPECT_FALSE(job.contains("events"));
}

TEST(CuttingJob, TakesTheEventsAndFieldsOfAVirtualJobWithItsFilesMadeAbsolute) {
  const json overrides = json::parse(R"({
    "events": [{"type": "tooth_breakage", "tooth": 1, "block": 60}],
    "tools_file": "../datasets/tools/tools.json"})");
  const json job = cutting_job_from_process(header(), "", &overrides, "/data/jobs");
  ASSERT_EQ(job["events"].size(), 1u);
  EXPECT_EQ(job["events"][0]["block"], 60);
  EXPECT_EQ(job["tools_file"], "/data/datasets/tools/tools.json");
  EXPECT_FALSE(job.contains("tools"));  // exactly one tool source
}

TEST(CuttingJob, NamesTheProgramOnTheControl) {
  EXPECT_EQ(remote_program_path(header()), "TNC:\\nc_prog\\FIG3_SLOT_1000RPM.I");
}

TEST(Summary, ClassifiesDetectionsAgainstTheScriptedEventsAndCountsFalseAlarms) {
  const auto data = synthetic_process();
  SessionSummary s;
  s.program_started = true;
  s.final_state = ProgramState::kFinished;
  s.stop_reason = "program finished";
  s.block_first_seen.assign(data.blocks.size(), std::nan(""));
  s.block_first_seen[4] = 10.0;  // N50 reached at 10 s
  const auto event = [](MonitorEventKind kind, EventSource source, double t) {
    MonitorEvent e;
    e.kind = kind;
    e.source = source;
    e.t_s = t;
    return e;
  };
  s.events = {event(MonitorEventKind::kToothBreakage, EventSource::kBaseline, 3.0),  // false
              event(MonitorEventKind::kToothBreakage, EventSource::kVirtualModel, 10.04),
              event(MonitorEventKind::kToothBreakage, EventSource::kBaseline, 10.09),
              event(MonitorEventKind::kTipLoss, EventSource::kVirtualModel, 2.0),  // false
              event(MonitorEventKind::kLinkLost, EventSource::kLink, 5.0)};
  const json scripted = json::parse(R"([{"type": "tooth_breakage", "tooth": 0, "block": 50}])");
  const json j = summary_to_json(s, data, scripted, 0.0);
  EXPECT_EQ(j["false_alarms"]["virtual"], 1);
  EXPECT_EQ(j["false_alarms"]["baseline"], 1);
  EXPECT_EQ(j["detections"].size(), 2u);
  EXPECT_EQ(j["baseline_detections"].size(), 2u);
  EXPECT_EQ(j["link_events"].size(), 1u);
  const json& x = j["scripted_events"][0];
  EXPECT_EQ(x["fired_t_s"], 10.0);
  EXPECT_TRUE(x["detected"].get<bool>());
  EXPECT_NEAR(x["detection_delay_s"].get<double>(), 0.04, 1e-9);
  EXPECT_NEAR(x["baseline_delay_s"].get<double>(), 0.09, 1e-9);
  // 1000 rev/min: 0.04 s is two thirds of a revolution.
  EXPECT_NEAR(x["detection_delay_revolutions"].get<double>(), 0.04 * 1000.0 / 60.0, 1e-6);
  EXPECT_TRUE(j["validation"].is_null());
}

TEST(MonitorCommandOptions, NameTheOption) {
  MonitorCommand c;
  c.profile_file = "p.json";
  c.process_file = "p.h5";
  c.host = "10.0.0.2";
  c.virtual_job_file = "job.json";
  try {
    c.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.where()), "option --host");
  }
  c.host.clear();
  c.realtime_factor = 0.0;
  try {
    c.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.where()), "option --realtime-factor");
  }
}

}  // namespace
}  // namespace drivecal::monitor
