#include "drivecal/tncserver/simulation_runner.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "drivecal/core/error.hpp"
#include "drivecal/lsv2/plc.hpp"
#include "drivecal/nc/program.hpp"
#include "log.hpp"

namespace drivecal::tncserver {
namespace {

namespace oem = lsv2::oem_plc;
using Clock = std::chrono::steady_clock;

constexpr double kBaseInterval_s = kScopeBaseIntervalUs * 1e-6;
// Reaction time before the operator's first swing, and the jitter of the swing interval.
constexpr double kFirstSwingDelay_s = 0.3;
constexpr double kSwingJitterFraction = 0.05;
// Error numbers shown for NC faults (R_RI 27/28).
constexpr std::int32_t kTravelLimitError = 2001;
constexpr std::int32_t kFollowingError = 2002;
constexpr std::int32_t kProgramError = 2000;
constexpr std::int32_t kCuttingError = 2003;

std::int32_t quantise(double value, RingSignal signal) noexcept {
  const double raw = std::round(value / ring_factor(signal));
  if (!(raw == raw)) return 0;  // NaN
  return static_cast<std::int32_t>(std::clamp(raw, -2147483648.0, 2147483647.0));
}

ProgramRunState run_state(sim::ProgramState s) noexcept {
  switch (s) {
    case sim::ProgramState::kIdle:
      return ProgramRunState::kIdle;
    case sim::ProgramState::kRunning:
      return ProgramRunState::kRunning;
    case sim::ProgramState::kStopped:
      return ProgramRunState::kStopped;
    case sim::ProgramState::kFinished:
      return ProgramRunState::kFinished;
    case sim::ProgramState::kError:
      return ProgramRunState::kError;
  }
  return ProgramRunState::kIdle;
}

}  // namespace

void SimulationOptions::validate() const {
  if (!(realtime_factor > 0.0 && realtime_factor <= 100.0)) {
    throw InputError("must be in (0, 100]", "realtime_factor", "1.0 runs in real time");
  }
  if (!(ring_seconds >= 10.0 && ring_seconds <= 120.0)) {
    throw InputError("must be in [10, 120] s", "SimulationOptions.ring_seconds");
  }
  if (!(max_lag_s >= 0.01 && max_lag_s <= 10.0)) {
    throw InputError("must be in [0.01, 10] s", "SimulationOptions.max_lag_s");
  }
  if (!(loop_period_s >= 1e-4 && loop_period_s <= 0.05)) {
    throw InputError("must be in [1e-4, 0.05] s", "SimulationOptions.loop_period_s");
  }
}

ScopeFrame make_scope_frame(const sim::Signals& s, const std::array<double, 3>& lead_mm,
                            const lsv2::Bytes& plc_words) noexcept {
  using R = RingSignal;
  ScopeFrame f{};
  auto set = [&](R r, double v) { f[static_cast<std::size_t>(r)] = quantise(v, r); };
  constexpr double kRadPerSToRpm = 60.0 / (2.0 * std::numbers::pi);
  for (std::size_t a = 0; a < 3; ++a) {
    const auto off = static_cast<std::uint8_t>(a);
    const sim::AxisSignals& ax = s.axes[a];
    set(static_cast<R>(static_cast<std::uint8_t>(R::kPositionX) + off), ax.position_mm);
    set(static_cast<R>(static_cast<std::uint8_t>(R::kSetpointX) + off), ax.setpoint_mm);
    // v ist: axis feed = motor speed (rev/min) x lead (mm/rev).
    set(static_cast<R>(static_cast<std::uint8_t>(R::kFeedX) + off),
        ax.motor_velocity_rad_per_s * kRadPerSToRpm * lead_mm[a]);
    set(static_cast<R>(static_cast<std::uint8_t>(R::kMotorSpeedX) + off),
        ax.motor_velocity_rad_per_s * kRadPerSToRpm);
    set(static_cast<R>(static_cast<std::uint8_t>(R::kNominalCurrentX) + off), ax.nominal_current_A);
    set(static_cast<R>(static_cast<std::uint8_t>(R::kActualCurrentX) + off), ax.actual_current_A);
  }
  set(R::kSpindleSpeed, s.spindle.speed_rpm);
  set(R::kSpindleNominalCurrent, s.spindle.nominal_current_A);
  set(R::kSpindleActualCurrent, s.spindle.actual_current_A);
  set(R::kHammerForce, s.hammer_force_N);
  set(R::kDynamometerX, s.cutting.dynamometer_N[0]);
  set(R::kDynamometerY, s.cutting.dynamometer_N[1]);
  set(R::kDynamometerZ, s.cutting.dynamometer_N[2]);
  set(R::kCuttingTorque, s.cutting.torque_Nm);
  set(R::kSpindleAngle, s.spindle.angle_rad * (180.0 / std::numbers::pi));
  f[static_cast<std::size_t>(R::kPlcBlockNumber)] =
      static_cast<std::int32_t>(std::clamp<long>(s.block_number, INT32_MIN, INT32_MAX));
  auto word = [&](std::size_t i) -> std::int32_t {
    if (plc_words.size() < 2 * i + 2) return 0;
    return static_cast<std::int16_t>(plc_words[2 * i] | (plc_words[2 * i + 1] << 8));
  };
  f[static_cast<std::size_t>(R::kPlcFeedOverride)] = word(0);
  f[static_cast<std::size_t>(R::kPlcSpindleOverride)] = word(1);
  f[static_cast<std::size_t>(R::kPlcRapidOverride)] = word(2);
  f[static_cast<std::size_t>(R::kPlcHeartbeat)] = word(3);
  return f;
}

SimulationRunner::SimulationRunner(const sim::MachineDefinition& definition, OemPlc& plc,
                                   SimulationOptions options)
    : definition_(definition),
      plc_(plc),
      options_(options),
      ring_(static_cast<std::size_t>(std::ceil(options.ring_seconds / kBaseInterval_s))),
      operator_random_(definition.seed ^ 0x6f70657261746f72ull) {
  options_.validate();
  machine_ = std::make_unique<sim::Machine>(definition_);
  for (std::size_t a = 0; a < 3; ++a) lead_mm_[a] = definition_.axes[a].datasheet.screw_lead_mm;
  frame_batch_.reserve(4096);
  plc_words_.assign(oem::kOverrideBlockBytes, 0);
  plc_cycle();
  publish_snapshot();
}

SimulationRunner::~SimulationRunner() { stop(); }

void SimulationRunner::start() {
  if (thread_.joinable()) return;
  stop_ = false;
  thread_ = std::thread([this] { loop(); });
}

void SimulationRunner::stop() noexcept {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
  // Commands queued too late are refused.
  std::lock_guard lock(command_mutex_);
  for (auto& c : commands_) {
    try {
      throw InputError("the simulation has stopped", "virtual-tnc");
    } catch (...) {
      c->done.set_exception(std::current_exception());
    }
  }
  commands_.clear();
}

void SimulationRunner::run_between_steps(std::function<void()> f) {
  if (!thread_.joinable() || std::this_thread::get_id() == thread_.get_id()) {
    std::lock_guard lock(direct_mutex_);
    f();
    publish_snapshot();
    return;
  }
  auto command = std::make_shared<Command>();
  command->apply = std::move(f);
  std::future<void> done = command->done.get_future();
  {
    std::lock_guard lock(command_mutex_);
    if (stop_) throw InputError("the simulation has stopped", "virtual-tnc");
    commands_.push_back(command);
  }
  done.get();  // rethrows the command's exception
}

void SimulationRunner::apply_commands() {
  std::deque<std::shared_ptr<Command>> batch;
  {
    std::lock_guard lock(command_mutex_);
    batch.swap(commands_);
  }
  for (auto& c : batch) {
    try {
      c->apply();
      c->done.set_value();
    } catch (...) {
      c->done.set_exception(std::current_exception());
    }
  }
  if (!batch.empty()) publish_snapshot();
}

void SimulationRunner::step_once() {
  sim::Machine& m = *machine_;
  while (!swings_.empty() && m.time_s() >= swings_.front().at_s) {
    try {
      const PendingSwing& p = swings_.front();
      sim::HammerSwing swing;
      swing.axis = p.axis;
      swing.peak_force_N = p.peak_force_N;
      swing.double_hit = p.double_hit;
      swing.overload = p.overload;
      m.swing_hammer(swing);
    } catch (const std::exception& e) {
      log_line(LogLevel::kWarning, std::string("hammer swing refused: ") + e.what());
    }
    swings_.pop_front();
  }
  m.step();
  const double half_step = 0.5 * m.step_s();
  while (m.time_s() + half_step >= static_cast<double>(next_sample_) * kBaseInterval_s) {
    frame_batch_.push_back(make_scope_frame(m.signals(), lead_mm_, plc_words_));
    ++next_sample_;
    if (frame_batch_.size() >= 4096) flush_frames();
  }
}

void SimulationRunner::flush_frames() {
  ring_.push(frame_batch_);
  frame_batch_.clear();
}

void SimulationRunner::plc_cycle() {
  const sim::Signals& s = machine_->signals();
  OemPlcInputs in;
  in.block_number = s.block_number;
  in.automatic_mode = mode_ == lsv2::ExecutionState::kAutomatic;
  const OemPlcOutputs out = plc_.cycle(in, OemPlc::clock_s());
  plc_link_active_ = out.link_active;
  plc_.memory().copy_word_area(oem::kFeedOverrideW, oem::kOverrideBlockBytes, plc_words_.data());
  const OverrideFractions effective{out.plc_override.feed * panel_.feed,
                                    out.plc_override.spindle * panel_.spindle,
                                    out.plc_override.rapid * panel_.rapid};
  if (!(effective == applied_)) {
    machine_->set_overrides(effective.feed, effective.spindle, effective.rapid);
    applied_ = effective;
  }
}

void SimulationRunner::note_faults() {
  const sim::Signals& s = machine_->signals();
  if (s.program_state == sim::ProgramState::kError && last_state_ != sim::ProgramState::kError) {
    const char* axis = (s.fault_axis >= 0 && s.fault_axis < 3)
                           ? sim::kAxisNames[static_cast<std::size_t>(s.fault_axis)]
                           : "?";
    NcErrorEntry e;
    switch (s.fault) {
      case sim::MachineFault::kTravelLimit:
        e = {kTravelLimitError, std::string("Limit switch ") + axis};
        break;
      case sim::MachineFault::kFollowingError:
        e = {kFollowingError, std::string("Excessive servo lag in ") + axis};
        break;
      case sim::MachineFault::kCutting:
        e = {kCuttingError, "Tool collision in block " + std::to_string(s.block_number) + ": " +
                                machine_->cutting_error()};
        break;
      case sim::MachineFault::kNone:
        e = {kProgramError, "NC program stopped with an error"};
        break;
    }
    errors_.push_back(e);
    log_line(LogLevel::kWarning, "NC error " + std::to_string(e.number) + ": " + e.text);
  }
  last_state_ = s.program_state;
}

void SimulationRunner::publish_snapshot() {
  const sim::Signals& s = machine_->signals();
  ControlSnapshot snap;
  snap.t_s = s.t_s;
  for (std::size_t a = 0; a < 3; ++a) snap.position_mm[a] = s.axes[a].position_mm;
  snap.block_number = s.block_number;
  snap.state = run_state(s.program_state);
  snap.execution_mode = mode_;
  snap.program_path = program_path_;
  snap.program_blocks = program_blocks_;
  snap.overrides = {s.feed_override, s.spindle_override, s.rapid_override};
  snap.panel = panel_;
  snap.plc_override_link_active = plc_link_active_;
  snap.tool = s.tool;
  snap.spindle_rpm = s.spindle.speed_rpm;
  snap.hammer_hits_pending = swings_.size();
  snap.errors = errors_;
  std::lock_guard lock(snapshot_mutex_);
  snapshot_ = std::move(snap);
}

void SimulationRunner::advance(double sim_seconds) {
  if (thread_.joinable()) throw InputError("the simulation thread is running", "advance");
  std::lock_guard lock(direct_mutex_);
  const double target = machine_->time_s() + sim_seconds;
  std::int64_t steps_since_plc = 0;
  const auto steps_per_cycle = std::max<std::int64_t>(
      1, std::llround(options_.loop_period_s * options_.realtime_factor / machine_->step_s()));
  while (machine_->time_s() + 0.5 * machine_->step_s() < target) {
    step_once();
    note_faults();
    if (++steps_since_plc >= steps_per_cycle) {
      plc_cycle();
      steps_since_plc = 0;
    }
  }
  flush_frames();
  plc_cycle();
  publish_snapshot();
}

void SimulationRunner::loop() {
  log_line(LogLevel::kInfo, "simulation running at " + std::to_string(definition_.step_rate_hz) +
                                " Hz, realtime factor " + std::to_string(options_.realtime_factor));
  const auto period = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(options_.loop_period_s));
  auto wall_base = Clock::now();
  double sim_base = machine_->time_s();
  auto next_tick = wall_base;
  // Catch up at most this much simulated time per iteration, so that commands stay prompt.
  const double max_chunk_s =
      std::max(0.02, 10.0 * options_.loop_period_s) * options_.realtime_factor;
  while (!stop_) {
    apply_commands();
    const auto now = Clock::now();
    double target = sim_base + options_.realtime_factor *
                                   std::chrono::duration<double>(now - wall_base).count();
    if (target - machine_->time_s() > options_.max_lag_s * options_.realtime_factor) {
      // Too slow for the wall clock: give up the lost time (run slower than real time).
      if (!lag_logged_) {
        log_line(LogLevel::kWarning,
                 "simulation cannot keep up with the wall clock; running slower");
        lag_logged_ = true;
      }
      sim_base = machine_->time_s() + options_.max_lag_s * options_.realtime_factor;
      wall_base = now;
      target = sim_base;
    }
    target = std::min(target, machine_->time_s() + max_chunk_s);
    while (machine_->time_s() + 0.5 * machine_->step_s() < target && !stop_) {
      step_once();
      note_faults();
    }
    flush_frames();
    plc_cycle();
    publish_snapshot();
    next_tick += period;
    if (next_tick < Clock::now()) next_tick = Clock::now();
    std::this_thread::sleep_until(next_tick);
  }
  flush_frames();
  ring_.close();
  log_line(LogLevel::kInfo,
           "simulation stopped at t = " + std::to_string(machine_->time_s()) + " s");
}

ControlSnapshot SimulationRunner::snapshot() const {
  std::lock_guard lock(snapshot_mutex_);
  return snapshot_;
}

bool SimulationRunner::wait_for_frames(std::uint64_t end, Clock::duration timeout) {
  return ring_.wait_for_end(end, timeout);
}

std::size_t SimulationRunner::select_program(const std::string& path, const std::string& text) {
  std::size_t blocks = 0;
  run_between_steps([&] {
    const Eigen::Vector3d start = machine_->setpoint_mm();
    nc::Program program = nc::parse_program(text, path, start);
    blocks = program.blocks.size();
    machine_->load_program(std::move(program));
    program_path_ = path;
    program_blocks_ = blocks;
    last_state_ = machine_->signals().program_state;
  });
  return blocks;
}

void SimulationRunner::cycle_start() {
  run_between_steps([&] {
    if (program_path_.empty()) {
      throw InputError("no program selected", "start", "select a program first");
    }
    const sim::ProgramState s = machine_->signals().program_state;
    if (s == sim::ProgramState::kError || s == sim::ProgramState::kFinished ||
        s == sim::ProgramState::kStopped) {
      machine_->reset();
    }
    mode_ = lsv2::ExecutionState::kAutomatic;
    machine_->cycle_start();
    last_state_ = machine_->signals().program_state;
  });
}

void SimulationRunner::cycle_stop() {
  run_between_steps([&] { machine_->cycle_stop(); });
}

int SimulationRunner::swing_hammer(const HammerRequest& request) {
  request.validate();
  run_between_steps([&] {
    std::uniform_real_distribution<double> jitter(-kSwingJitterFraction, kSwingJitterFraction);
    double at = std::max(machine_->time_s(), swings_.empty() ? 0.0 : swings_.back().at_s) +
                kFirstSwingDelay_s * (1.0 + jitter(operator_random_));
    for (int i = 0; i < request.count; ++i) {
      swings_.push_back(
          {at, request.axis, request.peak_force_N, request.double_hit, request.overload});
      at += request.interval_s * (1.0 + jitter(operator_random_));
    }
  });
  return request.count;
}

void SimulationRunner::set_panel_overrides(const OverrideFractions& panel) {
  auto check = [](double v, const char* field) {
    if (!(v >= 0.0 && v <= 1.5)) throw InputError("must be in [0, 1.5]", field);
  };
  check(panel.feed, "panel.feed");
  check(panel.spindle, "panel.spindle");
  check(panel.rapid, "panel.rapid");
  run_between_steps([&] {
    panel_ = panel;
    plc_cycle();
  });
}

void SimulationRunner::set_execution_mode(lsv2::ExecutionState mode) {
  run_between_steps([&] { mode_ = mode; });
}

void SimulationRunner::clear_errors() {
  run_between_steps([&] {
    errors_.clear();
    if (machine_->signals().program_state == sim::ProgramState::kError) machine_->reset();
    last_state_ = machine_->signals().program_state;
  });
}

}  // namespace drivecal::tncserver

namespace drivecal::tncserver {

void SimulationRunner::set_up_job(const sim::CuttingJob& job) {
  run_between_steps([&] {
    machine_->set_up_job(job);
    log_line(LogLevel::kInfo, "job: material " + job.material.name + ", " +
                                  std::to_string(job.tools.tools.size()) + " tools, " +
                                  std::to_string(job.events.size()) + " events");
  });
}

void SimulationRunner::clear_job() {
  run_between_steps([&] { machine_->clear_job(); });
}

void SimulationRunner::add_cutting_event(const sim::CuttingEvent& event) {
  run_between_steps([&] {
    machine_->add_cutting_event(event);
    log_line(LogLevel::kInfo, "event: " + std::string(sim::to_string(event.type)) + " added");
  });
}

std::string SimulationRunner::job_status() const {
  std::string line;
  run_between_steps_const([&] {
    const sim::CuttingProcess* c = machine_->cutting();
    if (!c) {
      line = "none";
      return;
    }
    const sim::CuttingSignals& s = c->signals();
    char factor[32];
    std::snprintf(factor, sizeof factor, "%.4f", s.edge_factor);
    line = "material=" + c->job().material.name +
           " tools=" + std::to_string(c->job().tools.tools.size()) +
           " tool=" + std::to_string(s.tool) + " engaged=" + (s.engaged ? "1" : "0") +
           " events=" + std::to_string(s.events_fired) + "/" +
           std::to_string(c->job().events.size()) + " chatter=" + (s.chatter ? "1" : "0") +
           " edge_factor=" + factor + " failed=" + (s.failed ? "1" : "0");
  });
  return line;
}

}  // namespace drivecal::tncserver
