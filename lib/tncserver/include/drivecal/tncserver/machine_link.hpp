#pragma once
// What the LSV-2 sessions and the operator port see of the simulated machine: a state
// snapshot for R_RI, the scope sample ring, and the commands the operator and the keys give.
// SimulationRunner implements it with a real sim::Machine; tests and the fuzz target use a
// fake. Every member may be called from any thread.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/lsv2/run_info.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/tncserver/oem_plc.hpp"
#include "drivecal/tncserver/sample_ring.hpp"

namespace drivecal::tncserver {

enum class ProgramRunState { kIdle, kRunning, kStopped, kFinished, kError };
std::string_view to_string(ProgramRunState state) noexcept;  // "idle", "running", ...

struct NcErrorEntry {
  std::int32_t number = 0;  // error number shown with the message
  std::string text;
};

// The state R_RI and the operator's status command report, updated by the simulation about
// once per millisecond.
struct ControlSnapshot {
  double t_s = 0.0;                     // simulation time
  std::array<double, 3> position_mm{};  // measured X, Y, Z
  long block_number = 0;                // NC block being executed
  ProgramRunState state = ProgramRunState::kIdle;
  lsv2::ExecutionState execution_mode = lsv2::ExecutionState::kManual;
  std::string program_path;  // selected program ("" if none)
  std::size_t program_blocks = 0;
  OverrideFractions overrides;            // in effect (PLC x panel)
  OverrideFractions panel;                // the operator's potentiometers
  bool plc_override_link_active = false;  // C_MB writes within the watchdog time
  int tool = 0;
  double spindle_rpm = 0.0;
  std::size_t hammer_hits_pending = 0;
  std::vector<NcErrorEntry> errors;  // active NC error messages (R_RI 27/28)
};

// One "hammer" command of the operator: `count` swings, `interval_s` apart (plus a little
// human jitter), at the table of `axis`.
struct HammerRequest {
  int axis = 0;  // 0 X, 1 Y, 2 Z
  int count = 1;
  double interval_s = 2.0;
  std::optional<double> peak_force_N;  // none: the operator's own strength
  std::optional<bool> double_hit;      // none: the operator's occasional double hit
  std::optional<bool> overload;        // none: occasional
  void validate() const;               // InputError naming the field
};

class MachineLink {
 public:
  virtual ~MachineLink() = default;

  virtual ControlSnapshot snapshot() const = 0;
  virtual const SampleRing& ring() const = 0;
  // Blocks until ring().end() >= end, or `timeout` passes, or shutdown; true if the frames
  // exist.
  virtual bool wait_for_frames(std::uint64_t end, std::chrono::steady_clock::duration timeout) = 0;

  // Operator and key commands; each is applied between two simulation steps before it
  // returns. Throw InputError with the reason when refused (e.g. program running).
  // Parses `text` (ISO program, lib/nc) starting at the current setpoint and selects it;
  // returns its number of blocks. Parse errors are InputError with where = "PATH:LINE:COL".
  virtual std::size_t select_program(const std::string& path, const std::string& text) = 0;
  virtual void cycle_start() = 0;
  virtual void cycle_stop() = 0;
  // Returns the number of swings scheduled.
  virtual int swing_hammer(const HammerRequest& request) = 0;
  virtual void set_panel_overrides(const OverrideFractions& panel) = 0;
  virtual void set_execution_mode(lsv2::ExecutionState mode) = 0;
  virtual void clear_errors() = 0;

  // The cutting process (docs/virtual-tnc.md, "Cutting process"). A machine without one (the
  // defaults here) refuses with InputError.
  // Sets up a machining job (refused while a program runs).
  virtual void set_up_job(const sim::CuttingJob& job);
  virtual void clear_job();
  // Adds a scripted event to the job; one without block or t_s fires at once.
  virtual void add_cutting_event(const sim::CuttingEvent& event);
  // "none", or "material=<name> tools=<n> tool=<T> engaged=<0|1> events=<fired>/<n>
  // chatter=<0|1> edge_factor=<f> failed=<0|1>" (the operator's `job` reply).
  virtual std::string job_status() const;
};

}  // namespace drivecal::tncserver
