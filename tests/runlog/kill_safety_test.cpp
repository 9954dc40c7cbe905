// A monitor killed with SIGKILL leaves a readable run log (issue 5 §1 "logging stage", design
// note H4): a child process writes signals at 1 kHz in real time with the default flush interval
// (1 s); the parent kills it 2.5 s after its first row. read_run_log() and h5py (swmr=True) read
// the file; it holds every row up to the last flush (at least 1.2 s of rows: flushes at 1 s and
// 2 s, minus scheduling slack), no row it did not push, and is marked unfinished.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/run_log_writer.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

constexpr double kRateHz = 1000.0;
constexpr double kKillAfterS = 2.5;

[[noreturn]] void child(const std::filesystem::path& path, int ready_fd) {
  try {
    WriterOptions o;  // defaults: flush every second, fsync
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(), o);
    const TableId signals = writer.table("signals");
    std::vector<double> row(writer.spec(signals).columns.size(), 0.0);
    const char go = 'g';
    if (::write(ready_fd, &go, 1) != 1) ::_exit(3);
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0;; ++i) {
      row[0] = static_cast<double>(i) / kRateHz;
      row[1] = 10.0 + static_cast<double>(i / 1000);
      row[3] = static_cast<double>(i) * 0.25;
      (void)writer.push(signals, row);
      std::this_thread::sleep_until(start + std::chrono::microseconds((i + 1) * 1000));
    }
  } catch (...) {
    ::_exit(2);
  }
}

TEST(RunLogKillSafety, AKilledWriterLeavesAReadableFileUpToItsLastFlush) {
  testing::TempDir dir;
  const auto path = dir.file("killed.h5");
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(fds[0]);
    child(path, fds[1]);
  }
  ::close(fds[1]);
  char go = 0;
  ASSERT_EQ(::read(fds[0], &go, 1), 1);
  ::close(fds[0]);
  std::this_thread::sleep_for(std::chrono::duration<double>(kKillAfterS));
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));

  const RunLog log = read_run_log(path);
  EXPECT_FALSE(log.finished);
  EXPECT_FALSE(log.complete);
  EXPECT_FALSE(log.warnings.empty());
  const TableData& signals = log.table("signals");
  const double kept_s = static_cast<double>(signals.rows) / kRateHz;
  EXPECT_GE(kept_s, 1.2) << signals.rows << " rows kept";
  EXPECT_LE(kept_s, kKillAfterS + 0.05);
  for (std::size_t i = 0; i < signals.rows; ++i) {
    ASSERT_EQ(signals.values("time")[i], static_cast<double>(i) / kRateHz) << "row " << i;
    ASSERT_EQ(signals.values("x")[i], static_cast<double>(i) * 0.25) << "row " << i;
  }
  std::cout << "[          ] killed after " << kKillAfterS << " s: " << signals.rows << " rows ("
            << kept_s << " s) kept\n";

  std::string output;
  EXPECT_EQ(testing::run_python("check_run_log.py",
                                {path.string(), "--swmr", "--min-rows", "signals=1200"}, output),
            0)
      << output;
  EXPECT_THAT(output, ::testing::HasSubstr("OK"));
}

}  // namespace
}  // namespace drivecal::runlog
