#include "drivecal/sim/machine.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::sim {
namespace {

// Streams of the machine seed (RandomSource) per noise source.
constexpr std::uint64_t kAxisStream = 10;
// A stopping program counts as at standstill below this path and axis speed.
constexpr double kStandstill_mm_per_s = 1e-6;

const MachineDefinition& validated(const MachineDefinition& d) {
  d.validate();
  return d;
}

std::array<FeedDrive, kAxisCount> make_drives(const MachineDefinition& d,
                                              const DriveTiming& timing) {
  return {FeedDrive(d.axes[0], timing, d.switches, d.seed, kAxisStream + 0),
          FeedDrive(d.axes[1], timing, d.switches, d.seed, kAxisStream + 1),
          FeedDrive(d.axes[2], timing, d.switches, d.seed, kAxisStream + 2)};
}

// Whether [lo, hi] lies in the travel range of the axis, with a margin for rounding.
bool within_travel(const AxisDefinition& a, double lo, double hi) {
  constexpr double kMargin_mm = 1e-9;
  return lo >= a.limits.travel_min_mm - kMargin_mm && hi <= a.limits.travel_max_mm + kMargin_mm;
}

}  // namespace

Machine::Machine(const MachineDefinition& definition)
    : definition_(validated(definition)),
      timing_(DriveTiming::from(definition_)),
      drives_(make_drives(definition_, timing_)),
      spindle_(definition_.spindle, timing_, definition_.switches, definition_.seed),
      hammer_(definition_.hammer, definition_.analog_input, definition_.switches, timing_.step_s,
              definition_.seed) {
  for (int i = 0; i < kAxisCount; ++i) {
    commands_[i] = {definition_.axes[i].limits.home_mm, 0.0};
    signals_.axes[i] = drives_[i].signals();
  }
  signals_.spindle = spindle_.signals();
}

nc::InterpolatorLimits Machine::interpolator_limits() const {
  nc::InterpolatorLimits limits;
  limits.max_acceleration_mm_per_s2 = definition_.axes[0].limits.max_acceleration_mm_per_s2;
  limits.jerk_filter_time_s = definition_.axes[0].limits.jerk_filter_time_s;
  limits.rapid_mm_per_min = definition_.axes[0].limits.max_velocity_mm_per_min;
  for (const auto& a : definition_.axes) {
    limits.max_acceleration_mm_per_s2 =
        std::min(limits.max_acceleration_mm_per_s2, a.limits.max_acceleration_mm_per_s2);
    limits.jerk_filter_time_s = std::max(limits.jerk_filter_time_s, a.limits.jerk_filter_time_s);
    limits.rapid_mm_per_min = std::min(limits.rapid_mm_per_min, a.limits.max_velocity_mm_per_min);
  }
  limits.max_feed_mm_per_min =
      std::min(definition_.interpolator.max_feed_mm_per_min, limits.rapid_mm_per_min);
  limits.corner_angle_deg = definition_.interpolator.corner_angle_deg;
  limits.max_step_s = std::max(limits.max_step_s, timing_.step_s * timing_.position_divider);
  return limits;
}

Eigen::Vector3d Machine::setpoint_mm() const noexcept {
  return {commands_[0].setpoint_mm, commands_[1].setpoint_mm, commands_[2].setpoint_mm};
}

void Machine::load_program(nc::Program program) {
  if (signals_.program_state == ProgramState::kRunning) {
    throw InputError("cannot select a program while one is running", program.source_name,
                     "stop the running program first (cycle stop)");
  }
  interpolator_.reset();
  nc_active_ = false;
  program_ = std::move(program);
}

void Machine::cycle_start() {
  if (!program_) {
    throw InputError("no program selected", "cycle start", "load a program first");
  }
  if (signals_.program_state == ProgramState::kRunning) {
    throw InputError("a program is already running", program_->source_name);
  }
  // Every block's end (and an arc's extent in X/Y) must stay inside the travel ranges.
  for (const nc::Block& b : program_->blocks) {
    if (b.motion == nc::Motion::kNone || b.motion == nc::Motion::kDwell) continue;
    Eigen::Vector3d lo = b.start_mm.cwiseMin(b.end_mm);
    Eigen::Vector3d hi = b.start_mm.cwiseMax(b.end_mm);
    if (b.motion == nc::Motion::kArcCw || b.motion == nc::Motion::kArcCcw) {
      const double r = std::max(b.arc_radius_mm(), (b.end_mm - b.centre_mm).head<2>().norm());
      for (int i = 0; i < 2; ++i) {
        lo(i) = std::min(lo(i), b.centre_mm(i) - r);
        hi(i) = std::max(hi(i), b.centre_mm(i) + r);
      }
    }
    for (int i = 0; i < kAxisCount; ++i) {
      const AxisDefinition& a = definition_.axes[i];
      if (!within_travel(a, lo(i), hi(i))) {
        throw InputError("block " + std::to_string(b.block_number) + " moves axis " + a.name +
                             " outside its travel [" + std::to_string(a.limits.travel_min_mm) +
                             ", " + std::to_string(a.limits.travel_max_mm) + "] mm",
                         program_->source_name + ":" + std::to_string(b.line),
                         "change the program or the machine's limits");
      }
    }
  }
  if (cutting_) {
    // Every T word must name a tool of the job's table (as a control checks its tool table).
    for (const nc::Block& b : program_->blocks) {
      if (!b.tool || *b.tool == 0) continue;
      const auto& tools = cutting_->job().tools.tools;
      const bool known = std::any_of(tools.begin(), tools.end(),
                                     [&](const cutting::Tool& t) { return t.id == *b.tool; });
      if (!known) {
        throw InputError("block " + std::to_string(b.block_number) + " calls tool T" +
                             std::to_string(*b.tool) + ", which is not in the job's tool table",
                         program_->source_name + ":" + std::to_string(b.line),
                         "add the tool to the job's tools or change the program");
      }
    }
  }
  interpolator_.emplace(*program_, interpolator_limits(), setpoint_mm());
  nc_active_ = true;
  stop_requested_ = false;
  signals_.fault = MachineFault::kNone;
  signals_.fault_axis = -1;
  signals_.program_state = ProgramState::kRunning;
}

void Machine::cycle_stop() noexcept {
  if (signals_.program_state == ProgramState::kRunning) stop_requested_ = true;
}

void Machine::reset() noexcept {
  if (signals_.program_state == ProgramState::kRunning) return;
  signals_.program_state = ProgramState::kIdle;
  signals_.fault = MachineFault::kNone;
  signals_.fault_axis = -1;
}

void Machine::set_overrides(double feed, double spindle, double rapid) noexcept {
  const auto clamp = [](double x, double hi) {
    return std::isfinite(x) ? std::clamp(x, 0.0, hi) : 0.0;
  };
  feed_override_ = clamp(feed, nc::kMaxFeedOverride);
  spindle_override_ = clamp(spindle, 1.5);
  rapid_override_ = clamp(rapid, nc::kMaxRapidOverride);
}

HammerHit Machine::swing_hammer(const HammerSwing& swing) {
  return hammer_.schedule(swing, time_s_);
}

void Machine::set_external_table_force(int axis, double force_N) noexcept {
  if (axis >= 0 && axis < kAxisCount && std::isfinite(force_N)) external_force_N_[axis] = force_N;
}

void Machine::set_external_spindle_torque(double torque_Nm) noexcept {
  if (std::isfinite(torque_Nm)) spindle_torque_Nm_ = torque_Nm;
}

void Machine::set_up_job(const CuttingJob& job) {
  if (signals_.program_state == ProgramState::kRunning) {
    throw InputError("cannot set up a job while a program is running", "job",
                     "stop the running program first (cycle stop)");
  }
  cutting_ = std::make_unique<CuttingProcess>(definition_, job);
  cutting_force_N_ = {};
  cutting_torque_Nm_ = 0.0;
  signals_.cutting = cutting_->signals();
}

void Machine::clear_job() {
  if (signals_.program_state == ProgramState::kRunning) {
    throw InputError("cannot clear the job while a program is running", "job");
  }
  cutting_.reset();
  cutting_force_N_ = {};
  cutting_torque_Nm_ = 0.0;
  signals_.cutting = CuttingSignals{};
}

void Machine::add_cutting_event(const CuttingEvent& event) {
  if (!cutting_) throw InputError("no job is set up", "event", "set up a job first");
  cutting_->add_event(event);
}

std::string Machine::cutting_error() const {
  return cutting_ && cutting_->signals().failed ? std::string(cutting_->error()) : std::string();
}

void Machine::step_cutting() noexcept {
  CuttingInputs in;
  for (int i = 0; i < kAxisCount; ++i) {
    // Tool tip relative to the workpiece: the axis positions (NC coordinates), table against
    // its frame (docs/virtual-tnc.md, "Cutting process", "Kinematics and signs").
    const AxisStateVector& x = drives_[i].state();
    in.tip_m(i) = x(kTablePosition) - x(kFramePosition);
    in.tip_velocity_m_per_s(i) = x(kTableVelocity) - x(kFrameVelocity);
    in.path_velocity_m_per_s(i) = commands_[i].setpoint_velocity_mm_per_s * 1e-3;
  }
  in.spindle_angle_rad = spindle_.true_angle_rad();
  in.spindle_speed_rad_per_s = spindle_.true_speed_rad_per_s();
  in.tool = signals_.tool;
  in.block_number = signals_.block_number;
  in.t_s = time_s_;
  const bool was_failed = cutting_->signals().failed;
  cutting_->step(in);
  const CuttingSignals& c = cutting_->signals();
  // Contract sign: a positive load pushes the axis toward negative; the tables carry the
  // workpiece (X, Y) and the head the tool (Z), so every axis's load is F_wp along it.
  for (int i = 0; i < kAxisCount; ++i) cutting_force_N_[i] = c.force_on_workpiece_N[i];
  cutting_torque_Nm_ = c.torque_Nm;
  signals_.cutting = c;
  if (c.failed && !was_failed && signals_.program_state == ProgramState::kRunning) {
    fault(MachineFault::kCutting, -1);
  }
}

void Machine::hold_position(bool at_measured) noexcept {
  for (int i = 0; i < kAxisCount; ++i) {
    if (at_measured) commands_[i].setpoint_mm = drives_[i].signals().position_mm;
    commands_[i].setpoint_velocity_mm_per_s = 0.0;
  }
}

void Machine::fault(MachineFault what, int axis) noexcept {
  signals_.program_state = ProgramState::kError;
  signals_.fault = what;
  signals_.fault_axis = axis;
  nc_active_ = false;
  stop_requested_ = false;
  spindle_target_rpm_ = 0.0;
  hold_position(what == MachineFault::kFollowingError);
}

void Machine::run_nc() noexcept {
  if (signals_.program_state != ProgramState::kRunning || !nc_active_) return;
  const double dt = timing_.step_s * timing_.position_divider;
  const double feed = stop_requested_ ? 0.0 : feed_override_;
  const double rapid = stop_requested_ ? 0.0 : rapid_override_;
  const nc::Setpoint& sp = interpolator_->step(dt, feed, rapid);
  for (int i = 0; i < kAxisCount; ++i) {
    const AxisDefinition& a = definition_.axes[i];
    if (!within_travel(a, sp.position_mm(i), sp.position_mm(i))) {
      commands_[i].setpoint_mm =
          std::clamp(sp.position_mm(i), a.limits.travel_min_mm, a.limits.travel_max_mm);
      fault(MachineFault::kTravelLimit, i);
      return;
    }
    commands_[i] = {sp.position_mm(i), sp.velocity_mm_per_s(i)};
  }
  spindle_target_rpm_ = sp.spindle_rpm * sp.spindle_direction;
  signals_.block_number = sp.block_number;
  signals_.tool = sp.tool;
  if (sp.finished) {
    signals_.program_state = ProgramState::kFinished;
    spindle_target_rpm_ = 0.0;
    nc_active_ = false;
    hold_position(false);
    return;
  }
  if (stop_requested_ && sp.path_velocity_mm_per_s <= kStandstill_mm_per_s &&
      sp.velocity_mm_per_s.norm() <= kStandstill_mm_per_s) {
    signals_.program_state = ProgramState::kStopped;
    stop_requested_ = false;
    spindle_target_rpm_ = 0.0;
    nc_active_ = false;
    hold_position(false);
  }
}

void Machine::step() noexcept {
  hammer_.step(time_s_);
  ++tick_;
  time_s_ = static_cast<double>(tick_) * timing_.step_s;
  if (tick_ % timing_.position_divider == 0) run_nc();
  if (cutting_) step_cutting();
  for (int i = 0; i < kAxisCount; ++i) {
    drives_[i].step(hammer_.table_force_N(i) + external_force_N_[i] + cutting_force_N_[i],
                    commands_[i]);
  }
  spindle_.step(spindle_torque_Nm_ + cutting_torque_Nm_, spindle_target_rpm_ * spindle_override_);

  signals_.t_s = time_s_;
  for (int i = 0; i < kAxisCount; ++i) {
    signals_.axes[i] = drives_[i].signals();
    const auto& a = definition_.axes[i];
    if (signals_.program_state == ProgramState::kRunning &&
        std::abs(signals_.axes[i].following_error_mm) >
            a.position_controller.following_error_limit_mm) {
      fault(MachineFault::kFollowingError, i);
    }
  }
  signals_.spindle = spindle_.signals();
  signals_.hammer_force_N = hammer_.sensor_N();
  signals_.hammer_hits = hammer_.hit_count();
  signals_.feed_override = feed_override_;
  signals_.spindle_override = spindle_override_;
  signals_.rapid_override = rapid_override_;
}

}  // namespace drivecal::sim
