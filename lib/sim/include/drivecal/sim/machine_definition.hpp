#pragma once
// The true parameters of the simulated machine (virtual-tnc): what `--machine FILE` reads and
// `--print-default-machine` prints. docs/virtual-tnc.md describes every field with its unit.
//
// Each feed axis is a ball-screw drive: motor rotor + coupling hub (J_1), coupling torsion,
// screw + screw-side hub (J_2), screw–nut axial stiffness, table mass, and the structure the drive
// is mounted on (a frame on a base that stands on its mounts). Friction is LuGre on the screw in
// motor-side units. Control: position P (+ velocity feed-forward), velocity PI, current PI on an
// R–L motor with back-EMF and a voltage limit.

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/physics/lugre.hpp"

namespace drivecal::sim {

inline constexpr int kAxisCount = 3;  // X, Y, Z
inline constexpr std::array<const char*, kAxisCount> kAxisNames = {"X", "Y", "Z"};

// A permanent-magnet servo motor in its q-axis equivalent: T_m = K_t·i and back-EMF K_t·Ω
// (SI: the back-EMF constant in V·s/rad equals K_t in N·m/A).
struct MotorDefinition {
  double torque_constant_Nm_per_A = 1.2;  // K_t (true value)
  double resistance_ohm = 1.0;            // R
  double inductance_H = 0.008;            // L
  double rotor_inertia_kgm2 = 0.0017;     // rotor alone
  double voltage_limit_V = 400.0;         // |u| ≤ this (converter limit, q-axis equivalent)
  double torque_limit_Nm = 24.0;          // current command limited to torque_limit / K_t
};

// The coupling between motor and screw: two hubs and a torsional spring-damper.
struct CouplingDefinition {
  double motor_hub_inertia_kgm2 = 0.0003;
  double screw_hub_inertia_kgm2 = 0.0002;
  double torsional_stiffness_Nm_per_rad = 3.0e4;
  double torsional_damping_Nms_per_rad = 0.6;
};

// Ball screw and nut. The axial spring lumps screw shaft, thrust bearings, balls and nut.
struct ScrewDefinition {
  double lead_mm = 10.0;    // l (true value)
  double efficiency = 0.9;  // η (true value): screw torque = l/(2π)·F_axial/η
  double inertia_kgm2 = 0.0012;
  double axial_stiffness_N_per_m = 1.74e8;
  double axial_damping_Ns_per_m = 1.2e4;
};

struct TableDefinition {
  double mass_kg = 300.0;         // table, nut and what rides on it
  double constant_force_N = 0.0;  // permanent load (net weight of a vertical axis), contract sign
};

// The machine structure carrying this drive: a frame (bed, saddle or column) to which the motor,
// bearings and guideways are fixed, elastically joined to a base that stands on its mounts.
struct StructureDefinition {
  double frame_mass_kg = 380.0;
  double frame_stiffness_N_per_m = 6.41e7;  // frame to base
  double frame_damping_Ns_per_m = 2.5e4;
  double base_mass_kg = 3000.0;
  double mount_stiffness_N_per_m = 3.74e8;  // base to floor
  double mount_damping_Ns_per_m = 6.0e4;
};

// LuGre friction of the drive (screw bearings, nut, guideways) acting on the screw, in motor-side
// units. `negative` applies for v < 0; its σ0, σ1 are those of `positive` (one bristle state).
struct FrictionDefinition {
  physics::LuGreParameters positive;
  physics::LuGreParameters negative;
  bool direction_dependent() const;  // the static parameters differ between directions
  physics::DirectionalLuGreParameters lugre() const { return {positive, negative}; }
};

struct EncoderDefinition {
  std::int64_t counts_per_rev = 1 << 20;  // motor encoder resolution (angle quantisation)
};

// Current measurement: white noise plus ADC quantisation (rounding to the LSB).
struct CurrentSensorDefinition {
  double noise_std_A = 0.01;
  double lsb_A = 0.005;
};

struct CurrentControllerDefinition {        // PI, runs every internal step
  double p_gain_V_per_A = 50.27;            // K_p,i (default L·2π·1 kHz)
  double integral_gain_V_per_A_s = 6283.2;  // K_i,i (default R·2π·1 kHz)
};

struct VelocityControllerDefinition {      // PI at the velocity loop rate
  double p_gain_A_s_per_rad = 1.6;         // K_p,v
  double integral_gain_A_per_rad = 160.0;  // K_i,v
  double filter_hz = 3000.0;               // first-order low-pass on the measured velocity
};

struct PositionControllerDefinition {     // P at the position loop rate
  double kv_per_s = 30.0;                 // K_v: velocity command per following error
  double velocity_feedforward = 1.0;      // fraction of the setpoint velocity fed forward
  double following_error_limit_mm = 5.0;  // larger following error: NC stop with an error
};

// What the machine's documentation says (reported to drivecal as capture attributes); may
// differ from the true values above.
struct DatasheetDefinition {
  double torque_constant_Nm_per_A = 1.2;
  double screw_lead_mm = 10.0;
  double efficiency = 0.9;
};

struct AxisLimitsDefinition {
  double travel_min_mm = -300.0;  // software limit switches
  double travel_max_mm = 300.0;
  double home_mm = 0.0;                        // position at power-on
  double max_velocity_mm_per_min = 30000.0;    // rapid traverse of this axis
  double max_acceleration_mm_per_s2 = 2500.0;  // interpolator limit of this axis
  double jerk_filter_time_s = 0.010;           // interpolator jerk filter of this axis
};

struct AxisDefinition {
  std::string name = "X";
  DatasheetDefinition datasheet;
  MotorDefinition motor;
  CouplingDefinition coupling;
  ScrewDefinition screw;
  TableDefinition table;
  StructureDefinition structure;
  FrictionDefinition friction;
  EncoderDefinition encoder;
  CurrentSensorDefinition current_sensor;
  CurrentControllerDefinition current_controller;
  VelocityControllerDefinition velocity_controller;
  PositionControllerDefinition position_controller;
  AxisLimitsDefinition limits;

  // Equivalent inertia at the motor, J_e = J_1 + J_2 + m_t·(l/2π)² (seed paper eq. 1).
  double equivalent_inertia_kgm2() const;
};

struct SpindleDefinition {
  MotorDefinition motor{0.3, 0.25, 0.002, 0.008, 450.0, 21.0};
  double inertia_kgm2 = 0.004;  // spindle shaft, tool holder and tool (added to the rotor)
  physics::LuGreParameters friction{0.25, 0.3, 5.0, 0.0008, 2000.0, 0.5};  // bearings, seals
  EncoderDefinition encoder{1 << 20};
  CurrentSensorDefinition current_sensor{0.02, 0.02};
  CurrentControllerDefinition current_controller{12.57, 1570.8};
  VelocityControllerDefinition speed_controller{6.0, 180.0, 500.0};
  double max_speed_rpm = 12000.0;
  double max_acceleration_rpm_per_s = 8000.0;  // ramp of the speed command
};

enum class PulseShape { kHalfSine, kHertz };

// A hammer tip. `pulse_width_s` is the contact time at the hammer's reference force; a Hertz
// contact gets shorter for harder hits (τ ∝ F^(−1/6)), a half-sine keeps its width.
struct HammerTipDefinition {
  std::string name;
  double pulse_width_s = 0.0006;
  PulseShape shape = PulseShape::kHertz;
};

struct HammerDefinition {
  std::vector<HammerTipDefinition> tips = {{"steel", 0.00025, PulseShape::kHertz},
                                           {"hard_plastic", 0.0006, PulseShape::kHertz},
                                           {"soft_plastic", 0.0012, PulseShape::kHertz},
                                           {"rubber", 0.003, PulseShape::kHalfSine}};
  std::string tip = "hard_plastic";  // the tip mounted
  double reference_force_N = 500.0;  // force at which each tip's pulse_width_s holds
  double direction = 1.0;            // +1: hits push the table toward negative (positive T_c)
  // The operator's swing: a machine-tool modal hammer (PCB 086D05 class) hits with 1-5 kN; a
  // weaker blow leaves the response above a few hundred Hz in the current noise.
  double peak_force_N = 1500.0;      // median strength
  double peak_force_spread = 0.25;   // log-normal spread (standard deviation of ln F)
  double pulse_width_spread = 0.05;  // log-normal spread of the contact time
  double double_hit_probability = 0.05;
  double double_hit_delay_min_s = 0.002;  // second contact after the first one's start
  double double_hit_delay_max_s = 0.008;
  double double_hit_ratio_min = 0.15;  // second peak over the first
  double double_hit_ratio_max = 0.5;
  double overload_probability = 0.03;
  double overload_factor_min = 1.3;  // an overload hit peaks at this many full scales
  double overload_factor_max = 2.2;
  // The force sensor and its conditioning.
  double sensor_full_scale_N = 10000.0;  // clipped here (ADC range of the analog input)
  double sensor_noise_std_N = 0.5;

  const HammerTipDefinition* find_tip(const std::string& name) const;
};

// The analog input of the control the hammer's force sensor is wired to.
struct AnalogInputDefinition {
  int bits = 16;                  // over ±sensor_full_scale_N
  double anti_alias_hz = 5000.0;  // second-order Butterworth low-pass before sampling
};

struct ControlRatesDefinition {
  double velocity_loop_rate_hz = 10000.0;  // divides step_rate_hz
  double position_loop_rate_hz = 5000.0;   // divides velocity_loop_rate_hz; also the NC rate
};

struct InterpolatorDefinition {
  double max_feed_mm_per_min = 20000.0;  // F is clamped to this
  double corner_angle_deg = 2.0;         // junctions turning less than this keep their speed
};

// Idealisations for tests; a real machine has all of them on.
struct SwitchesDefinition {
  bool friction = true;      // LuGre friction of the feed drives and the spindle
  bool sensor_noise = true;  // current and force sensor noise
  bool quantisation = true;  // encoders, current ADC, analog input
};

// --- cutting process (docs/virtual-tnc.md, "Cutting process") --------------------------------

// What the machine's TRUE cutting coefficients are relative to the nominal material data the job
// (and the virtual model) is told: K_true = factor · K_nominal, per coefficient.
struct CoefficientFactors {
  double Ktc = 1.0, Krc = 1.0, Kac = 1.0;  // cutting coefficients
  double Kte = 1.0, Kre = 1.0, Kae = 1.0;  // edge coefficients
};

// One direction of the tool-tip structural mode (spindle, holder and tool lumped at the tip):
// m q'' + c q' + k q = F_tool, k = stiffness, ω_n = 2π f_n, c = 2 ζ k / ω_n.
struct ToolTipModeDefinition {
  double natural_frequency_hz = 1200.0;
  double damping_ratio = 0.05;
  double stiffness_N_per_m = 8.0e7;
};

struct ToolTipDefinition {
  bool rigid = false;       // true: no tool-tip dynamics (no regeneration)
  ToolTipModeDefinition x;  // X direction
  ToolTipModeDefinition y;  // Y direction
};

// Flank wear: the edge (rubbing) coefficients and, more slowly, the cutting coefficients grow
// with the time the tool has cut: factor = 1 + rate · cutting time.
struct WearDefinition {
  double edge_factor_per_min = 0.05;
  double cutting_factor_per_min = 0.005;
};

// What a scripted chatter event ("the tool holder loosens") does to the tool-tip mode unless
// the event says otherwise: k → stiffness_factor · k (mass kept, so f_n → √factor · f_n),
// ζ → damping_ratio.
struct ChatterEventDefinition {
  double stiffness_factor = 0.4;
  double damping_ratio = 0.025;
};

// The table dynamometer (Kistler-type, charge amplifier wired to analog inputs): force on the
// workpiece through a first-order low-pass, noise, clipping at full scale and quantisation.
struct DynamometerDefinition {
  double bandwidth_hz = 3000.0;  // first-order cut-off; 0: no filter
  double noise_std_N = 0.5;
  double full_scale_N = 20000.0;  // ± range of the analog input
  int bits = 16;                  // ADC over ± full scale
};

// When the machine re-queries the cutter–workpiece engagement and sweeps the z-map: once the
// tip moved move_fraction · raster resolution since the last update, or after max_period_s.
struct EngagementUpdateDefinition {
  double max_period_s = 0.002;
  double move_fraction = 0.5;
  int axial_slices = 16;
};

struct CuttingDefinition {
  // Absent: each factor is 1 ± (3 … 15 %), sign and size drawn from the machine seed.
  std::optional<CoefficientFactors> coefficient_factors;
  double runout_um = 5.0;                  // true radial runout of every tool (holder, spindle)
  std::optional<double> runout_angle_deg;  // absent: drawn from the seed
  WearDefinition wear;
  ToolTipDefinition tool_tip;
  ChatterEventDefinition chatter_event;
  DynamometerDefinition dynamometer;
  EngagementUpdateDefinition engagement;
  double min_spindle_rpm = 60.0;  // below this the spindle does not cut (delay line sizing)
};

struct MachineDefinition {
  std::string name = "virtual-tnc 3-axis vertical machining centre";
  double step_rate_hz = 20000.0;  // fixed internal integration step, ≥ 20 kHz
  std::uint64_t seed = 1;         // of every noise source and of the operator's randomness
  ControlRatesDefinition control;
  std::array<AxisDefinition, kAxisCount> axes;
  SpindleDefinition spindle;
  HammerDefinition hammer;
  AnalogInputDefinition analog_input;
  InterpolatorDefinition interpolator;
  SwitchesDefinition switches;
  CuttingDefinition cutting;

  double step_s() const { return 1.0 / step_rate_hz; }
  // Throws drivecal::InputError naming the offending field by its JSON path (e.g.
  // "axes.X.screw.lead_mm"); the same checks as machine_from_json.
  void validate() const;
};

// The factors and runout angle in effect (the definition's, or those drawn from the seed).
CoefficientFactors resolved_coefficient_factors(const MachineDefinition& definition);
double resolved_runout_angle_rad(const MachineDefinition& definition);

// The built-in machine (docs/virtual-tnc.md, "Default machine"): X modes near 40, 64, 175 Hz.
MachineDefinition default_machine();

// Format "drivecal-machine", format_version 1. Every field is written.
nlohmann::json to_json(const MachineDefinition& definition);
// Reads and validates a definition. Fields may be omitted (defaults of default_machine(), axis by
// axis); unknown fields are rejected; errors are InputError with where = "SOURCE: field 'PATH'".
MachineDefinition machine_from_json(const nlohmann::json& json, const std::string& source);

}  // namespace drivecal::sim
