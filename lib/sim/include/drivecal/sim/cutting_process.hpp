#pragma once
// virtual-tnc's cutting process (docs/virtual-tnc.md, "Cutting process"): the machine cuts the
// job's stock with the same engagement engine as the virtual model (workpiece::HeightField,
// cutting::MillingForceModel) but with its TRUE values: coefficient factors, runout, flank wear
// growing with cutting time, scripted tooth breakage / tip loss, and a 2-DOF tool-tip mode with
// regenerative chip thickness, so that chatter grows by itself when the cut is unstable.
//
// Timing: step() runs every machine step. The engagement is re-queried and the z-map swept at a
// lower rate (EngagementUpdateDefinition); the instantaneous forces are evaluated every step
// from the cached engagement, the true spindle angle and the feed per tooth of the actual table
// velocity. step() is noexcept and does not allocate; the z-map update may allocate inside
// OpenCV (at the engagement rate, not per step).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "drivecal/cutting/engagement.hpp"
#include "drivecal/cutting/milling_force.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/sim/random_source.hpp"

namespace drivecal::workpiece {
class HeightField;
}

namespace drivecal::sim {

// What the cutting process measures and applies (Signals::cutting).
struct CuttingSignals {
  bool active = false;                            // a job is set up
  bool engaged = false;                           // the cached engagement has material
  std::array<double, 3> force_on_workpiece_N{};   // true F_wp = −F_tool, machine frame
  double torque_Nm = 0.0;                         // true cutting torque on the spindle
  std::array<double, 3> dynamometer_N{};          // table dynamometer at the analog input
  std::array<double, 2> tool_tip_deflection_m{};  // tool-tip mode displacement X, Y
  double feed_per_tooth_m = 0.0;  // |P(t) − P(t − T)|: tip motion over the last tooth period
  double max_chip_thickness_m = 0.0;
  int cutting_teeth = 0;
  int tool = 0;                 // tool number in the spindle (0: none)
  double edge_factor = 1.0;     // flank wear of the tool in the spindle
  double cutting_factor = 1.0;  // wear factor on the cutting coefficients
  bool chatter = false;         // a chatter event is in effect
  int events_fired = 0;
  bool failed = false;  // the cut hit the fixture (below the stock bottom) or crashed
};

// Inputs of one step, all true (unmeasured) quantities at the start of the step.
struct CuttingInputs {
  Eigen::Vector3d tip_m{0.0, 0.0, 0.0};  // tool tip relative to the workpiece (axis positions)
  Eigen::Vector3d tip_velocity_m_per_s{0.0, 0.0, 0.0};
  // The NC's path velocity (interpolator setpoint): the feed direction of the engagement query
  // (the table velocity vibrates with the cut).
  Eigen::Vector3d path_velocity_m_per_s{0.0, 0.0, 0.0};
  double spindle_angle_rad = 0.0;  // true spindle angle, positive with M3 rotation
  double spindle_speed_rad_per_s = 0.0;
  int tool = 0;  // T word in effect
  long block_number = 0;
  double t_s = 0.0;
};

// Altintas–Budak zero-order stability (Manufacturing Automation, 2nd ed., §3.4): the lowest
// critical axial depth over all spindle speeds (the absolute minimum of the lobes) for a
// tool-tip mode with the given X/Y directions, N teeth, K_tc, K_r = K_rc/K_tc and immersion
// from φ_st to φ_ex (Altintas' angles: from +Y of the feed frame, clockwise; slotting 0 … π).
double zero_order_critical_depth_m(const ToolTipModeDefinition& x, const ToolTipModeDefinition& y,
                                   int flutes, double Ktc_N_per_m2, double Kr, double entry_rad,
                                   double exit_rad);

class CuttingProcess {
 public:
  // Throws InputError for a tool the machine cannot hold (more than cutting::kMaxFlutes) or a
  // stock the raster cannot cover.
  CuttingProcess(const MachineDefinition& definition, const CuttingJob& job);
  ~CuttingProcess();
  CuttingProcess(const CuttingProcess&) = delete;
  CuttingProcess& operator=(const CuttingProcess&) = delete;

  void step(const CuttingInputs& in) noexcept;
  const CuttingSignals& signals() const noexcept { return signals_; }
  // The reason of a failure ("" while none).
  const char* error() const noexcept { return error_.data(); }

  // Adds an event (between steps; may allocate). One with neither block nor t_s fires at the
  // next step.
  void add_event(const CuttingEvent& event);
  const CuttingJob& job() const noexcept { return job_; }
  // The true coefficients and tools the machine cuts with.
  const cutting::CuttingCoefficients& true_coefficients() const noexcept { return true_; }
  const cutting::Engagement& engagement() const noexcept { return engagement_; }
  const workpiece::HeightField& workpiece() const noexcept { return *field_; }
  // Number of engagement queries / z-map sweeps so far.
  std::int64_t engagement_updates() const noexcept { return updates_; }
  // Cutting time of tool `id` so far (the wear clock), s.
  double cutting_time_s(int tool_id) const noexcept;

 private:
  struct ToolState {
    cutting::Tool tool;  // with the machine's true runout
    cutting::MillingForceModel model;
    cutting::EdgeState edges;
    double cutting_time_s = 0.0;
  };
  struct Mode {  // one direction of the tool-tip oscillator, exact ZOH step
    Eigen::Matrix2d Ad = Eigen::Matrix2d::Identity();
    Eigen::Vector2d Bd = Eigen::Vector2d::Zero();
    Eigen::Vector2d x = Eigen::Vector2d::Zero();  // [q, q']
  };

  void fire_events(const CuttingInputs& in) noexcept;
  void set_mode(const ToolTipModeDefinition& x, const ToolTipModeDefinition& y) noexcept;
  void update_engagement(const CuttingInputs& in, ToolState& tool) noexcept;
  Eigen::Vector2d delayed_path(double delay_s) const noexcept;
  void fail(const char* what) noexcept;
  void measure(const Eigen::Vector3d& force_on_workpiece_N) noexcept;

  CuttingDefinition definition_;
  CuttingJob job_;
  double step_s_;
  cutting::CuttingCoefficients true_;
  std::vector<ToolState> tools_;
  std::unique_ptr<workpiece::HeightField> field_;
  cutting::Engagement engagement_;
  std::vector<char> fired_;  // per job event
  std::vector<char> ended_;  // per job event (chatter end)

  // Tool in the spindle and z-map bookkeeping.
  int tool_index_ = -1;
  int tool_number_ = -1;
  Eigen::Vector3d swept_to_m_{0.0, 0.0, 0.0};
  Eigen::Vector2d feed_direction_{1.0, 0.0};
  double since_update_s_ = 0.0;
  std::int64_t updates_ = 0;

  // Tool-tip dynamics and the delay line of its deflection (one entry per step).
  bool rigid_ = false;
  Mode mode_x_, mode_y_;
  std::vector<Eigen::Vector2d> history_;  // tool-tip path P = tip_xy + q, one per step
  bool history_started_ = false;
  std::size_t history_head_ = 0;  // index of the newest entry
  int chatter_events_ = 0;

  // Dynamometer.
  RandomSource noise_;
  double dyn_alpha_ = 1.0;
  double dyn_lsb_N_ = 0.0;
  std::array<double, 3> dyn_filtered_N_{};

  std::array<char, 256> error_{};
  CuttingSignals signals_;
};

}  // namespace drivecal::sim
