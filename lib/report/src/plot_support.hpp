#pragma once
// Data preparation shared by the domain plots: grids, phase with breaks at the ±180° wrap, NaN
// breaks at gaps of a time series, number formatting for titles and labels.

#include <complex>
#include <string>
#include <vector>

#include "drivecal/identify/estimate.hpp"
#include "drivecal/report/figure.hpp"

namespace drivecal::report::detail {

// n ≥ 2 logarithmically spaced values from lo to hi (0 < lo < hi).
std::vector<double> log_grid(double lo, double hi, int n);

// The decade range [10^floor(log10 lo), 10^ceil(log10 hi)] around positive values lo ≤ hi.
Range decade_range(double lo, double hi);
// A log axis range around positive lo ≤ hi with 5 % of the span (in decades) as margin, as
// write_png chooses it for data alone: points do not sit on the frame.
Range log_range(double lo, double hi);

// x and y with a NaN point inserted between neighbours whose y jumps by more than `jump`
// (e.g. 180° for a wrapped phase), so that a line does not cross the plot at a wrap.
void break_at_jumps(const std::vector<double>& x, const std::vector<double>& y, double jump,
                    std::vector<double>& x_out, std::vector<double>& y_out);

// Indices i where a new stroke starts in a thinned time series: t[i] − t[i−1] is more than
// `factor` times the median step.
std::vector<bool> gap_starts(const std::vector<double>& t, double factor = 10.0);

// Copies `values` with a NaN inserted before every index where starts[i] is true. Applied to
// every coordinate of a series alike, so its points stay paired.
std::vector<double> with_breaks(const std::vector<double>& values, const std::vector<bool>& starts);

// Times with every gap (starts[i]) shortened to `gap_steps` median steps, so that strokes separated
// by long rests sit side by side on a time axis.
std::vector<double> close_gaps(const std::vector<double>& t, const std::vector<bool>& starts,
                               double gap_steps = 5.0);

std::vector<double> magnitude(const std::vector<std::complex<double>>& values);
std::vector<double> phase_deg(const std::vector<std::complex<double>>& values);

// Significant digits: fmt(298.7) = "299", fmt(9.81) = "9.81", fmt(0.000412) = "4.12e-4" (plain
// from 0.001 to 99999, else a short exponent).
std::string fmt(double value, int significant = 3);
// "0.412 ± 0.0031" (the standard deviation to two digits; "± ∞" when the data cannot tell it).
std::string fmt(const identify::Estimate& estimate);

// A series from x, y with the given style.
Series make_series(std::vector<double> x, std::vector<double> y, std::string label, Colour colour,
                   SeriesStyle style = SeriesStyle::line, double line_width = 2.0);
// A horizontal line y = value over [x0, x1].
Series horizontal_line(double value, double x0, double x1, std::string label, Colour colour,
                       SeriesStyle style = SeriesStyle::dashed);

}  // namespace drivecal::report::detail
