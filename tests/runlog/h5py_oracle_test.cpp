// h5py (an independent HDF5 binding) opens a written run log and finds the documented layout,
// attributes, dtypes, units and values (check_run_log.py); a deliberately wrong expectation makes
// the oracle fail, so its OK means something.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "drivecal/runlog/standard_tables.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string expectation(bool wrong) {
  const std::vector<TableSpec> specs = testing::known_tables();
  const TableSpec& signals = specs[0];
  const std::size_t x = signals.column_index("x");
  const std::size_t torque = signals.column_index("spindle_torque");
  std::ostringstream e;
  e.precision(17);
  const RunHeader h = testing::known_header();
  e << "{\"attrs\": {\"/\": {\"format\": \"drivecal-run\", \"format_version\": 1, "
    << "\"tool_version\": " << json_string(h.tool_version)
    << ", \"profile_sha256\": " << json_string(h.profile_sha256)
    << ", \"process_sha256\": " << json_string(h.process_sha256)
    << ", \"complete\": 1, \"stop_reason\": \"program finished\"},"
    << " \"/signals\": {\"rate_hz\": 1000.0, \"rows\": " << testing::kSignalRows << "},"
    << " \"/events\": {\"rows\": " << testing::kEventRows << ", \"dropped_rows\": 0}},"
    << " \"datasets\": {"
    << "\"/signals/x\": {\"unit\": " << (wrong ? "\"m\"" : "\"mm\"")
    << ", \"dtype\": \"float64\", \"rows\": " << testing::kSignalRows
    << ", \"chunked\": true, \"resizable\": true, \"values\": {\"812\": "
    << testing::known_value(signals, x, 812) << "}},"
    << "\"/signals/spindle_torque\": {\"unit\": \"N*m\", \"values\": {\"2999\": "
    << (wrong ? 1.5 : testing::known_value(signals, torque, 2999)) << "}},"
    << "\"/signals/time\": {\"unit\": \"s\", \"values\": {\"1500\": 1.5}},"
    << "\"/control/time\": {\"unit\": \"s\", \"rows\": " << (wrong ? 31 : 30)
    << ", \"values\": {\"29\": 2.9}},"
    << "\"/events/type\": {\"dtype\": \"|S33\", \"values\": {\"1\": "
    << json_string(testing::known_event_type(1)) << "}},"
    << "\"/events/message\": {\"dtype\": \"|S201\", \"values\": {\"3\": "
    << json_string(testing::known_event_message(3)) << "}}}}";
  return e.str();
}

TEST(RunLogH5pyOracle, SeesTheDocumentedLayoutUnitsAndValues) {
  testing::TempDir dir;
  const auto path = dir.file("run.h5");
  testing::write_known_log(path, testing::fast_options());
  const auto expect = dir.file("expect.json");
  std::ofstream(expect) << expectation(false);
  std::string output;
  EXPECT_EQ(
      testing::run_python("check_run_log.py", {path.string(), "--expect", expect.string()}, output),
      0)
      << output;
  EXPECT_THAT(output, ::testing::HasSubstr("OK"));
}

TEST(RunLogH5pyOracle, CatchesADeliberatelyWrongExpectation) {
  testing::TempDir dir;
  const auto path = dir.file("run.h5");
  testing::write_known_log(path, testing::fast_options());
  const auto expect = dir.file("expect.json");
  std::ofstream(expect) << expectation(true);
  std::string output;
  EXPECT_EQ(
      testing::run_python("check_run_log.py", {path.string(), "--expect", expect.string()}, output),
      1)
      << output;
  EXPECT_THAT(output, ::testing::HasSubstr("/signals/x: unit 'mm', expected 'm'"));
  EXPECT_THAT(output, ::testing::HasSubstr("/signals/spindle_torque[2999]"));
  EXPECT_THAT(output, ::testing::HasSubstr("/control/time: 30 rows, expected 31"));
}

}  // namespace
}  // namespace drivecal::runlog
