#include "drivecal/identify/level_crossing.hpp"

#include <algorithm>
#include <cmath>

namespace drivecal::identify {

double repeated_sample_fraction(std::span<const double> x, std::span<const SampleRange> ranges) {
  std::size_t pairs = 0, repeated = 0;
  for (const SampleRange& r : ranges) {
    const std::size_t end = std::min(r.end, x.size());
    for (std::size_t k = r.begin + 1; k < end; ++k) {
      ++pairs;
      if (x[k] == x[k - 1]) ++repeated;
    }
  }
  return pairs > 0 ? static_cast<double>(repeated) / static_cast<double>(pairs) : 0.0;
}

std::vector<double> level_crossing_interpolation(std::span<const double> x) {
  const std::size_t n = x.size();
  std::vector<double> out(x.begin(), x.end());
  // Anchors: (fractional sample index k − 1/2, boundary = mean of the two levels) at every change.
  std::vector<double> at, boundary;
  for (std::size_t k = 1; k < n; ++k) {
    if (x[k] != x[k - 1]) {
      at.push_back(static_cast<double>(k) - 0.5);
      boundary.push_back(0.5 * (x[k - 1] + x[k]));
    }
  }
  const std::size_t anchors = at.size();
  if (anchors < 2) return out;
  // Slope of the piece between anchors j and j + 1 (per sample).
  const auto slope = [&](std::size_t j) {
    return (boundary[j + 1] - boundary[j]) / (at[j + 1] - at[j]);
  };
  for (std::size_t j = 0; j + 1 < anchors; ++j) {
    const auto first = static_cast<std::size_t>(at[j] + 0.5);  // samples between the anchors
    const auto last = static_cast<std::size_t>(at[j + 1] - 0.5);
    const double duration = at[j + 1] - at[j];
    if (boundary[j] != boundary[j + 1]) {
      // Crossing from one boundary to another: linear (the motion is monotone across the level).
      // A sample between two adjacent changes (a level held for one sample only: motion of a
      // count or more per sample) is kept; the anchors beside it know no more than it does.
      if (first == last && duration <= 1.0) continue;
      // Clamped to the level's cell: after a jump of several counts the anchor lies further out.
      const double level = x[first];
      const double half =
          std::min(std::abs(level - boundary[j]), std::abs(level - boundary[j + 1]));
      for (std::size_t k = first; k <= last; ++k) {
        const double s = (static_cast<double>(k) - at[j]) / duration;
        out[k] = std::clamp(boundary[j] + s * (boundary[j + 1] - boundary[j]), level - half,
                            level + half);
      }
      continue;
    }
    // Entered and left the level through the same boundary: a turning point inside the level.
    // Cubic Hermite from the boundary back to it with the slopes of the neighbouring pieces (a
    // smooth reversal), clamped to the level's cell, within which the angle stayed.
    const double v0 = j > 0 ? slope(j - 1) : 0.0;
    const double v1 = j + 2 < anchors ? slope(j + 1) : 0.0;
    const double level = x[first];
    const double lo = std::min(boundary[j], 2.0 * level - boundary[j]);
    const double hi = std::max(boundary[j], 2.0 * level - boundary[j]);
    for (std::size_t k = first; k <= last; ++k) {
      const double s = (static_cast<double>(k) - at[j]) / duration;
      const double h10 = s * (1.0 - s) * (1.0 - s), h11 = s * s * (s - 1.0);
      out[k] = std::clamp(boundary[j] + duration * (v0 * h10 + v1 * h11), lo, hi);
    }
  }
  return out;
}

}  // namespace drivecal::identify
