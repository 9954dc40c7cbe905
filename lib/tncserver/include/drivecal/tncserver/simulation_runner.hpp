#pragma once
// The simulation thread of virtual-tnc (docs/lsv2.md, "Pacing"; docs/virtual-tnc.md): owns the
// sim::Machine, steps it paced to the wall clock (times --realtime-factor), samples every scope
// signal at the 100 us base rate into the SampleRing, runs the OEM PLC cycle (block number,
// override words, watchdog) about once per millisecond, applies queued commands (select,
// start, stop, hammer, panel, keys) between steps, and publishes the ControlSnapshot.
//
// Sampling: frame k is taken after the first step that reaches k * 100 us (within half a
// step); at the default 20 kHz step rate that is every second step, exactly. If the machine
// cannot keep up with the wall clock it falls behind by at most max_lag_s and then runs slower
// than real time (logged) instead of racing to catch up.

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <random>
#include <thread>
#include <vector>

#include "drivecal/sim/machine.hpp"
#include "drivecal/tncserver/machine_link.hpp"
#include "drivecal/tncserver/oem_plc.hpp"
#include "drivecal/tncserver/sample_ring.hpp"

namespace drivecal::tncserver {

struct SimulationOptions {
  double realtime_factor = 1.0;  // simulated seconds per wall-clock second, (0, 100]
  double ring_seconds = 12.0;    // scope history in simulated seconds (>= 10 s guaranteed)
  double max_lag_s = 0.25;       // how far the simulation may fall behind the wall clock
  double loop_period_s = 0.001;  // pacing loop period (PLC cycle, snapshot)
  void validate() const;         // throws InputError naming the field
};

// Converts one machine state into a ring frame (raw scope values); `lead_mm` per axis turns
// motor speed into the axis feed of "v ist" (the control's configured screw lead).
ScopeFrame make_scope_frame(const sim::Signals& signals, const std::array<double, 3>& lead_mm,
                            const lsv2::Bytes& plc_override_words) noexcept;

class SimulationRunner final : public MachineLink {
 public:
  SimulationRunner(const sim::MachineDefinition& definition, OemPlc& plc,
                   SimulationOptions options = {});
  ~SimulationRunner() override;
  SimulationRunner(const SimulationRunner&) = delete;
  SimulationRunner& operator=(const SimulationRunner&) = delete;

  // Starts / stops the thread. Without the thread, commands run directly on the caller's
  // thread and advance() moves the simulation (tests).
  void start();
  void stop() noexcept;
  bool running() const noexcept { return thread_.joinable(); }
  // Steps the simulation by `sim_seconds` on the caller's thread (only while not running).
  void advance(double sim_seconds);

  const sim::MachineDefinition& definition() const noexcept { return definition_; }
  const SimulationOptions& options() const noexcept { return options_; }

  // MachineLink
  ControlSnapshot snapshot() const override;
  const SampleRing& ring() const override { return ring_; }
  bool wait_for_frames(std::uint64_t end, std::chrono::steady_clock::duration timeout) override;
  std::size_t select_program(const std::string& path, const std::string& text) override;
  void cycle_start() override;
  void cycle_stop() override;
  int swing_hammer(const HammerRequest& request) override;
  void set_panel_overrides(const OverrideFractions& panel) override;
  void set_execution_mode(lsv2::ExecutionState mode) override;
  void clear_errors() override;
  void set_up_job(const sim::CuttingJob& job) override;
  void clear_job() override;
  void add_cutting_event(const sim::CuttingEvent& event) override;
  std::string job_status() const override;

  // The machine itself, for tests that run without the thread (advance()).
  const sim::Machine& machine() const noexcept { return *machine_; }

 private:
  struct Command {
    std::function<void()> apply;
    std::promise<void> done;
  };
  struct PendingSwing {  // (not sim::HammerSwing: its optional tip string is not needed here)
    double at_s;
    int axis;
    std::optional<double> peak_force_N;
    std::optional<bool> double_hit;
    std::optional<bool> overload;
  };

  // Runs `f` between two steps (on the simulation thread, or directly when not running).
  void run_between_steps(std::function<void()> f);
  void run_between_steps_const(const std::function<void()>& f) const {
    const_cast<SimulationRunner*>(this)->run_between_steps(f);
  }
  void loop();
  void apply_commands();
  void step_once();
  void plc_cycle();
  void publish_snapshot();
  void note_faults();
  void flush_frames();

  sim::MachineDefinition definition_;
  OemPlc& plc_;
  SimulationOptions options_;
  std::unique_ptr<sim::Machine> machine_;
  SampleRing ring_;
  std::array<double, 3> lead_mm_{};

  // Simulation-thread state.
  std::vector<ScopeFrame> frame_batch_;
  std::uint64_t next_sample_ = 0;  // index of the next base sample
  lsv2::Bytes plc_words_;          // W1010..W1017 as of the last PLC cycle
  std::deque<PendingSwing> swings_;
  std::mt19937_64 operator_random_;
  OverrideFractions panel_;
  OverrideFractions applied_{-1.0, -1.0, -1.0};
  bool plc_link_active_ = false;
  std::string program_path_;
  std::size_t program_blocks_ = 0;
  lsv2::ExecutionState mode_ = lsv2::ExecutionState::kManual;
  std::vector<NcErrorEntry> errors_;
  sim::ProgramState last_state_ = sim::ProgramState::kIdle;
  bool lag_logged_ = false;

  mutable std::mutex snapshot_mutex_;
  ControlSnapshot snapshot_;

  std::mutex command_mutex_;
  std::deque<std::shared_ptr<Command>> commands_;
  std::mutex direct_mutex_;  // serialises direct execution while not running
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace drivecal::tncserver
