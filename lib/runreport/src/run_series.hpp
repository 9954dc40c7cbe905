#pragma once
// Internal: data preparation of the run plots (exposed to tests/runreport).

#include <cstddef>
#include <utility>
#include <vector>

namespace drivecal::runreport::detail {

// Cumulative path length of the tool-centre positions, same unit as x/y/z. Non-finite positions
// add nothing (the length holds).
std::vector<double> path_length(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& z);

// Linear interpolation of (t, v) at `query` (t non-decreasing); clamped at the ends; NaN if t is
// empty.
double interpolate(const std::vector<double>& t, const std::vector<double>& v, double query);

// At most max_points points: unchanged if short enough, else per bucket of consecutive points
// its minimum and maximum (in x order), so that peaks survive. NaN y stays NaN (a gap).
std::pair<std::vector<double>, std::vector<double>> envelope(const std::vector<double>& x,
                                                             const std::vector<double>& y,
                                                             std::size_t max_points);

// sqrt(a² + b²) elementwise.
std::vector<double> hypot(const std::vector<double>& a, const std::vector<double>& b);

// v · factor elementwise.
std::vector<double> scaled(const std::vector<double>& v, double factor);

// Whether v holds at least one finite value.
bool any_finite(const std::vector<double>& v);

}  // namespace drivecal::runreport::detail
