#include "drivecal/monitor/monitor_session.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/standard_tables.hpp"

namespace drivecal::monitor {
namespace {

using Clock = std::chrono::steady_clock;

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}
double ns_to_s(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }

double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Blocks received (for the latency of block arrival → processed).
struct BlockStamp {
  std::uint64_t end_index = 0;  // samples pushed after this block
  std::int64_t received_ns = 0;
};

constexpr std::size_t kLatencyKeep = std::size_t{1} << 16;
// The control stage looks for a new control window this often (wall clock): the override is
// written at most this long after the window closed.
constexpr double kWindowPoll_s = 0.002;
// Without new control windows the control stage steps every this many control periods.
constexpr double kNoWindowPeriods = 1.5;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

runlog::LoadQuantity load_quantity(afc::ControlledQuantity q) {
  return q == afc::ControlledQuantity::kSpindleTorque ? runlog::LoadQuantity::spindle_torque
                                                      : runlog::LoadQuantity::resultant_force;
}

}  // namespace

void SessionOptions::validate() const {
  processor.validate("monitor options");
  limits.validate("limits");
  controller.validate();
  if (!(link_timeout_s >= 0.005 && link_timeout_s <= 5.0)) {
    throw InputError("must be in [0.005, 5] s", "session options.link_timeout_s");
  }
  if (!(reconnect_interval_s >= 0.01 && reconnect_interval_s <= 60.0)) {
    throw InputError("must be in [0.01, 60] s", "session options.reconnect_interval_s");
  }
  if (!(health_period_s >= 0.001 && health_period_s <= processor.control_period_s)) {
    throw InputError("must be in [0.001 s, control period]", "session options.health_period_s");
  }
  if (!(max_duration_s >= 0.0)) throw InputError("must be >= 0", "session options.max_duration_s");
  if (sample_ring < 1024) throw InputError("must be >= 1024", "session options.sample_ring");
}

std::string StatusLine::text() const {
  char line[200];
  char load[16];
  if (std::isfinite(load_percent)) {
    std::snprintf(load, sizeof load, "%4.0f %%", load_percent);
  } else {
    std::snprintf(load, sizeof load, "   - ");
  }
  std::snprintf(line, sizeof line,
                "t %7.1f s  N%-6lld T%-2d load %s  override %3.0f %%  %-8s alarms %d%s  [%s]", t_s,
                static_cast<long long>(block_number), tool, load, override_percent,
                std::string(afc::to_string(mode)).c_str(), alarms, link_ok ? "" : "  LINK LOST",
                to_string(program));
  return line;
}

struct MonitorSession::Shared {
  explicit Shared(std::size_t ring_capacity)
      : ring(ring_capacity), stamps(ring_capacity / 16 + 64) {}
  SpscRing<RawSample> ring;
  SpscRing<BlockStamp> stamps;
  std::atomic<bool> stop{false};
  std::atomic<bool> receiver_done{false};
  std::atomic<bool> scope_up{false};
  std::atomic<std::int64_t> last_block_ns{0};
  std::atomic<std::uint64_t> scope_losses{0}, reconnects{0}, lost_samples{0}, blocks{0};
  std::atomic<std::int64_t> processed_ns{0};
  std::atomic<std::uint64_t> processed{0};
  std::atomic<double> last_t_s{0.0};
  std::mutex error_mutex;
  std::string scope_error;
  // Processing thread results (read after join).
  double cpu_s = 0.0, busy_wall_s = 0.0;
  std::vector<double> block_latency_ms;
  double block_latency_max_ms = 0.0;
};

MonitorSession::MonitorSession(const profile::Profile& profile, const process::ProcessData& data,
                               const SessionOptions& options, ScopeSource& scope,
                               ControlLink& control, runlog::RunLogWriter* log,
                               const std::string& profile_source)
    : data_(&data),
      options_((options.validate(), options)),
      scope_(&scope),
      control_(&control),
      log_(log),
      processor_(profile, data, options.processor, log, profile_source),
      controller_(options.controller),
      lookahead_locator_(data),
      shared_(std::make_unique<Shared>(options.sample_ring)) {
  // Longest lookahead: the horizon at the highest override any tool may use, in states.
  const double horizon_s = options_.controller.horizon_s(1.5);
  const auto states =
      static_cast<std::size_t>(std::ceil(horizon_s / std::max(data.header.state_period_s, 1e-6))) +
      4;
  upcoming_.resize(std::min<std::size_t>(states, 100000));
  // Corners: a state whose path direction differs by more than corner_angle_deg from that of a
  // state up to corner_span_s (nominal) before it. Standstill states (direction 0) are skipped.
  {
    const auto& st = data.states;
    const auto& o = options_.controller;
    const double cos_corner = std::cos(o.corner_angle_deg * std::acos(-1.0) / 180.0);
    corner_.assign(st.size(), 0);
    std::size_t last_moving = st.size();  // the latest state with a direction before i
    for (std::size_t i = 0; i < st.size(); ++i) {
      const Eigen::Vector3d& d = st.path_direction[i];
      if (d.squaredNorm() < 0.25) continue;
      if (last_moving < st.size()) {
        const Eigen::Vector3d& before = st.path_direction[last_moving];
        if (d.dot(before) < cos_corner * d.norm() * before.norm()) {
          for (std::size_t j = i;
               j < st.size() && st.t_nominal_s[j] - st.t_nominal_s[i] <= o.corner_span_s; ++j) {
            corner_[j] = 1;
          }
        }
      }
      last_moving = i;
    }
  }
  shared_->block_latency_ms.reserve(kLatencyKeep);
  decision_latency_ms_.reserve(kLatencyKeep);
  if (log_ != nullptr) {
    control_table_ = log_->table(runlog::kControlTable);
    events_table_ = log_->table(runlog::kEventsTable);
    blocks_table_ = log_->table(runlog::kBlocksTable);
    control_row_.assign(log_->spec(control_table_).columns.size(), 0.0);
    event_row_.assign(log_->spec(events_table_).columns.size(), 0.0);
  }
}

MonitorSession::~MonitorSession() { shared_->stop = true; }

double MonitorSession::latest_scope_t_s() const noexcept { return shared_->last_t_s.load(); }

void MonitorSession::message(const std::string& text) {
  if (message_cb_) message_cb_(text);
}

void MonitorSession::receiver_loop() {
  Shared& sh = *shared_;
  const double rate_hz = scope_->sample_rate_hz();
  std::vector<RawSample> buffer(64);
  std::uint64_t index = 0;   // sample index on the time line (gaps included)
  std::uint64_t pushed = 0;  // samples handed to the ring (for the block latency)
  bool open = true;          // opened by run()
  bool gap = false;
  std::int64_t lost_since_ns = 0;
  while (!sh.stop.load()) {
    if (!open) {
      try {
        scope_->open();
        open = true;
        sh.reconnects.fetch_add(1);
        // The time the link was down continues the time line.
        index +=
            static_cast<std::uint64_t>(std::max(0.0, ns_to_s(now_ns() - lost_since_ns)) * rate_hz);
        gap = true;
        sh.last_block_ns.store(now_ns());
        sh.scope_up.store(true);
      } catch (const std::exception&) {
        std::this_thread::sleep_for(std::chrono::duration<double>(options_.reconnect_interval_s));
        continue;
      }
    }
    try {
      std::uint64_t lost = 0;
      const std::size_t n = scope_->next(buffer, lost);
      const std::int64_t received = now_ns();
      if (lost > 0) {
        sh.lost_samples.fetch_add(lost);
        index += lost;
        gap = true;
      }
      for (std::size_t k = 0; k < n; ++k) {
        RawSample& s = buffer[k];
        s.t_s = static_cast<double>(index) / rate_hz;
        s.after_gap = gap && k == 0;
        ++index;
        sh.ring.push(s);  // a full ring drops (counted): the receiver never waits
        ++pushed;
      }
      gap = false;
      sh.stamps.push(BlockStamp{pushed, received});
      sh.blocks.fetch_add(1);
      sh.last_block_ns.store(received);
      sh.last_t_s.store(static_cast<double>(index) / rate_hz);
    } catch (const std::exception& e) {
      sh.scope_up.store(false);
      sh.scope_losses.fetch_add(1);
      {
        std::lock_guard<std::mutex> lock(sh.error_mutex);
        sh.scope_error = e.what();
      }
      scope_->close();
      open = false;
      lost_since_ns = now_ns();
    }
  }
  scope_->close();
  sh.receiver_done.store(true);
}

void MonitorSession::processing_loop() {
  Shared& sh = *shared_;
  const double cpu0 = thread_cpu_s();
  double busy = 0.0;
  std::uint64_t count = 0;
  RawSample s;
  BlockStamp pending{};
  bool have_pending = false;
  while (true) {
    const auto t0 = Clock::now();
    int batch = 0;
    while (batch < 64 && sh.ring.pop(s)) {
      processor_.process(s);
      ++count;
      ++batch;
    }
    if (batch > 0) {
      const auto t1 = Clock::now();
      busy += std::chrono::duration<double>(t1 - t0).count();
      const std::int64_t done_ns = now_ns();
      sh.processed.store(count);
      sh.processed_ns.store(done_ns);
      // Blocks whose last sample is processed now.
      while (true) {
        if (!have_pending) have_pending = sh.stamps.pop(pending);
        if (!have_pending || pending.end_index > count + sh.ring.dropped()) break;
        const double ms = ns_to_s(done_ns - pending.received_ns) * 1e3;
        sh.block_latency_max_ms = std::max(sh.block_latency_max_ms, ms);
        if (sh.block_latency_ms.size() < kLatencyKeep) sh.block_latency_ms.push_back(ms);
        have_pending = false;
      }
      continue;
    }
    if (sh.receiver_done.load() && sh.ring.size() == 0) break;
    // Blocks arrive every 3.2 ms: a 1 ms poll adds at most 1 ms of latency and little CPU.
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  sh.cpu_s = thread_cpu_s() - cpu0;
  sh.busy_wall_s = busy;
}

void MonitorSession::select_tool(int tool) {
  tool_ = tool;
  tool_limits_ = options_.limits.for_tool(tool);
  const auto& st = data_->states;
  double max_load = 0.0;
  for (std::size_t i = 0; i < st.size(); ++i) {
    max_load = std::max(max_load, tool_limits_.quantity == afc::ControlledQuantity::kSpindleTorque
                                      ? st.mean_torque_Nm[i]
                                      : st.peak_resultant_N[i]);
  }
  reference_ = tool_limits_.resolved_reference(max_load);
  controller_.select_tool(tool_limits_, reference_);
  if (tool_limits_.quantity == afc::ControlledQuantity::kSpindleTorque &&
      !processor_.has_spindle_torque()) {
    message("tool T" + std::to_string(tool) +
            " is controlled on the spindle torque, but the monitor has no spindle torque "
            "(no spindle parameters): feedforward from the virtual model only");
  }
}

void MonitorSession::log_control_event(const MonitorEvent& e) noexcept {
  if (log_ == nullptr) return;
  const auto set = [&](std::string_view name, double v) {
    const std::size_t c = log_->spec(events_table_).column_index(name);
    if (c < event_row_.size()) event_row_[c] = v;
  };
  set("time", e.t_s);
  set("block", static_cast<double>(e.block_number));
  set("x", e.position_m.x() * 1e3);
  set("y", e.position_m.y() * 1e3);
  set("z", e.position_m.z() * 1e3);
  set("tool", e.tool);
  set("tooth", e.tooth);
  set("value", e.value);
  const std::string_view texts[] = {to_string(e.kind), to_string(e.source)};
  log_->push(events_table_, event_row_, texts);
}

void MonitorSession::handle_event(const MonitorEvent& e, SessionSummary& summary, double now_s) {
  summary.events.push_back(e);
  if (e.source != EventSource::kLink && e.source != EventSource::kController) blocks_.count_event();
  char line[240];
  std::snprintf(line, sizeof line, "%s %s at t %.3f s, block N%lld, tool T%d%s, value %.3g",
                e.source == EventSource::kBaseline ? "baseline:" : "event:", to_string(e.kind),
                e.t_s, static_cast<long long>(e.block_number), e.tool,
                e.tooth >= 0 ? (", tooth " + std::to_string(e.tooth)).c_str() : "", e.value);
  if (e.source != EventSource::kBaseline) message(line);
  if (e.source != EventSource::kVirtualModel) return;
  if (e.kind != MonitorEventKind::kToothBreakage && e.kind != MonitorEventKind::kTipLoss) return;
  const afc::Reaction reaction = options_.limits.for_tool(e.tool).breakage_reaction;
  MonitorEvent r = e;
  r.source = EventSource::kController;
  if (reaction == afc::Reaction::kFeedHold && !feed_hold_) {
    feed_hold_ = true;
    feed_hold_since_s_ = now_s;
    r.kind = MonitorEventKind::kFeedHold;
    summary.events.push_back(r);
    log_control_event(r);
    message("reaction: feed hold (override 0) after " + std::string(to_string(e.kind)));
  } else if (reaction == afc::Reaction::kNcStop && !nc_stop_sent_) {
    nc_stop_sent_ = true;
    hold_feed(now_s);
    r.kind = MonitorEventKind::kNcStop;
    summary.events.push_back(r);
    log_control_event(r);
    try {
      control_->nc_stop();
      message("reaction: NC stop after " + std::string(to_string(e.kind)));
    } catch (const std::exception& x) {
      message(std::string("reaction: NC stop failed: ") + x.what());
    }
  }
}

void MonitorSession::hold_feed(double now_s) noexcept {
  if (feed_hold_) return;
  feed_hold_ = true;
  feed_hold_since_s_ = now_s;
}

void MonitorSession::control_step(double now_s, SessionSummary& summary) {
  const ControlWindow w = processor_.latest_window();
  const bool fresh = w.sequence != last_window_;
  last_window_ = w.sequence;
  last_window_data_ = w;
  if (w.sequence == 0) return;
  if (w.tool != tool_) select_tool(w.tool);
  const auto& st = data_->states;
  const afc::ControlledQuantity q = tool_limits_.quantity;
  const auto virtual_load = [&](std::size_t i) {
    afc::VirtualLoad v = afc::make_virtual_load(q, st.t_nominal_s[i], st.engaged[i] != 0,
                                                st.peak_resultant_N[i], st.mean_resultant_N[i],
                                                st.resultant_gain_N_per_m[i], st.mean_torque_Nm[i],
                                                st.torque_gain_Nm_per_m[i], st.feed_per_tooth_m[i]);
    v.corner = corner_[i] != 0;
    return v;
  };
  std::size_t n = 0;
  if (w.located) {
    const double horizon_s = controller_.options().horizon_s(tool_limits_.max_override);
    const process::IndexRange r = lookahead_locator_.lookahead(w.state_index, horizon_s);
    for (std::size_t i = r.begin; i < r.end && n < upcoming_.size(); ++i) {
      upcoming_[n++] = virtual_load(i);
    }
  }
  afc::ControlInput in;
  in.t_s = w.t_s;
  in.upcoming = std::span<const afc::VirtualLoad>(upcoming_.data(), n);
  const bool torque = q == afc::ControlledQuantity::kSpindleTorque;
  // The feed override does not act on rapid moves (G0), and an axis accelerating at rapid rate
  // puts kN of inertial artefact into the estimate's revolution peaks (in air the window's load
  // is the raw peak): a window that ends in a rapid block is no measurement for the controller.
  const auto in_rapid = [&](std::size_t i) {
    return data_->blocks[st.block_index[i]].motion == process::MotionKind::kRapid;
  };
  const bool rapid =
      (w.located && in_rapid(w.state_index)) || (w.aligned_found && in_rapid(w.aligned_index));
  in.has_measurement =
      fresh && !rapid && w.aligned_found && (torque ? w.has_torque : w.has_resultant);
  in.measured_load = torque ? w.mean_torque_Nm : w.peak_resultant_N;
  if (w.aligned_found) in.measured_state = virtual_load(w.aligned_index);
  in.measured_feed_ratio = w.feed_ratio;
  in.effective_override = effective_override_;
  const afc::ControlOutput out = controller_.step(in);
  last_output_ = out;
  if (out.reaction != afc::Reaction::kNone) {
    MonitorEvent e;
    e.kind = out.stop_floor ? MonitorEventKind::kStopFloor : MonitorEventKind::kAfcOverload;
    e.source = EventSource::kController;
    e.t_s = w.t_s;
    e.block_number = w.block_number;
    e.tool = w.tool;
    e.value = out.override;
    e.threshold = tool_limits_.min_override;
    summary.events.push_back(e);
    log_control_event(e);
    message(std::string("controller: ") + to_string(e.kind) + " in block N" +
            std::to_string(w.block_number) + ", reaction " +
            std::string(afc::to_string(out.reaction)));
    if (!options_.control_enabled) {
      // Monitor only: the controller's reactions are logged, not carried out.
    } else if (out.reaction == afc::Reaction::kFeedHold && !feed_hold_) {
      feed_hold_ = true;
      feed_hold_since_s_ = now_s;
    } else if (out.reaction == afc::Reaction::kNcStop && !nc_stop_sent_) {
      nc_stop_sent_ = true;
      hold_feed(now_s);
      try {
        control_->nc_stop();
      } catch (const std::exception& x) {
        message(std::string("reaction: NC stop failed: ") + x.what());
      }
    }
  }
  if (out.mode == afc::ControlMode::kOperatorYield) ++summary.overrides.operator_yield_steps;
  const double value = feed_hold_ ? 0.0 : out.override;
  auto& o = summary.overrides;
  ++o.steps;
  o.mode_steps[static_cast<std::size_t>(out.mode)]++;
  if (options_.control_enabled) {
    try {
      control_->write_feed_override(value);
      last_written_ = value;
      ++o.writes;
      const std::int64_t processed_ns = shared_->processed_ns.load();
      const double ms = ns_to_s(now_ns() - processed_ns) * 1e3;
      if (decision_latency_ms_.size() < kLatencyKeep) decision_latency_ms_.push_back(ms);
      if (o.writes == 1) {
        o.min_written = o.max_written = value;
      }
      o.min_written = std::min(o.min_written, value);
      o.max_written = std::max(o.max_written, value);
      sum_written_ += value;
      o.mean_written = sum_written_ / static_cast<double>(o.writes);
      const bool material = out.mode == afc::ControlMode::kControl ||
                            out.mode == afc::ControlMode::kEntry ||
                            out.mode == afc::ControlMode::kOverload;
      if (material) {
        if (o.material_steps == 0) o.min_in_material = o.max_in_material = value;
        ++o.material_steps;
        o.min_in_material = std::min(o.min_in_material, value);
        o.max_in_material = std::max(o.max_in_material, value);
        sum_material_ += value;
        o.mean_in_material = sum_material_ / static_cast<double>(o.material_steps);
      }
    } catch (const std::exception& x) {
      ++o.writes_skipped;
      ++summary.link.override_losses;
      control_->disconnect();
      MonitorEvent e;
      e.kind = MonitorEventKind::kLinkLost;
      e.source = EventSource::kLink;
      e.t_s = w.t_s;
      e.block_number = w.block_number;
      e.value = 1.0;  // 1: override link
      summary.events.push_back(e);
      log_control_event(e);
      message(std::string("override link lost: ") + x.what() +
              " (the control's watchdog returns the override to 100 %)");
    }
  } else {
    ++o.writes_skipped;
  }
  // /control and /blocks.
  const double measured_force = w.has_resultant ? w.peak_resultant_N : std::nan("");
  const double measured_torque = w.has_torque ? w.mean_torque_Nm : std::nan("");
  const double virtual_force =
      w.aligned_found ? st.peak_resultant_N[w.aligned_index] : std::nan("");
  const double virtual_torque = w.aligned_found ? st.mean_torque_Nm[w.aligned_index] : std::nan("");
  if (log_ != nullptr) {
    const auto set = [&](std::string_view name, double v) {
      const std::size_t c = log_->spec(control_table_).column_index(name);
      if (c < control_row_.size()) control_row_[c] = v;
    };
    set("time", w.t_s);
    set("block", static_cast<double>(w.block_number));
    set("tool", w.tool);
    set("mode", static_cast<double>(static_cast<int>(out.mode)));
    set("quantity", torque ? 1.0 : 0.0);
    set("override_written", options_.control_enabled ? value : std::nan(""));
    set("override_effective", effective_override_);
    set("measured_force", measured_force);
    set("virtual_force", virtual_force);
    set("reference_force", torque ? std::nan("") : reference_);
    set("measured_torque", measured_torque);
    set("virtual_torque", virtual_torque);
    set("reference_torque", torque ? reference_ : std::nan(""));
    set("reaction", static_cast<double>(static_cast<int>(out.reaction)));
    log_->push(control_table_, control_row_);
  }
  runlog::BlockSample b;
  b.t_s = w.t_s;
  b.block = static_cast<long>(w.block_number);
  b.tool = w.tool;
  b.quantity = load_quantity(q);
  b.load = torque ? measured_torque : measured_force;
  b.virtual_load = torque ? virtual_torque : virtual_force;
  b.reference = reference_;
  b.override_fraction = effective_override_;
  b.engaged = w.aligned_found && st.engaged[w.aligned_index] != 0;
  if (auto finished = blocks_.observe(b)) {
    summary.blocks.push_back(*finished);
    if (log_ != nullptr) {
      std::array<double, runlog::kBlockRowValues> row{};
      runlog::block_row(*finished, row);
      log_->push(blocks_table_, row);
    }
  }
}

SessionSummary MonitorSession::run() {
  SessionSummary summary;
  Shared& sh = *shared_;
  const auto wall0 = Clock::now();
  const auto elapsed_s = [&] {
    return std::chrono::duration<double>(Clock::now() - wall0).count();
  };
  // Set-up: both links must come up once (errors here are the caller's).
  scope_->open();
  sh.scope_up = true;
  sh.last_block_ns = now_ns();
  summary.has_dynamometer = scope_->has(MonitorSignal::kDynamometerX);
  summary.has_cutting_torque = scope_->has(MonitorSignal::kCuttingTorque);
  summary.has_spindle_angle = scope_->has(MonitorSignal::kSpindleAngle);
  summary.has_spindle_torque = processor_.has_spindle_torque();
  summary.estimate_delay_s = processor_.estimate_delay_s();
  control_->connect();
  std::thread receiver([this] { receiver_loop(); });
  std::thread processing([this] { processing_loop(); });
  if (ready_cb_) {
    try {
      ready_cb_();
    } catch (...) {
      sh.stop = true;
      receiver.join();
      processing.join();
      throw;
    }
  }

  bool scope_ok = true;
  double scope_lost_at_s = 0.0;
  bool started = false;
  double next_control_s = 0.0, next_status_s = 0.0, next_reconnect_s = 0.0;
  std::string stop_reason;
  ProgramState state = ProgramState::kIdle;
  MonitorEvent event;
  std::uint64_t polled_window = 0;
  while (stop_reason.empty()) {
    std::this_thread::sleep_for(
        std::chrono::duration<double>(std::min(options_.health_period_s, kWindowPoll_s)));
    const double now_s = elapsed_s();
    if (options_.stop_request != nullptr && options_.stop_request->load()) {
      stop_reason = "interrupted by the user";
      break;
    }
    if (options_.max_duration_s > 0.0 && now_s > options_.max_duration_s) {
      stop_reason = "maximum duration reached";
      break;
    }
    // ---- link health ----
    const double since_block_s = ns_to_s(now_ns() - sh.last_block_ns.load());
    const bool ok_now = sh.scope_up.load() && since_block_s < options_.link_timeout_s;
    if (scope_ok && !ok_now) {
      scope_ok = false;
      scope_lost_at_s = now_s;
      summary.link.longest_report_delay_s =
          std::max(summary.link.longest_report_delay_s, since_block_s);
      MonitorEvent e;
      e.kind = MonitorEventKind::kLinkLost;
      e.source = EventSource::kLink;
      e.t_s = sh.last_t_s.load();
      e.block_number = last_window_data_.block_number;
      e.detail_s = since_block_s;
      summary.events.push_back(e);
      log_control_event(e);
      std::string why;
      {
        std::lock_guard<std::mutex> lock(sh.error_mutex);
        why = sh.scope_error;
      }
      char line[300];
      std::snprintf(line, sizeof line,
                    "scope link lost (no sample for %.0f ms%s%s): override writes stopped, "
                    "reconnecting",
                    since_block_s * 1e3, why.empty() ? "" : ": ", why.c_str());
      message(line);
    } else if (!scope_ok && ok_now) {
      scope_ok = true;
      const double outage = now_s - scope_lost_at_s;
      summary.link.longest_outage_s = std::max(summary.link.longest_outage_s, outage);
      MonitorEvent e;
      e.kind = MonitorEventKind::kLinkRestored;
      e.source = EventSource::kLink;
      e.t_s = sh.last_t_s.load();
      e.detail_s = outage;
      summary.events.push_back(e);
      log_control_event(e);
      char line[120];
      std::snprintf(line, sizeof line, "scope link restored after %.2f s: monitoring resumes",
                    outage);
      message(line);
    }
    // The control stage steps on every control window the processing stage publishes: the
    // controller's period is the machine's (scope) time, also where the wall clock runs at
    // another rate (a local virtual-tnc faster than real time: on the wall clock it would step at
    // half the rate its horizon assumes). Without new windows (before the stream, link lost)
    // it steps every kNoWindowPeriods control periods of wall time (more than one, so that a
    // window a little late on a real-time stream does not make two steps).
    const std::uint64_t window_sequence = processor_.latest_window().sequence;
    if (window_sequence != polled_window || now_s >= next_control_s) {
      polled_window = window_sequence;
      next_control_s = now_s + kNoWindowPeriods * options_.processor.control_period_s;
      // ---- events of the processing stage ----
      while (processor_.events().pop(event)) handle_event(event, summary, now_s);
      // ---- the control link ----
      if (!control_->connected() && now_s >= next_reconnect_s) {
        next_reconnect_s = now_s + options_.reconnect_interval_s;
        try {
          control_->connect();
          ++summary.link.reconnects;
          message("override link reconnected");
        } catch (const std::exception&) {
        }
      }
      if (control_->connected()) {
        try {
          state = control_->program_state();
          effective_override_ = control_->effective_feed_override();
          processor_.set_effective_override(effective_override_);
        } catch (const std::exception& x) {
          ++summary.link.override_losses;
          control_->disconnect();
          message(std::string("control link lost: ") + x.what());
        }
      }
      if (!started && state == ProgramState::kRunning) {
        started = true;
        summary.program_started = true;
        summary.program_start_t_s = sh.last_t_s.load();
      }
      if (started && state != ProgramState::kRunning) {
        summary.program_end_t_s = sh.last_t_s.load();
        stop_reason = state == ProgramState::kFinished ? "program finished"
                                                       : std::string("program ") + to_string(state);
        summary.final_state = state;
        break;
      }
      if (!started && now_s > options_.start_timeout_s) {
        stop_reason = "the program did not start";
        break;
      }
      if (started && scope_ok && control_->connected()) {
        control_step(now_s, summary);
      } else if (started) {
        ++summary.overrides.writes_skipped;
      }
      if (feed_hold_ && options_.feed_hold_stop_after_s >= 0.0 && !nc_stop_sent_ &&
          now_s - feed_hold_since_s_ > options_.feed_hold_stop_after_s) {
        nc_stop_sent_ = true;
        try {
          control_->nc_stop();
          message("feed hold: the program is stopped");
        } catch (const std::exception& x) {
          message(std::string("feed hold: NC stop failed: ") + x.what());
        }
      }
    }
    if (!status_cb_ || now_s < next_status_s) continue;
    next_status_s = now_s + options_.status_period_s;
    StatusLine line;
    line.t_s = last_window_data_.t_s;
    line.block_number = last_window_data_.block_number;
    line.tool = last_window_data_.tool;
    const bool torque = tool_limits_.quantity == afc::ControlledQuantity::kSpindleTorque;
    const double load =
        torque ? last_window_data_.mean_torque_Nm : last_window_data_.peak_resultant_N;
    line.load_percent = reference_ > 0.0 ? 100.0 * load / reference_ : std::nan("");
    line.override_percent = 100.0 * effective_override_;
    line.mode = last_output_.mode;
    int alarms = 0;
    for (const auto& e : summary.events) alarms += e.source == EventSource::kVirtualModel;
    line.alarms = alarms;
    line.link_ok = scope_ok && control_->connected();
    line.program = state;
    status_cb_(line);
  }
  if (summary.stop_reason.empty()) summary.stop_reason = stop_reason;
  // Let the processing stage catch up with what arrived, then stop.
  const auto drain_until = Clock::now() + std::chrono::seconds(2);
  while (sh.ring.size() > 0 && Clock::now() < drain_until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  sh.stop = true;
  receiver.join();
  processing.join();
  while (processor_.events().pop(event)) handle_event(event, summary, elapsed_s());
  if (auto last = blocks_.finish()) {
    summary.blocks.push_back(*last);
    if (log_ != nullptr) {
      std::array<double, runlog::kBlockRowValues> row{};
      runlog::block_row(*last, row);
      log_->push(blocks_table_, row);
    }
  }
  if (!summary.program_started) summary.final_state = state;
  if (summary.program_started && summary.program_end_t_s == 0.0) {
    summary.program_end_t_s = sh.last_t_s.load();
  }
  summary.machining_time_s = summary.program_end_t_s - summary.program_start_t_s;
  summary.wall_time_s = elapsed_s();
  summary.samples = processor_.stats().samples;
  summary.processor = processor_.stats();
  const auto wear = processor_.wear_states();
  summary.wear.assign(wear.begin(), wear.end());
  summary.validation = processor_.validation();
  summary.block_first_seen = processor_.block_first_seen_t_s();
  summary.link.scope_losses = sh.scope_losses.load();
  summary.link.reconnects += sh.reconnects.load();
  summary.link.lost_samples = sh.lost_samples.load();
  summary.link.ring_dropped = sh.ring.dropped();
  summary.timing.blocks = sh.blocks.load();
  if (summary.samples > 0) {
    summary.timing.per_sample_cpu_us = sh.cpu_s / static_cast<double>(summary.samples) * 1e6;
    summary.timing.per_sample_wall_us = sh.busy_wall_s / static_cast<double>(summary.samples) * 1e6;
  }
  summary.timing.block_latency_p50_ms = percentile(sh.block_latency_ms, 0.5);
  summary.timing.block_latency_max_ms = sh.block_latency_max_ms;
  summary.timing.decision_latency_p50_ms = percentile(decision_latency_ms_, 0.5);
  summary.timing.decision_latency_max_ms =
      decision_latency_ms_.empty()
          ? 0.0
          : *std::max_element(decision_latency_ms_.begin(), decision_latency_ms_.end());
  return summary;
}

}  // namespace drivecal::monitor
