#pragma once
// One monitored run (docs/monitor.md, "Pipeline"): the threads of issue 5 §1 around a
// SampleProcessor, from the program's start to its end.
//
//   receiver thread   ScopeSource::next() → RawSample → SPSC ring (never blocks on the consumer)
//   processing thread ring → SampleProcessor::process() per sample (no allocation)
//   control stage     the calling thread: every 2 ms the link health; on every new ControlWindow
//                     (10 Hz of scope time) afc::FeedController on it and the lookahead,
//                     the override written through the ControlLink, reactions to events,
//                     /control and /blocks rows, the status line
//   logging           runlog::RunLogWriter's own thread (rows pushed by the stages above)
//
// Fail-safe: when no scope sample arrived for link_timeout_s, or a write fails, the control stage
// stops writing the override (the control's watchdog returns it to 100 % after 500 ms), reports
// the loss at once (event + status), and both links reconnect every reconnect_interval_s; the
// run resumes where the machine is (the tracker finds it again by block and position).

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/afc/feed_controller.hpp"
#include "drivecal/afc/limits.hpp"
#include "drivecal/monitor/control_links.hpp"
#include "drivecal/monitor/monitor_event.hpp"
#include "drivecal/monitor/sample_processor.hpp"
#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/run_log_writer.hpp"

namespace drivecal::monitor {

struct SessionOptions {
  SampleProcessorOptions processor;
  afc::LimitsTable limits;                // per tool (LIMITS.json); defaults when empty
  afc::FeedControllerOptions controller;  // period_s is processor.control_period_s
  // Write the override (adaptive feed control). false: monitor only (nothing is written; the
  // reactions that need the override, feed hold, are then logged only).
  bool control_enabled = true;
  double link_timeout_s = 0.05;        // no sample for this long: the link is lost
  double reconnect_interval_s = 0.25;  // between reconnection attempts
  // The control stage's health check, at least this often (it looks for new control windows,
  // and checks the link with them, every 2 ms).
  double health_period_s = 0.02;
  double status_period_s = 0.25;  // status line callback
  // After a feed hold, stop the program after this long (local virtual-tnc's simulated
  // operator; a person at a real machine decides). < 0: never.
  double feed_hold_stop_after_s = 2.0;
  double max_duration_s = 0.0;    // wall clock; 0: none
  double start_timeout_s = 30.0;  // the program must start within this long (wall clock)
  std::size_t sample_ring = std::size_t{1} << 17;  // 13 s at 10 kHz
  std::atomic<bool>* stop_request = nullptr;       // set (e.g. by SIGINT) to end the run

  void validate() const;
};

// The one-line status (docs/monitor.md, "Status line").
struct StatusLine {
  double t_s = 0.0;
  std::int64_t block_number = 0;
  int tool = 0;
  double load_percent = 0.0;  // measured / reference (NaN: no reference)
  double override_percent = 100.0;
  afc::ControlMode mode = afc::ControlMode::kInactive;
  int alarms = 0;  // detections of the virtual-model detectors so far
  bool link_ok = true;
  ProgramState program = ProgramState::kIdle;
  std::string text() const;  // "t 12.3 s  N60  T1  load  87 %  override 112 %  control  alarms 0"
};

struct OverrideStats {
  std::uint64_t steps = 0;           // control steps
  std::uint64_t writes = 0;          // overrides written
  std::uint64_t writes_skipped = 0;  // steps without a write (link lost, stale data)
  double min_written = 1.0, max_written = 1.0, mean_written = 1.0;
  double min_in_material = 1.0, max_in_material = 1.0, mean_in_material = 1.0;
  std::uint64_t material_steps = 0;
  std::array<std::uint64_t, 7> mode_steps{};  // per afc::ControlMode
  std::uint64_t operator_yield_steps = 0;
};

struct LinkStats {
  std::uint64_t scope_losses = 0;
  std::uint64_t override_losses = 0;
  std::uint64_t reconnects = 0;
  double longest_outage_s = 0.0;
  double longest_report_delay_s = 0.0;  // last sample → loss reported (target ≤ 0.1 s)
  std::uint64_t lost_samples = 0;       // the control's counter (blocks missing)
  std::uint64_t ring_dropped = 0;       // samples dropped because processing fell behind
};

struct TimingStats {
  // Processing thread CPU time per sample (includes its 1 ms polling of the ring).
  double per_sample_cpu_us = 0.0;
  // Wall time spent inside SampleProcessor::process() per sample (the per-sample cost; on a
  // loaded machine it includes time the thread waited for a core).
  double per_sample_wall_us = 0.0;
  double block_latency_p50_ms = 0.0;  // block received → its last sample processed
  double block_latency_max_ms = 0.0;
  double decision_latency_p50_ms = 0.0;  // newest processed sample → override written
  double decision_latency_max_ms = 0.0;
  std::uint64_t blocks = 0;
};

struct SessionSummary {
  bool program_started = false;
  ProgramState final_state = ProgramState::kIdle;
  std::string stop_reason;
  double program_start_t_s = 0.0;  // scope time of the first sample with the program running
  double program_end_t_s = 0.0;
  double machining_time_s = 0.0;  // end − start
  double wall_time_s = 0.0;
  std::uint64_t samples = 0;
  std::vector<MonitorEvent> events;
  OverrideStats overrides;
  LinkStats link;
  TimingStats timing;
  ProcessorStats processor;
  // Each tool's wear state at the end (lib/detect WearTracker, in order of appearance).
  std::vector<detect::ToolWearState> wear;
  ValidationStats validation;
  bool has_dynamometer = false;
  bool has_cutting_torque = false;
  bool has_spindle_angle = false;
  bool has_spindle_torque = false;
  double estimate_delay_s = 0.0;
  std::vector<runlog::BlockSummary> blocks;
  // Scope time of the first sample in each program block (by block index; NaN: not reached),
  // from SampleProcessor::block_first_seen_t_s().
  std::vector<double> block_first_seen;
};

class MonitorSession {
 public:
  // `log` may be null (no run log). Builds the processor (InputError naming the field).
  MonitorSession(const profile::Profile& profile, const process::ProcessData& data,
                 const SessionOptions& options, ScopeSource& scope, ControlLink& control,
                 runlog::RunLogWriter* log = nullptr,
                 const std::string& profile_source = "profile");
  ~MonitorSession();

  // Status line callback (control stage thread), every status_period_s.
  void on_status(std::function<void(const StatusLine&)> callback) {
    status_cb_ = std::move(callback);
  }
  // Message callback (link lost/restored, reactions, detections): one line each.
  void on_message(std::function<void(const std::string&)> callback) {
    message_cb_ = std::move(callback);
  }
  // Called once the links are up and the stream runs, before waiting for the program start
  // (e.g. the local mode's simulated operator presses cycle start here).
  void on_ready(std::function<void()> callback) { ready_cb_ = std::move(callback); }

  // Runs until the program ends (or stop_request / max_duration). Throws only for set-up errors
  // before the run (first connection refused, bad scope layout); everything after is reported.
  SessionSummary run();

  const SampleProcessor& processor() const noexcept { return processor_; }
  // Scope time of the newest sample received (any thread).
  double latest_scope_t_s() const noexcept;

 private:
  struct Shared;
  void receiver_loop();
  void processing_loop();
  void control_step(double now_s, SessionSummary& summary);
  // Latches the written override at 0 from now on (feed hold, and after an NC stop: a real control
  // has no NC-stop telegram, its PLC sees a held 0 rather than one 0 the next period overwrites).
  void hold_feed(double now_s) noexcept;
  void handle_event(const MonitorEvent& e, SessionSummary& summary, double now_s);
  void log_control_event(const MonitorEvent& e) noexcept;
  void message(const std::string& text);
  void select_tool(int tool);

  const process::ProcessData* data_;
  SessionOptions options_;
  ScopeSource* scope_;
  ControlLink* control_;
  runlog::RunLogWriter* log_;
  SampleProcessor processor_;
  afc::FeedController controller_;
  process::ProcessLocator lookahead_locator_;
  std::vector<afc::VirtualLoad> upcoming_;
  // Per virtual state: within the controller's corner span after a programmed direction change
  // (afc::VirtualLoad::corner), from the states' path_direction at set-up.
  std::vector<std::uint8_t> corner_;
  runlog::BlockSummarizer blocks_;
  std::unique_ptr<Shared> shared_;
  std::function<void(const StatusLine&)> status_cb_;
  std::function<void(const std::string&)> message_cb_;
  std::function<void()> ready_cb_;
  // Control stage state.
  int tool_ = -1;
  afc::ToolLimits tool_limits_;
  double reference_ = 0.0;
  std::uint64_t last_window_ = 0;
  double effective_override_ = 1.0;
  double last_written_ = 1.0;
  bool feed_hold_ = false;
  double feed_hold_since_s_ = 0.0;
  bool nc_stop_sent_ = false;
  afc::ControlOutput last_output_;
  ControlWindow last_window_data_;
  double sum_written_ = 0.0, sum_material_ = 0.0;
  std::vector<double> decision_latency_ms_;
  runlog::TableId control_table_ = 0, events_table_ = 0, blocks_table_ = 0;
  std::vector<double> control_row_, event_row_;
};

}  // namespace drivecal::monitor
