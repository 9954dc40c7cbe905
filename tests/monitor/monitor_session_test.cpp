// The session's threads and fail-safe (docs/monitor.md, "Pipeline", "Fail safe") against simulated
// links: the program runs to its end with the override written at 10 Hz; when the scope stream
// drops, override writes stop, the loss is reported within 100 ms, the stream reconnects and the
// run resumes; a failing override link is reported and reconnected; nothing crashes.

#include "drivecal/monitor/monitor_session.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>

#include "drivecal/core/error.hpp"
#include "monitor_fixture.hpp"
#include "synthetic_process.hpp"

namespace drivecal::monitor {
namespace {

using Clock = std::chrono::steady_clock;
using testing::synthetic_process;
using testing::synthetic_sample;
using testing::three_axis_profile;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A machine that streams the synthetic process in real time (32 samples every 3.2 ms), with an
// outage of the stream between outage_from_s and outage_to_s (wall clock since open()).
class FakeScope final : public ScopeSource {
 public:
  FakeScope(const process::ProcessData& data, const profile::Profile& profile)
      : data_(data), profile_(profile) {}
  void open() override {
    const double now = since(t0_);
    if (opened_ && now >= outage_from_s && now < outage_to_s) throw IoError("refused", "fake");
    if (!opened_) t0_ = Clock::now();
    opened_ = true;
    ++opens;
  }
  std::size_t next(std::span<RawSample> out, std::uint64_t& lost) override {
    lost = 0;
    const double now = since(t0_);
    if (now >= outage_from_s && now < outage_to_s) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the block deadline
      throw TimeoutError("no block", "fake scope");
    }
    // Real-time pacing by the wall clock.
    const double due = static_cast<double>(index_ + 32) * 1e-4;
    if (due > now) std::this_thread::sleep_for(std::chrono::duration<double>(due - now));
    if (now > outage_to_s && !skipped_) {  // the samples of the outage are gone
      skipped_ = true;
      index_ = static_cast<std::uint64_t>(now * 1e4);
    }
    for (std::size_t k = 0; k < 32 && k < out.size(); ++k) {
      out[k] =
          synthetic_sample(data_, static_cast<double>(index_ + k) * 1e-4 * speedup, 1.0, profile_);
    }
    index_ += 32;
    return 32;
  }
  void close() noexcept override {}
  double sample_rate_hz() const noexcept override { return 1e4; }
  // When the stream first opened: the outage times count from here.
  Clock::time_point first_open() const noexcept { return t0_; }
  bool has(MonitorSignal s) const noexcept override { return s == MonitorSignal::kSpindleAngle; }

  double outage_from_s = 1e9, outage_to_s = 1e9;
  double speedup = 1.0;  // the machine runs the process this much faster than nominal
  std::atomic<int> opens{0};

 private:
  const process::ProcessData& data_;
  const profile::Profile& profile_;
  Clock::time_point t0_ = Clock::now();
  std::uint64_t index_ = 0;
  bool opened_ = false, skipped_ = false;
};

// The control: the program runs from the first poll for run_s (wall clock); overrides written
// are recorded with their time.
class FakeControl final : public ControlLink {
 public:
  void connect() override {
    if (fail_connect.load()) throw IoError("refused", "fake control");
    connected_ = true;
  }
  bool connected() const noexcept override { return connected_; }
  void write_feed_override(double fraction) override {
    if (fail_writes.load()) {
      connected_ = false;
      throw IoError("connection reset", "fake control");
    }
    std::lock_guard<std::mutex> lock(mutex);
    writes.emplace_back(since(t0), fraction);
  }
  double effective_feed_override() override { return 1.0; }
  ProgramState program_state() override {
    if (!started_) {
      started_ = true;
      start_ = Clock::now();
    }
    return since(start_) < run_s ? ProgramState::kRunning : ProgramState::kFinished;
  }
  void nc_stop() override { ++stops; }
  void disconnect() noexcept override { connected_ = false; }

  double run_s = 1.5;
  std::atomic<bool> fail_writes{false}, fail_connect{false};
  std::atomic<int> stops{0};
  std::mutex mutex;
  std::vector<std::pair<double, double>> writes;
  Clock::time_point t0 = Clock::now();

 private:
  bool connected_ = false, started_ = false;
  Clock::time_point start_ = Clock::now();
};

SessionOptions session_options() {
  SessionOptions o;
  o.processor.chatter_enabled = false;
  o.start_timeout_s = 5.0;
  o.max_duration_s = 20.0;
  return o;
}

TEST(MonitorSession, RunsTheProgramToItsEndWritingTheOverrideAtTenHertz) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  FakeScope scope(data, profile);
  scope.speedup = 4.0;  // reach the cut (N30) within the run
  FakeControl control;
  control.run_s = 2.0;
  MonitorSession session(profile, data, session_options(), scope, control);
  std::vector<StatusLine> status;
  session.on_status([&](const StatusLine& s) { status.push_back(s); });
  const SessionSummary s = session.run();
  EXPECT_EQ(s.stop_reason, "program finished");
  EXPECT_EQ(s.final_state, ProgramState::kFinished);
  EXPECT_TRUE(s.program_started);
  EXPECT_NEAR(s.machining_time_s, 2.0, 0.3);
  EXPECT_GT(s.samples, 15000u);
  // 10 Hz over 2 s.
  EXPECT_GE(s.overrides.writes, 15u);
  EXPECT_LE(s.overrides.writes, 22u);
  EXPECT_EQ(s.link.scope_losses, 0u);
  EXPECT_EQ(s.link.ring_dropped, 0u);
  EXPECT_GT(s.processor.located, s.samples * 9 / 10);
  EXPECT_GE(status.size(), 4u);
  EXPECT_GT(s.timing.per_sample_cpu_us, 0.0);
  EXPECT_GT(s.timing.block_latency_max_ms, 0.0);
  EXPECT_LT(s.timing.block_latency_p50_ms, 20.0);
  // Consecutive writes ≤ 0.25 s apart: well inside the PLC's 500 ms watchdog.
  for (std::size_t i = 1; i < control.writes.size(); ++i) {
    EXPECT_LT(control.writes[i].first - control.writes[i - 1].first, 0.25) << i;
  }
}

TEST(MonitorSession, StopsWritingReportsWithinAHundredMillisecondsAndResumesAfterAScopeOutage) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  FakeScope scope(data, profile);
  scope.outage_from_s = 0.8;
  scope.outage_to_s = 1.4;
  FakeControl control;
  control.run_s = 2.5;
  MonitorSession session(profile, data, session_options(), scope, control);
  std::vector<std::pair<double, std::string>> messages;
  const auto t0 = Clock::now();
  session.on_message([&](const std::string& m) { messages.emplace_back(since(t0), m); });
  const SessionSummary s = session.run();
  EXPECT_EQ(s.stop_reason, "program finished");
  EXPECT_EQ(s.link.scope_losses, 1u);
  EXPECT_GE(s.link.reconnects, 1u);
  EXPECT_LE(s.link.longest_report_delay_s, 0.1);
  EXPECT_GT(s.link.longest_outage_s, 0.4);
  EXPECT_LT(s.link.longest_outage_s, 0.9);
  int lost = 0, restored = 0;
  for (const auto& e : s.events) {
    lost += e.kind == MonitorEventKind::kLinkLost;
    restored += e.kind == MonitorEventKind::kLinkRestored;
  }
  EXPECT_EQ(lost, 1);
  EXPECT_EQ(restored, 1);
  // No override was written while the stream was down (a margin for the detection time). The
  // writes are timed from the control's creation, the outage from the stream's first open (later
  // by the session's start-up, which a loaded machine stretches).
  std::lock_guard<std::mutex> lock(control.mutex);
  const double opened_s = std::chrono::duration<double>(scope.first_open() - control.t0).count();
  int during = 0, after = 0;
  for (const auto& [t, v] : control.writes) {
    if (t > opened_s + 0.8 + 0.12 && t < opened_s + 1.4) ++during;
    if (t > opened_s + 1.6) ++after;
  }
  EXPECT_EQ(during, 0);
  EXPECT_GT(after, 3);  // resumed
  EXPECT_GE(s.processor.gaps, 1u);
  bool reported = false;
  for (const auto& [t, m] : messages) reported = reported || m.find("scope link lost") == 0;
  EXPECT_TRUE(reported);
}

TEST(MonitorSession, ReconnectsAFailingOverrideLinkWithoutCrashing) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  FakeScope scope(data, profile);
  FakeControl control;
  control.run_s = 2.5;
  std::thread breaker([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    control.fail_connect = true;
    control.fail_writes = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    control.fail_connect = false;
    control.fail_writes = false;
  });
  MonitorSession session(profile, data, session_options(), scope, control);
  const SessionSummary s = session.run();
  breaker.join();
  EXPECT_EQ(s.stop_reason, "program finished");
  EXPECT_GE(s.link.override_losses, 1u);
  EXPECT_GE(s.link.reconnects, 1u);
  std::lock_guard<std::mutex> lock(control.mutex);
  int after = 0;
  for (const auto& [t, v] : control.writes) after += t > 1.5;
  EXPECT_GT(after, 3);
}

TEST(MonitorSession, EndsWhenAskedToStop) {
  const auto profile = three_axis_profile();
  const auto data = synthetic_process();
  FakeScope scope(data, profile);
  FakeControl control;
  control.run_s = 100.0;
  std::atomic<bool> stop{false};
  auto o = session_options();
  o.stop_request = &stop;
  MonitorSession session(profile, data, o, scope, control);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    stop = true;
  });
  const SessionSummary s = session.run();
  stopper.join();
  EXPECT_EQ(s.stop_reason, "interrupted by the user");
  EXPECT_LT(s.wall_time_s, 2.0);
}

}  // namespace
}  // namespace drivecal::monitor
