#pragma once
// The plant of the feed-control tests (docs/afc.md, "Tests"): a cut along a path given in
// nominal time (100 % override) with steps in axial depth a_p and radial immersion φ = a_e/D,
//     L(o) = a_p · φ · (K_c · f_t · o + K_e)                                          (P1)
// the virtual model with (K_c, K_e), the "true" machine with (c_c·K_c, c_e·K_e); the override
// written reaches the feed after a dead time and a first-order lag (P2), times the operator's
// panel; the path advances in nominal time at the actual override. The measurement is the
// peak of the true load over the last spindle revolution, delayed by the estimator, with noise.

#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "drivecal/afc/feed_controller.hpp"

namespace drivecal::afc::test {

struct Segment {
  double duration_s = 1.0;     // nominal
  double axial_end_mm = 0.0;   // a_p at the end (ramp from the previous segment's end)
  double immersion_end = 0.0;  // φ = a_e / D at the end
  double ramp_s = 0.05;        // nominal time of the ramp at the segment's start
};

struct PlantOptions {
  double Kc_N_per_mm2 = 2500.0;  // lumped feed coefficient of (P1)
  double Ke_N_per_mm = 60.0;     // lumped edge coefficient
  double feed_per_tooth_mm = 0.06;
  double true_cutting_factor = 1.10;  // c_c
  double true_edge_factor = 1.25;     // c_e
  double delay_s = 0.04;              // (P2) dead time, written → feed
  double lag_s = 0.015;               // (P2) first-order time constant
  double revolution_s = 0.02;         // 3000 rev/min
  double estimation_delay_s = 0.006;
  double noise_fraction = 0.01;  // measurement noise, relative (1 σ)
  double dt_s = 0.0005;          // plant step
  double table_dt_s = 0.002;     // spacing of the virtual states (nominal)
  std::uint32_t seed = 7;
};

struct RunResult {
  std::vector<double> t_s, nominal_s, true_load, written, actual_override;
  std::vector<ControlMode> mode;  // per control step
  std::vector<Reaction> reactions;
  double machining_time_s = 0.0;  // real time to the end of the path
};

enum class Driver { kController, kConstantFeed };

class Plant {
 public:
  Plant(std::vector<Segment> segments, PlantOptions options);

  // Virtual state at nominal time t (100 % override).
  VirtualLoad virtual_at(double t_nominal_s) const;
  double true_load(double t_nominal_s, double override) const;
  double axial_mm(double t_nominal_s) const;
  double immersion(double t_nominal_s) const;
  double nominal_duration_s() const { return duration_s_; }
  const std::vector<VirtualLoad>& table() const { return table_; }
  // Segment index at nominal time t.
  std::size_t segment_at(double t_nominal_s) const;
  const std::vector<Segment>& segments() const { return segments_; }
  double segment_start_s(std::size_t i) const { return starts_[i]; }

  // Runs the path to its end. `panel(t)` is the operator's override (default 1).
  RunResult run(FeedController* controller, Driver driver,
                const std::function<double(double)>& panel = {}) const;

 private:
  std::vector<Segment> segments_;
  std::vector<double> starts_;
  PlantOptions options_;
  double duration_s_ = 0.0;
  std::vector<VirtualLoad> table_;
};

}  // namespace drivecal::afc::test
