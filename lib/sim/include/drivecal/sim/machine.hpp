#pragma once
// The simulated 3-axis machining centre of virtual-tnc: three feed drives, the spindle, the impulse
// hammer on the analog input, and the NC channel that runs ISO programs through lib/nc's
// Interpolator with feed, rapid and spindle override. Single-threaded and deterministic for a
// definition (its seed); step() neither allocates nor throws. docs/virtual-tnc.md.

#include <array>
#include <complex>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "drivecal/nc/interpolator.hpp"
#include "drivecal/nc/program.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/cutting_process.hpp"
#include "drivecal/sim/disturbance_frf.hpp"
#include "drivecal/sim/feed_drive.hpp"
#include "drivecal/sim/impulse_hammer.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/sim/spindle.hpp"

namespace drivecal::sim {

enum class ProgramState { kIdle, kRunning, kStopped, kFinished, kError };

// Why the NC stopped with kError.
// kCutting: the cutting process failed (the tool cut into the fixture below the stock bottom,
// or moved into the workpiece with the spindle stopped); Machine::cutting_error() says which.
enum class MachineFault { kNone, kTravelLimit, kFollowingError, kCutting };

struct Signals {
  double t_s = 0.0;  // time of these measurements (the end of the last step)
  std::array<AxisSignals, kAxisCount> axes{};
  SpindleSignals spindle;
  double hammer_force_N = 0.0;  // hammer force sensor at the analog input (filtered, clipped,
                                // quantised, noisy), contract sign
  long block_number = 0;        // NC block being executed (the OEM PLC copies it to a PLC word)
  ProgramState program_state = ProgramState::kIdle;
  double feed_override = 1.0;  // in effect (fractions)
  double spindle_override = 1.0;
  double rapid_override = 1.0;
  int tool = 0;
  long hammer_hits = 0;  // swings so far
  MachineFault fault = MachineFault::kNone;
  int fault_axis = -1;     // axis of a travel-limit or following-error fault
  CuttingSignals cutting;  // all zero (active = false) without a job
};

class Machine {
 public:
  // Validates the definition (InputError naming the field) and powers up at the home position.
  explicit Machine(const MachineDefinition& definition);

  // One internal step of 1/step_rate_hz.
  void step() noexcept;
  double time_s() const noexcept { return time_s_; }
  double step_s() const noexcept { return timing_.step_s; }
  std::int64_t step_count() const noexcept { return tick_; }
  const Signals& signals() const noexcept { return signals_; }

  // NC (called between steps by the owner; these may allocate and throw):
  // Replaces the selected program; throws InputError while a program is running.
  void load_program(nc::Program program);
  bool has_program() const noexcept { return program_.has_value(); }
  // Starts the selected program from the top at the current setpoint. Throws InputError if no
  // program is selected, one is running, or a block leaves an axis's travel range.
  void cycle_start();
  // Controlled stop: feed hold to standstill on the path, then the program is cancelled (kStopped).
  void cycle_stop() noexcept;
  // Fractions: feed clamped to [0, 1.5], spindle to [0, 1.5], rapid to [0, 1].
  void set_overrides(double feed, double spindle, double rapid) noexcept;
  // Leaves kError/kFinished/kStopped for kIdle (the operator's reset); keeps the positions.
  void reset() noexcept;

  // The simulated operator swings the impulse hammer; the hit starts at the next step (or after
  // the previous hit). Returns what the swing does. Throws InputError for a bad axis or tip.
  HammerHit swing_hammer(const HammerSwing& swing);
  // Extra external force on an axis's table (cutting, later issues), contract sign.
  void set_external_table_force(int axis, double force_N) noexcept;
  // External load torque on the spindle (cutting), opposing positive rotation when positive.
  void set_external_spindle_torque(double torque_Nm) noexcept;

  // Cutting (docs/virtual-tnc.md, "Cutting process"); between steps, may allocate and throw.
  // Sets up a job: from the next step the machine cuts the job's stock with its true values.
  // The forces on the workpiece act on the tables, the cutting torque on the spindle. Throws
  // InputError while a program runs or for a job the machine cannot cut.
  void set_up_job(const CuttingJob& job);
  void clear_job();  // no cutting any more (refused while a program runs)
  bool has_job() const noexcept { return cutting_ != nullptr; }
  // Adds a scripted event to the job (InputError without a job).
  void add_cutting_event(const CuttingEvent& event);
  const CuttingProcess* cutting() const noexcept { return cutting_.get(); }
  // Why the NC stopped with MachineFault::kCutting ("" otherwise).
  std::string cutting_error() const;

  const MachineDefinition& definition() const noexcept { return definition_; }
  const FeedDrive& drive(int axis) const noexcept { return drives_[axis]; }
  const Spindle& spindle() const noexcept { return spindle_; }
  // Current position setpoint (where a new program starts).
  Eigen::Vector3d setpoint_mm() const noexcept;
  // The interpolator limits the NC channel uses (from the axes' limits, docs/virtual-tnc.md).
  nc::InterpolatorLimits interpolator_limits() const;

 private:
  void run_nc() noexcept;
  void hold_position(bool at_measured) noexcept;
  void fault(MachineFault fault, int axis) noexcept;
  void step_cutting() noexcept;

  MachineDefinition definition_;
  DriveTiming timing_;
  std::array<FeedDrive, kAxisCount> drives_;
  Spindle spindle_;
  ImpulseHammer hammer_;
  std::optional<nc::Program> program_;
  std::optional<nc::Interpolator> interpolator_;  // kept after the run (step() never frees)
  bool nc_active_ = false;
  std::array<FeedDriveCommand, kAxisCount> commands_{};
  std::array<double, kAxisCount> external_force_N_{};
  std::unique_ptr<CuttingProcess> cutting_;
  std::array<double, kAxisCount> cutting_force_N_{};  // on the workpiece = table load
  double cutting_torque_Nm_ = 0.0;
  double spindle_torque_Nm_ = 0.0;
  double spindle_target_rpm_ = 0.0;
  double feed_override_ = 1.0;
  double spindle_override_ = 1.0;
  double rapid_override_ = 1.0;
  bool stop_requested_ = false;
  std::int64_t tick_ = 0;
  double time_s_ = 0.0;
  Signals signals_;
};

}  // namespace drivecal::sim
