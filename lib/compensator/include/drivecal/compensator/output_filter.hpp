#pragma once
// The band limit of the estimate (docs/compensator.md, "Band limit of the estimate"): a
// fourth-order low-pass after the Kalman filter of kalman_design.hpp, two second-order sections
//
//   F(s) = ω₁² / (s² + (ω₁/Q) s + ω₁²) · ω₂² / (s² + √2 ω₂ s + ω₂²),  ω₁ = 2π f_c, ω₂ = r ω₁   (F1)
//
// discretised by the bilinear transform with each section's corner pre-warped, so that the
// discrete sections have the analogue gains at their corners; F(1) = 1 (the estimate of a constant
// load stays unbiased). With the random-walk load model the Kalman estimate is an integral of the
// (white) innovations: above its bandwidth |C| falls only as 1/f, and on the test plants more than
// half of the estimate's noise power lies above 500 Hz, where |C·G| < 0.1 and the estimate carries
// no force. F removes it; the tuner chooses f_c and Q with the process noise (a Q above 1/√2 lifts
// the response slightly before the corner, where the Kalman filter's |C·G| begins to droop).

#include <vector>

#include "drivecal/compensator/state_space.hpp"

namespace drivecal::compensator {

struct OutputFilterOptions {
  bool enabled = true;
  // Range of the corner f_c: [min_corner_hz, max_corner_fraction · Nyquist].
  double min_corner_hz = 50.0;
  double max_corner_fraction = 0.3;
  // Range of the first section's quality factor Q.
  double min_quality = 0.5;
  double max_quality = 1.0;
  // r: the second (Butterworth) section's corner over f_c; r · max_corner_fraction < 1.
  double second_section_ratio = 1.5;
  // The tuning's grid (docs/compensator.md, "Tuning"): corners as multiples of the bandwidth of
  // the Kalman filter without band limit, and qualities (all within the ranges above), each
  // with the process noise at the noise limit; then COBYLA in (log10(q/r), log10 f_c, Q) from the
  // best point with this many evaluations (≥ 0).
  std::vector<double> corner_over_bandwidth = {1.25, 1.5, 1.75, 2.0, 2.5, 3.0};
  std::vector<double> qualities = {0.5, 0.75, 1.0};
  int local_evaluations = 60;
  void validate() const;  // InputError naming the field
};

// (F1) at `sample_time_s`: 4 states, SISO. InputError unless 0 < f_c, r·f_c < Nyquist, Q > 0.
DiscreteStateSpace output_low_pass(double corner_hz, double quality, double second_section_ratio,
                                   double sample_time_s);

// `first` then `second` (the output of the first drives the second), states [x₁; x₂]:
//   A = [[A₁, 0], [B₂C₁, A₂]],  B = [B₁; B₂D₁],  C = [D₂C₁, C₂],  D = D₂D₁
// InputError for non-SISO systems or different sample times.
DiscreteStateSpace series(const DiscreteStateSpace& first, const DiscreteStateSpace& second);

}  // namespace drivecal::compensator
