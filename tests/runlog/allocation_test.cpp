// push() from the real-time side allocates nothing (issue 5 §1): the replaced operator new of
// tests/support counts every C++ heap allocation of the process while 3000 signal rows, 30
// control rows and 5 events (with texts) are pushed. The writer thread is kept asleep meanwhile
// (long poll interval) so that only the pushing thread runs; the positive control shows that the
// counter counts.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/run_log_writer.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

template <class F>
long count_allocations(F&& f) {
  test::g_allocations = 0;
  test::g_count_allocations = true;
  f();
  test::g_count_allocations = false;
  return test::g_allocations.load();
}

TEST(RunLogAllocation, CounterCountsAnAllocation) {
  std::vector<int>* volatile escaped = nullptr;
  const long n = count_allocations([&] { escaped = new std::vector<int>(100); });
  delete escaped;
  EXPECT_GE(n, 2);
}

TEST(RunLogAllocation, PushAllocatesNothing) {
  testing::TempDir dir;
  const auto path = dir.file("run.h5");
  WriterOptions o = testing::fast_options();
  o.flush_interval_s = 30.0;
  o.poll_interval_s = 30.0;
  RunLogWriter writer(path, testing::known_header(), testing::known_tables(), o);
  const TableId signals = writer.table("signals");
  const TableId control = writer.table("control");
  const TableId events = writer.table("events");
  // Rows and texts prepared outside the counted section, as the monitor preallocates them.
  std::vector<double> signal_row(writer.spec(signals).columns.size());
  std::vector<double> control_row(writer.spec(control).columns.size());
  std::vector<double> event_row(writer.spec(events).columns.size());
  const std::string type = "tooth_breakage";
  const std::string message(500, 'x');  // longer than the column: cut, not copied to the heap
  std::size_t accepted = 0;
  const long allocations = count_allocations([&] {
    for (std::size_t i = 0; i < testing::kSignalRows; ++i) {
      signal_row[0] = static_cast<double>(i) * 1e-3;
      accepted += writer.push(signals, signal_row) ? 1 : 0;
      if (i % 100 == 0) {
        control_row[0] = static_cast<double>(i) * 1e-3;
        accepted += writer.push(control, control_row) ? 1 : 0;
      }
      if (i % 600 == 0) {
        event_row[0] = static_cast<double>(i) * 1e-3;
        const std::string_view texts[] = {type, message};
        accepted += writer.push(events, event_row, texts) ? 1 : 0;
      }
    }
    (void)writer.stats(signals);
    (void)writer.dropped_rows();
  });
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(accepted, testing::kSignalRows + 30 + 5);
  writer.close();
  const RunLog log = read_run_log(path);
  EXPECT_EQ(log.table("signals").rows, testing::kSignalRows);
  EXPECT_EQ(log.table("events").texts("message").at(0), std::string(200, 'x'));
}

}  // namespace
}  // namespace drivecal::runlog
