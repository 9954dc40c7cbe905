#include "run_series.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace drivecal::runreport::detail {

std::vector<double> path_length(const std::vector<double>& x, const std::vector<double>& y,
                                const std::vector<double>& z) {
  const std::size_t n = std::min({x.size(), y.size(), z.size()});
  std::vector<double> s(n, 0.0);
  double total = 0.0;
  std::size_t last = n;  // last finite position
  for (std::size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]);
    if (finite) {
      if (last < n) {
        total +=
            std::sqrt((x[i] - x[last]) * (x[i] - x[last]) + (y[i] - y[last]) * (y[i] - y[last]) +
                      (z[i] - z[last]) * (z[i] - z[last]));
      }
      last = i;
    }
    s[i] = total;
  }
  return s;
}

double interpolate(const std::vector<double>& t, const std::vector<double>& v, double query) {
  const std::size_t n = std::min(t.size(), v.size());
  if (n == 0) return std::numeric_limits<double>::quiet_NaN();
  if (query <= t[0]) return v[0];
  if (query >= t[n - 1]) return v[n - 1];
  const auto it = std::upper_bound(t.begin(), t.begin() + static_cast<std::ptrdiff_t>(n), query);
  const std::size_t hi = static_cast<std::size_t>(it - t.begin());
  const std::size_t lo = hi - 1;
  const double span = t[hi] - t[lo];
  if (!(span > 0.0)) return v[hi];
  const double w = (query - t[lo]) / span;
  return v[lo] + w * (v[hi] - v[lo]);
}

std::pair<std::vector<double>, std::vector<double>> envelope(const std::vector<double>& x,
                                                             const std::vector<double>& y,
                                                             std::size_t max_points) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n <= max_points || max_points < 2) {
    return {std::vector<double>(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n)),
            std::vector<double>(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n))};
  }
  const std::size_t buckets = max_points / 2;
  std::pair<std::vector<double>, std::vector<double>> out;
  out.first.reserve(2 * buckets);
  out.second.reserve(2 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets;
    const std::size_t end = (b + 1) * n / buckets;
    std::size_t lo = end;
    std::size_t hi = end;
    bool gap = false;
    for (std::size_t i = begin; i < end; ++i) {
      if (!std::isfinite(y[i])) {
        gap = true;
        continue;
      }
      if (lo == end || y[i] < y[lo]) lo = i;
      if (hi == end || y[i] > y[hi]) hi = i;
    }
    if (lo == end) {
      out.first.push_back(x[begin]);
      out.second.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const std::size_t first = std::min(lo, hi);
    const std::size_t second = std::max(lo, hi);
    out.first.push_back(x[first]);
    out.second.push_back(y[first]);
    if (second != first) {
      out.first.push_back(x[second]);
      out.second.push_back(y[second]);
    }
    if (gap) {  // keep the break in the line
      out.first.push_back(x[second]);
      out.second.push_back(std::numeric_limits<double>::quiet_NaN());
    }
  }
  return out;
}

std::vector<double> hypot(const std::vector<double>& a, const std::vector<double>& b) {
  const std::size_t n = std::min(a.size(), b.size());
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = std::hypot(a[i], b[i]);
  return out;
}

std::vector<double> scaled(const std::vector<double>& v, double factor) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] * factor;
  return out;
}

bool any_finite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

}  // namespace drivecal::runreport::detail
