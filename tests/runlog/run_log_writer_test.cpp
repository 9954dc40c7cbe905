// RunLogWriter and read_run_log: the round trip of every table, refusing to overwrite, rows of
// the wrong size, ring overflow (dropped rows counted, never blocking), reading while writing,
// several producers on one table, a writer destroyed without close().
#include "drivecal/runlog/run_log_writer.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

TEST(RunLogWriter, RoundTripsEveryTableWithUnitsTextsAndProvenance) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  testing::write_known_log(path, testing::fast_options());
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.finished);
  EXPECT_TRUE(log.complete);
  EXPECT_TRUE(log.warnings.empty()) << log.warnings.front();
  EXPECT_EQ(log.format_version, 1);
  EXPECT_EQ(log.stop_reason, "program finished");
  EXPECT_FALSE(log.end_time_utc.empty());
  const RunHeader expected = testing::known_header();
  EXPECT_EQ(log.header.tool_version, expected.tool_version);
  EXPECT_EQ(log.header.start_time_utc, expected.start_time_utc);
  EXPECT_EQ(log.header.machine, expected.machine);
  EXPECT_EQ(log.header.profile_path, expected.profile_path);
  EXPECT_EQ(log.header.profile_sha256, expected.profile_sha256);
  EXPECT_EQ(log.header.process_path, expected.process_path);
  EXPECT_EQ(log.header.process_sha256, expected.process_sha256);
  EXPECT_THAT(log.header.attributes,
              ::testing::UnorderedElementsAre(
                  std::pair<std::string, std::string>{"limits_path", "LIMITS.json"},
                  std::pair<std::string, std::string>{"summary", "3 blocks, 5 events"}));

  const std::vector<TableSpec> specs = testing::known_tables();
  ASSERT_EQ(log.tables.size(), specs.size());
  for (std::size_t t = 0; t < specs.size(); ++t) {
    const TableSpec& spec = specs[t];
    const TableData& table = log.tables[t];  // creation order kept
    ASSERT_EQ(table.name, spec.name);
    EXPECT_EQ(table.rate_hz, spec.rate_hz);
    EXPECT_EQ(table.dropped_rows, 0U);
    const std::size_t rows = spec.name == kSignalsTable   ? testing::kSignalRows
                             : spec.name == kControlTable ? testing::kControlRows
                             : spec.name == kEventsTable  ? testing::kEventRows
                                                          : testing::kBlockRows;
    ASSERT_EQ(table.rows, rows) << spec.name;
    ASSERT_EQ(table.columns.size(), spec.columns.size());
    for (std::size_t j = 0; j < spec.columns.size(); ++j) {
      EXPECT_EQ(table.columns[j].name, spec.columns[j].name);
      EXPECT_EQ(table.columns[j].unit, spec.columns[j].unit);
      ASSERT_EQ(table.columns[j].values.size(), rows);
      for (std::size_t i = 0; i < rows; ++i) {
        ASSERT_EQ(table.columns[j].values[i], testing::known_value(spec, j, i))
            << spec.name << "/" << spec.columns[j].name << " row " << i;
      }
    }
    for (const auto& [key, value] : spec.attributes) {
      EXPECT_THAT(table.attributes,
                  ::testing::Contains(std::pair<std::string, std::string>{key, value}));
    }
  }
  const TableData& events = log.table(kEventsTable);
  for (std::size_t i = 0; i < testing::kEventRows; ++i) {
    EXPECT_EQ(events.texts("type")[i], testing::known_event_type(i));
    EXPECT_EQ(events.texts("message")[i], testing::known_event_message(i));
  }
  EXPECT_EQ(log.table(kSignalsTable).unit("spindle_torque"), "N*m");
}

TEST(RunLogWriter, CutsLongTextsAtACharacterBoundary) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  TableSpec notes;
  notes.name = "notes";
  notes.columns = {{"time", "s"}};
  notes.text_columns = {{"text", 5}};
  std::vector<TableSpec> tables = testing::known_tables();
  tables.push_back(notes);
  {
    RunLogWriter writer(path, testing::known_header(), tables, testing::fast_options());
    const TableId id = writer.table("notes");
    const double t[] = {0.0};
    const std::string_view long_text[] = {"abcd\xC3\x98xyz"};  // 'Ø' straddles byte 5
    EXPECT_TRUE(writer.push(id, t, long_text));
    writer.close();
  }
  const RunLog log = read_run_log(path);
  EXPECT_EQ(log.table("notes").texts("text").at(0), "abcd");
}

TEST(RunLogWriter, RefusesToOverwriteAnExistingFileUnlessAsked) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  std::ofstream(path) << "precious";
  try {
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                        testing::fast_options());
    FAIL() << "an existing file was opened";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("exists already"));
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
  std::string content;
  std::getline(std::ifstream(path), content);
  EXPECT_EQ(content, "precious");
  WriterOptions o = testing::fast_options();
  o.overwrite = true;
  {
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(), o);
    writer.close();
  }
  EXPECT_TRUE(read_run_log(path).finished);
}

TEST(RunLogWriter, RejectsRowsOfTheWrongSizeAndCountsThem) {
  TempDir dir;
  RunLogWriter writer(dir.file("run.h5"), testing::known_header(), testing::known_tables(),
                      testing::fast_options());
  const TableId signals = writer.table("signals");
  const TableId events = writer.table("events");
  std::vector<double> short_row(3, 0.0);
  EXPECT_FALSE(writer.push(signals, short_row));
  std::vector<double> event_row(writer.spec(events).columns.size(), 0.0);
  EXPECT_FALSE(writer.push(events, event_row));  // two texts missing
  EXPECT_FALSE(writer.push(99, short_row));      // unknown table
  EXPECT_EQ(writer.stats(signals).rejected, 1U);
  EXPECT_EQ(writer.stats(events).rejected, 1U);
  EXPECT_EQ(writer.dropped_rows(), 2U);
  EXPECT_THROW((void)writer.table("nope"), InputError);
  EXPECT_THROW((void)writer.column(signals, "nope"), InputError);
  EXPECT_EQ(writer.column(signals, "time"), 0U);
  writer.close();
  EXPECT_FALSE(writer.push(signals, std::vector<double>(writer.spec(signals).columns.size())));
  EXPECT_THROW(writer.close(), InputError);
}

TEST(RunLogWriter, DropsAndCountsRowsWhenTheRingOverflowsInsteadOfBlocking) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  std::vector<TableSpec> tables = testing::known_tables();
  tables[0].ring_rows = 64;
  WriterOptions o = testing::fast_options();
  o.flush_interval_s = 5.0;
  o.poll_interval_s = 5.0;  // the writer thread sleeps: nothing drains the ring meanwhile
  RunLogWriter writer(path, testing::known_header(), tables, o);
  const TableId signals = writer.table("signals");
  std::vector<double> row(writer.spec(signals).columns.size(), 1.0);
  const auto start = std::chrono::steady_clock::now();
  std::size_t accepted = 0;
  for (int i = 0; i < 1000; ++i) {
    row[0] = i * 1e-3;
    accepted += writer.push(signals, row) ? 1 : 0;
  }
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(elapsed_s, 0.1) << "push must never wait for the disk";
  EXPECT_EQ(accepted, 64U);
  EXPECT_EQ(writer.stats(signals).pushed, 64U);
  EXPECT_EQ(writer.stats(signals).dropped, 936U);
  writer.close();
  const RunLog log = read_run_log(path);
  EXPECT_EQ(log.table("signals").rows, 64U);
  EXPECT_EQ(log.table("signals").dropped_rows, 936U);
  EXPECT_THAT(log.warnings, ::testing::Contains(HasSubstr("dropped 936 rows")));
}

TEST(RunLogWriter, FlushedRowsAreReadableWhileTheLogIsOpen) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                      testing::fast_options());
  testing::push_known_rows(writer);
  writer.flush();
  EXPECT_EQ(writer.stats(writer.table("signals")).flushed, testing::kSignalRows);
  const RunLog log = read_run_log(path);
  EXPECT_FALSE(log.finished);
  EXPECT_FALSE(log.complete);
  EXPECT_EQ(log.table("signals").rows, testing::kSignalRows);
  EXPECT_EQ(log.table("events").texts("message").back(),
            testing::known_event_message(testing::kEventRows - 1));
  EXPECT_THAT(log.warnings, ::testing::Contains(HasSubstr("did not close the file")));
  writer.close();
  EXPECT_TRUE(read_run_log(path).finished);
}

TEST(RunLogWriter, PeriodicFlushWritesRowsWithoutBeingAsked) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                      testing::fast_options());  // flush every 0.2 s
  const TableId control = writer.table("control");
  std::vector<double> row(writer.spec(control).columns.size(), 0.5);
  for (int i = 0; i < 7; ++i) {
    row[0] = i * 0.1;
    ASSERT_TRUE(writer.push(control, row));
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (writer.stats(control).flushed < 7 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(writer.stats(control).flushed, 7U);
  EXPECT_EQ(read_run_log(path).table("control").rows, 7U);
  writer.close();
}

TEST(RunLogWriter, TakesEventsFromSeveralThreadsWithoutMixingRows) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  {
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                        testing::fast_options());
    const TableId events = writer.table("events");
    const std::size_t columns = writer.spec(events).columns.size();
    auto producer = [&](int who) {
      std::vector<double> row(columns, static_cast<double>(who));
      const std::string type = who == 1 ? "from_one" : "from_two";
      for (int i = 0; i < 500; ++i) {
        row[0] = 0.0;  // time constant: order across threads is free
        row[7] = static_cast<double>(who);
        const std::string_view texts[] = {type, type};
        while (!writer.push(events, row, texts)) std::this_thread::yield();
      }
    };
    std::thread a(producer, 1);
    std::thread b(producer, 2);
    a.join();
    b.join();
    writer.close();
  }
  const RunLog log = read_run_log(path);
  const TableData& events = log.table("events");
  ASSERT_EQ(events.rows, 1000U);
  std::size_t ones = 0;
  for (std::size_t i = 0; i < events.rows; ++i) {
    const double who = events.values("value")[i];
    const std::string expected = who == 1.0 ? "from_one" : "from_two";
    ASSERT_EQ(events.texts("type")[i], expected) << "row " << i;
    ASSERT_EQ(events.texts("message")[i], expected) << "row " << i;
    ASSERT_EQ(events.values("tooth")[i], who) << "row " << i;
    ones += who == 1.0 ? 1 : 0;
  }
  EXPECT_EQ(ones, 500U);
}

TEST(RunLogWriter, DestroyedWithoutCloseLeavesAnIncompleteButFinishedFile) {
  TempDir dir;
  const auto path = dir.file("run.h5");
  {
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                        testing::fast_options());
    testing::push_known_rows(writer);
  }
  const RunLog log = read_run_log(path);
  EXPECT_TRUE(log.finished);
  EXPECT_FALSE(log.complete);
  EXPECT_EQ(log.stop_reason, "run log writer destroyed before close()");
  EXPECT_EQ(log.table("signals").rows, testing::kSignalRows);
}

TEST(RunLogWriter, ValidatesSpecsNamingTheField) {
  TempDir dir;
  auto attempt = [&](std::vector<TableSpec> tables) -> std::string {
    try {
      RunLogWriter writer(dir.file("bad.h5"), testing::known_header(), std::move(tables),
                          testing::fast_options());
      writer.close();
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  std::vector<TableSpec> t = testing::known_tables();
  t[0].columns.push_back({"force_x", "N"});
  EXPECT_THAT(attempt(t), HasSubstr("duplicate column name 'force_x'"));
  t = testing::known_tables();
  t[1].columns[2].unit.clear();
  EXPECT_THAT(attempt(t), HasSubstr("TableSpec 'control': columns[2]: unit is empty"));
  t = testing::known_tables();
  t[2].text_columns[1].max_bytes = 0;
  EXPECT_THAT(attempt(t), HasSubstr("text_columns[1]: max_bytes = 0"));
  t = testing::known_tables();
  t[3].name = "bl/ocks";
  EXPECT_THAT(attempt(t), HasSubstr("name 'bl/ocks'"));
  t = testing::known_tables();
  t.push_back(t[0]);
  EXPECT_THAT(attempt(t), HasSubstr("duplicate table name 'signals'"));
  t = testing::known_tables();
  t[0].ring_rows = 1;
  EXPECT_THAT(attempt(t), HasSubstr("ring_rows"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("bad.h5")));

  RunHeader h = testing::known_header();
  h.profile_sha256 = "xyz";
  EXPECT_THROW(RunLogWriter(dir.file("bad.h5"), h, testing::known_tables()), InputError);
  WriterOptions o;
  o.flush_interval_s = 0.0;
  try {
    RunLogWriter writer(dir.file("bad.h5"), testing::known_header(), testing::known_tables(), o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("WriterOptions::flush_interval_s"));
  }
  EXPECT_THROW(RunLogWriter(dir.file("no/such/dir/run.h5"), testing::known_header(),
                            testing::known_tables()),
               IoError);
}

}  // namespace
}  // namespace drivecal::runlog
