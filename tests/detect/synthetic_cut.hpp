#pragma once
// Synthetic milling signals for the detector tests: a straight-fluted end mill (radius R, N
// teeth) cuts along a path of segments with known engagement (axial depth a, immersion angles
// φ_st … φ_ex, linearly interpolated along each segment). Per tooth j at immersion angle φ_j
// (Altintas' convention, φ from the feed frame's +Y, growing with time):
//
//   h_j = m_j · f_t · sin φ_j + (r_j − r_{j−m_j})   (m_j = 2 behind a broken tooth; r_j runout)
//   F_t = K_tc a h + K_te a,  F_r = K_rc a h + K_re a   (only where h_j > 0)
//   T = Σ F_t R,   F_x = Σ −F_t cos φ − F_r sin φ,   F_y = Σ F_t sin φ − F_r cos φ
//
// The "machine" uses the true coefficients (model factors away from the nominal), runout,
// the feed override (actual f_t = o·f_t,nominal), a broken tooth or a lost tip from a given time.
// The "estimate" is the true torque and |F_xy| through a low-pass (torque: second order, like a
// spindle speed loop; force: first order, like the compensated feed-drive estimate), delayed by
// the estimation delay, plus white noise (and an idle torque offset). The "virtual model" is a
// state table on a 5 ms nominal-time grid of path positions with the nominal coefficients, an
// intact tool and the nominal feed (revolution means and gains by central differences); the
// monitor-side alignment looks the state up at the position the machine had `assumed_delay_s`
// ago (floor to the grid, as a locator would).
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <vector>

#include "drivecal/detect/detector_sample.hpp"

namespace drivecal::detect::testing {

struct Segment {
  double length_m = 0.01;
  double a0_m = 0.0, a1_m = 0.0;        // axial depth at start and end (linear in between)
  double phi_st0 = 0.0, phi_st1 = 0.0;  // immersion angles at start and end
  double phi_ex0 = 0.0, phi_ex1 = 0.0;
  std::int64_t block = 0;  // NC block number
};

// Convenience segments.
Segment air(double length_m, std::int64_t block);
Segment slot(double length_m, double a_m, std::int64_t block);
// Constant engagement, immersion angles φ_st … φ_ex.
Segment cut(double length_m, double a_m, double phi_st, double phi_ex, std::int64_t block);
// From engagement `from` at its end to `to` at its start, over length (a ramp or a step).
Segment transition(double length_m, const Segment& from, const Segment& to, std::int64_t block);

struct CutOptions {
  int flutes = 2;
  double rpm = 1000.0;
  double radius_m = 0.010;
  double feed_per_tooth_m = 0.1e-3;
  double sample_rate_hz = 10000.0;
  // Nominal coefficients (Al7075-like) and the true/nominal factors.
  double Ktc = 796e6, Krc = 168e6, Kte = 27.7e3, Kre = 30.4e3;
  double true_factor_cutting = 1.10, true_factor_edge = 0.9;
  // Parallel-axis runout ρ at angle λ (the true tool; the virtual model has none): tooth j's
  // radius is R + ρ cos(j φ_p − λ) and h_j gains r_j − r_{j−m_j} (docs/cutting-model.md eq. 5).
  double runout_m = 5e-6;
  double runout_angle_rad = 0.7;
  // Estimate.
  double delay_s = 0.006;             // estimation delay (both channels)
  double assumed_delay_s = 0.006;     // what the monitor aligns with
  double torque_bandwidth_hz = 80.0;  // second-order low-pass (critically damped)
  double force_bandwidth_hz = 250.0;  // first-order low-pass
  double torque_noise_Nm = 0.05;
  double force_noise_N = 10.0;
  double idle_torque_Nm = 0.0;            // added to the torque estimate always
  double angle_offset_rad = 1.0;          // measured angle = tooth-0 angle + offset (mod 2π)
  bool angle_in_degrees_wrapped = false;  // report the angle wrapped to [0, 2π) (else unwrapped)
  double state_period_s = 0.005;
  double lookahead_s = 0.010;  // the reference's lookahead horizon (0: none)
  std::uint32_t seed = 1;
  int tool = 3;
  // Events.
  std::optional<double> breakage_t_s;  // tooth `broken_tooth` breaks at this time
  int broken_tooth = 1;
  std::optional<double> tip_loss_t_s;
  // Feed override o(t) (commanded, a function of time); the actual override follows it through
  // a first-order lag of `override_lag_s`; the sample reports the actual value aligned with the
  // reference when `report_actual_override`, else the commanded one.
  std::function<double(double)> override;
  double override_lag_s = 0.02;
  bool report_actual_override = true;
  // Wear: the true cutting factor grows by this per second of time in the cut.
  double wear_cutting_per_s = 0.0, wear_edge_per_s = 0.0;
};

struct SampleTruth {
  double t_s = 0.0;
  double true_torque_Nm = 0.0;
  double true_resultant_N = 0.0;
  bool engaged = false;
  double s_m = 0.0;
};

class SyntheticCut {
 public:
  SyntheticCut(std::vector<Segment> segments, CutOptions options);

  // Runs the whole path (plus `tail_s` of air at the end), calling f(sample, truth).
  void run(const std::function<void(const DetectorSample&, const SampleTruth&)>& f,
           double tail_s = 0.05);

  double path_length_m() const { return total_length_m_; }
  double nominal_speed_m_per_s() const;
  double revolution_s() const { return 60.0 / options_.rpm; }
  double tooth_period_s() const { return revolution_s() / options_.flutes; }
  // Time at which the nominal machine (override 1) reaches path position s.
  double nominal_time_at(double s_m) const { return s_m / nominal_speed_m_per_s(); }
  // Start of each segment along the path.
  double segment_start_m(std::size_t i) const { return starts_[i]; }
  // After a breakage: the first time the broken tooth enters the cut after the event (the start
  // of its first wholly missed pass); after a tip loss: the first sample with a tooth in the cut.
  // Recorded during run().
  std::optional<double> first_missed_pass_s() const { return first_missed_pass_s_; }
  const CutOptions& options() const { return options_; }

  struct Engagement {
    double a_m = 0.0, phi_st = 0.0, phi_ex = 0.0;
    std::int64_t block = 0;
    bool engaged() const { return a_m > 1e-9 && phi_ex > phi_st + 1e-9; }
  };
  Engagement engagement_at(double s_m) const;

 private:
  struct Loads {
    double torque_Nm = 0.0;
    double fx_N = 0.0, fy_N = 0.0;
    double resultant() const;
  };
  Loads loads(const Engagement& e, double tooth0_angle, double ft_m, double kc, double ke,
              int broken, bool tip_lost, bool nominal) const;
  void build_states();

  std::vector<Segment> segments_;
  std::vector<double> starts_;
  double total_length_m_ = 0.0;
  CutOptions options_;
  struct State {
    double s_m = 0.0;
    VirtualReference ref;
    std::int64_t block = 0;
  };
  std::vector<State> states_;
  double state_ds_m_ = 0.0;
  std::optional<double> first_missed_pass_s_;
};

// The false-alarm program (docs/detection.md, "Tests"): air, a gradual entry, an axial step up
// and down, radial steps to half and to 10 % immersion, an interrupted cut (air gap), a slot with
// feed override changes 100 → 60 → 130 → 100 %, an exit by retraction, air, an abrupt entry at
// full depth and a gradual exit. No breakage. `override_for` gives the override schedule of the
// slot with override changes for a cut of the given options.
std::vector<Segment> engagement_steps_program();
std::function<double(double)> engagement_steps_override(const CutOptions& options);

// Counts of a detector's events by type.
struct EventLog {
  struct Entry {
    int type = 0;
    double t_s = 0.0;
    int tooth = -1;
    double value = 0.0;
    std::int64_t block = 0;
  };
  std::vector<Entry> entries;
  int count(int type) const;
  std::optional<double> first_time(int type) const;
};

}  // namespace drivecal::detect::testing
