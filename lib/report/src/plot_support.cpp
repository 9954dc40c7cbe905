#include "plot_support.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

namespace drivecal::report::detail {
namespace {
constexpr int kMinPlainExponent = -3;  // 0.001 … 99999 are written plainly
constexpr int kMaxPlainExponent = 4;
}  // namespace

std::vector<double> log_grid(double lo, double hi, int n) {
  std::vector<double> grid(static_cast<std::size_t>(std::max(n, 2)));
  const double a = std::log10(lo);
  const double b = std::log10(hi);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    grid[i] = std::pow(10.0, a + (b - a) * static_cast<double>(i) / (grid.size() - 1));
  }
  grid.front() = lo;
  grid.back() = hi;
  return grid;
}

Range decade_range(double lo, double hi) {
  double a = std::floor(std::log10(lo));
  double b = std::ceil(std::log10(hi));
  if (b - a < 1.0) b = a + 1.0;
  return {std::pow(10.0, a), std::pow(10.0, b)};
}

Range log_range(double lo, double hi) {
  const double a = std::log10(lo);
  const double b = std::log10(hi);
  const double margin = 0.05 * std::max(b - a, 0.2);
  if (std::floor(b + margin) < a - margin) return decade_range(lo, hi);  // no decade inside
  return {std::pow(10.0, a - margin), std::pow(10.0, b + margin)};
}

void break_at_jumps(const std::vector<double>& x, const std::vector<double>& y, double jump,
                    std::vector<double>& x_out, std::vector<double>& y_out) {
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  x_out.clear();
  y_out.clear();
  for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (i > 0 && std::abs(y[i] - y[i - 1]) > jump) {
      x_out.push_back(kNaN);
      y_out.push_back(kNaN);
    }
    x_out.push_back(x[i]);
    y_out.push_back(y[i]);
  }
}

std::vector<bool> gap_starts(const std::vector<double>& t, double factor) {
  std::vector<bool> starts(t.size(), false);
  if (t.size() < 3) return starts;
  std::vector<double> steps;
  steps.reserve(t.size() - 1);
  for (std::size_t i = 1; i < t.size(); ++i) steps.push_back(t[i] - t[i - 1]);
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  if (!(median > 0.0)) return starts;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const double dt = steps[i - 1];
    starts[i] = dt > factor * median || dt < 0.0;  // a gap, or time running back (new stroke)
  }
  return starts;
}

std::vector<double> with_breaks(const std::vector<double>& values,
                                const std::vector<bool>& starts) {
  std::vector<double> out;
  out.reserve(values.size() + 16);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i < starts.size() && starts[i]) out.push_back(std::numeric_limits<double>::quiet_NaN());
    out.push_back(values[i]);
  }
  return out;
}

std::vector<double> close_gaps(const std::vector<double>& t, const std::vector<bool>& starts,
                               double gap_steps) {
  std::vector<double> steps;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (i >= starts.size() || !starts[i]) steps.push_back(t[i] - t[i - 1]);
  }
  double median = 0.0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    median = steps[steps.size() / 2];
  }
  std::vector<double> out(t.size());
  double shift = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i > 0 && i < starts.size() && starts[i]) {
      shift += (t[i] - t[i - 1]) - gap_steps * median;
    }
    out[i] = t[i] - shift;
  }
  return out;
}

std::vector<double> magnitude(const std::vector<std::complex<double>>& values) {
  std::vector<double> out(values.size());
  std::transform(values.begin(), values.end(), out.begin(),
                 [](const std::complex<double>& v) { return std::abs(v); });
  return out;
}

std::vector<double> phase_deg(const std::vector<std::complex<double>>& values) {
  std::vector<double> out(values.size());
  std::transform(values.begin(), values.end(), out.begin(), [](const std::complex<double>& v) {
    return std::arg(v) * 180.0 / std::numbers::pi;
  });
  return out;
}

std::string fmt(double value, int significant) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
  if (value == 0.0) return "0";
  char buffer[64];
  const int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
  if (exponent >= kMinPlainExponent && exponent <= kMaxPlainExponent) {
    if (exponent < significant) {
      std::snprintf(buffer, sizeof buffer, "%.*g", significant, value);
    } else {  // an integer: rounded to the significant digits, without %g's exponent
      const double unit = std::pow(10.0, exponent + 1 - significant);
      std::snprintf(buffer, sizeof buffer, "%.0f", std::round(value / unit) * unit);
    }
    return buffer;
  }
  // Scientific without %g's "e+04": mantissa with the significant digits, then "e4".
  double mantissa = value / std::pow(10.0, exponent);
  int e = exponent;
  const double rounding = std::pow(10.0, significant - 1);
  if (std::abs(std::round(mantissa * rounding) / rounding) >= 10.0) {
    mantissa /= 10.0;
    ++e;
  }
  std::snprintf(buffer, sizeof buffer, "%.*fe%d", std::max(significant - 1, 0), mantissa, e);
  return buffer;
}

std::string fmt(const identify::Estimate& estimate) {
  const std::string std_text = std::isfinite(estimate.std) ? fmt(estimate.std, 2) : "∞";
  return fmt(estimate.value, 4) + " ± " + std_text;
}

Series make_series(std::vector<double> x, std::vector<double> y, std::string label, Colour colour,
                   SeriesStyle style, double line_width) {
  Series s;
  s.x = std::move(x);
  s.y = std::move(y);
  s.label = std::move(label);
  s.colour = colour;
  s.style = style;
  s.line_width = line_width;
  return s;
}

Series horizontal_line(double value, double x0, double x1, std::string label, Colour colour,
                       SeriesStyle style) {
  return make_series({x0, x1}, {value, value}, std::move(label), colour, style, 1.5);
}

}  // namespace drivecal::report::detail
