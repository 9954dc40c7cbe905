#pragma once
// Shared set-up of the cutting tests: a D20 two-flute end mill slotting Al7075-T6 under the
// seed paper's Fig. 3 conditions (axial depth 4 mm, radial 20 mm, 0.2 mm/tooth, 1000 rev/min).

#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "drivecal/nc/program.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/machine.hpp"

namespace drivecal::sim::testing {

// Altintas, Manufacturing Automation (2nd ed.), Al7075-T6 with a carbide end mill.
inline cutting::CuttingCoefficients al7075() {
  cutting::CuttingCoefficients c;
  c.Ktc_N_per_m2 = 796e6;
  c.Krc_N_per_m2 = 168e6;
  c.Kac_N_per_m2 = 222e6;
  c.Kte_N_per_m = 27.7e3;
  c.Kre_N_per_m = 30.8e3;
  c.Kae_N_per_m = 1.8e3;
  return c;
}

inline cutting::Tool d20(int flutes = 2, double helix_deg = 30.0) {
  cutting::Tool t;
  t.id = 1;
  t.name = "D20 test end mill";
  t.diameter_m = 0.020;
  t.flutes = flutes;
  t.helix_angle_rad = helix_deg * std::numbers::pi / 180.0;
  t.flute_length_m = 0.030;
  return t;
}

// Stock 0 … 200 × −30 … 30 × −20 … 0 mm.
inline CuttingJob slot_job(const cutting::Tool& tool = d20()) {
  CuttingJob job;
  job.stock.min_m = {0.0, -0.030, -0.020};
  job.stock.max_m = {0.200, 0.030, 0.0};
  job.resolution_m = 0.25e-3;
  job.material.name = "Al7075-T6";
  job.material.coefficients = al7075();
  job.tools.tools = {tool};
  return job;
}

// True = nominal: factors 1, no runout, no wear, rigid tool tip, no dynamometer noise.
inline MachineDefinition ideal_cutting_machine() {
  MachineDefinition d = default_machine();
  d.cutting.coefficient_factors = CoefficientFactors{};
  d.cutting.runout_um = 0.0;
  d.cutting.wear = {0.0, 0.0};
  d.cutting.tool_tip.rigid = true;
  d.cutting.dynamometer.noise_std_N = 0.0;
  return d;
}

// A straight slot along +X at depth 4 mm from outside the stock (x = −15 mm) to x_end_mm.
inline std::string slot_program(double x_end_mm, double rpm = 1000.0, int flutes = 2,
                                double feed_per_tooth_mm = 0.2, double depth_mm = 4.0) {
  const double feed = feed_per_tooth_mm * flutes * rpm;
  return "%SLOT G71 *\nN10 G90 G17 *\nN20 T1 M6 *\nN30 S" + std::to_string(rpm) +
         " M3 *\nN40 G00 X-15 Y0 Z5 *\nN50 G01 Z" + std::to_string(-depth_mm) +
         " F1000 *\nN60 G01 X" + std::to_string(x_end_mm) + " F" + std::to_string(feed) +
         " *\nN70 G00 Z5 *\nN80 M5 *\nN90 M30 *\nN99999 %SLOT G71 *\n";
}

inline void load_and_start(Machine& m, const std::string& text) {
  m.load_program(nc::parse_program(text, "SLOT.I", m.setpoint_mm()));
  m.cycle_start();
}

// Steps until `done` or `max_s` of simulated time; calls `each` after every step.
inline void run_until(Machine& m, double max_s, const std::function<bool()>& done,
                      const std::function<void()>& each = {}) {
  const double end = m.time_s() + max_s;
  while (m.time_s() < end && !done()) {
    m.step();
    if (each) each();
  }
}

inline double true_x_mm(const Machine& m) { return m.drive(0).truth().table_position_mm; }

}  // namespace drivecal::sim::testing
