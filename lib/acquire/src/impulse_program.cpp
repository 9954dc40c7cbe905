// Traverse program of an impulse test (docs/capture-format.md, "Impulse runs").
//
// Every stroke ends in an exact stop (the next one reverses), so its nominal time is that of a
// trapezoidal speed profile at the interpolator's acceleration a: t = L/v + v/a when L ≥ v²/a,
// of which L/v − v/a at constant speed. Block numbers are written as N words equal to the
// 0-based line number, as in the sweep program (docs/nc-programs.md), so the block number the
// control reports and the parser's agree.

#include "drivecal/acquire/impulse_program.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "drivecal/core/error.hpp"

namespace drivecal::acquire {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kPositionResolution_mm = 1.0e-4;  // 4 decimals in the program
constexpr double kFeedResolution_mm_per_min = 1.0e-4;
constexpr double kMinFeed_mm_per_min = 1.0;  // slower is no traverse (and needs no program)
constexpr int kMaxPasses = 10000;

std::string format_fixed(double value, const char* format) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

[[noreturn]] void fail_field(const std::string& field, const std::string& what,
                             const std::string& hint = {}) {
  throw InputError(what, "TraverseProgramOptions." + field, hint);
}

// Nominal time of an exact-stop move of `length` at speed v and acceleration a, and the part of it
// at constant speed.
struct MoveTime {
  double total_s = 0.0;
  double constant_s = 0.0;
};

MoveTime move_time(double length, double v, double a) {
  if (length >= v * v / a) return {length / v + v / a, length / v - v / a};
  return {2.0 * std::sqrt(length / a), 0.0};
}

}  // namespace

void TraverseProgramOptions::validate() const {
  auto finite_positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (axis != 'X' && axis != 'Y' && axis != 'Z') {
    fail_field("axis", "axis is '" + std::string(1, axis) + "', expected 'X', 'Y' or 'Z'");
  }
  if (!std::isfinite(travel_min_mm) || std::abs(travel_min_mm) > 1.0e5) {
    fail_field("travel_min_mm", "travel_min_mm is not a finite position within ±1e5 mm");
  }
  if (!std::isfinite(travel_max_mm) || std::abs(travel_max_mm) > 1.0e5 ||
      travel_max_mm <= travel_min_mm) {
    fail_field("travel_max_mm", "travel_max_mm must be finite and above travel_min_mm");
  }
  if (!std::isfinite(travel_margin_mm) || travel_margin_mm < 0.0 ||
      travel_max_mm - travel_min_mm - 2.0 * travel_margin_mm <= 0.0) {
    fail_field("travel_margin_mm",
               "travel_margin_mm must be ≥ 0 and leave travel between the margins");
  }
  if (!std::isfinite(start_mm) || std::abs(start_mm) > 1.0e5) {
    fail_field("start_mm", "start_mm is not a finite position within ±1e5 mm");
  }
  if (!finite_positive(lead_mm) || lead_mm > 1000.0) {
    fail_field("lead_mm", "lead_mm must be positive (at most 1000 mm)");
  }
  if (!finite_positive(rapid_mm_per_min) || rapid_mm_per_min > 1.0e6) {
    fail_field("rapid_mm_per_min", "rapid_mm_per_min must be positive (at most 1e6)");
  }
  if (!std::isfinite(feed_mm_per_min) || feed_mm_per_min < kMinFeed_mm_per_min ||
      feed_mm_per_min > rapid_mm_per_min) {
    fail_field("feed_mm_per_min",
               "feed_mm_per_min must be at least 1 mm/min and at most the rapid feed " +
                   format_fixed(rapid_mm_per_min, "%.0f") + " mm/min");
  }
  if (!finite_positive(acceleration_mm_per_s2) || acceleration_mm_per_s2 > 1.0e6) {
    fail_field("acceleration_mm_per_s2", "acceleration_mm_per_s2 must be positive");
  }
  if (passes < 1 || passes > kMaxPasses) fail_field("passes", "passes must be 1 to 10000");
}

TraverseProgram make_traverse_program(const TraverseProgramOptions& options) {
  options.validate();
  const TraverseProgramOptions& o = options;
  TraverseProgram out;
  out.program_name = std::string("IMPULSE") + o.axis;
  out.file_name = out.program_name + ".I";
  out.low_mm = std::ceil((o.travel_min_mm + o.travel_margin_mm) / kPositionResolution_mm) *
               kPositionResolution_mm;
  out.high_mm = std::floor((o.travel_max_mm - o.travel_margin_mm) / kPositionResolution_mm) *
                kPositionResolution_mm;
  out.feed_mm_per_min =
      std::round(o.feed_mm_per_min / kFeedResolution_mm_per_min) * kFeedResolution_mm_per_min;
  out.motor_speed_rad_per_s = kTwoPi * out.feed_mm_per_min / 60.0 / o.lead_mm;
  const double v = out.feed_mm_per_min / 60.0;  // mm/s
  const double a = o.acceleration_mm_per_s2;
  out.full_pass_constant_s = move_time(out.high_mm - out.low_mm, v, a).constant_s;

  long block = 1;
  double t_s = 0.0;
  auto line = [&](const std::string& content, bool block_end = true) {
    out.text += "N" + std::to_string(block) + " " + content + (block_end ? " *\n" : "\n");
    ++block;
  };
  const std::string axis(1, o.axis);
  out.text = "%" + out.program_name + " G71 *\n";  // line 1, block 0
  line("; drivecal impulse test of axis " + axis + ": " + std::to_string(o.passes) +
           " passes between " + format_fixed(out.low_mm, "%+.4f") + " and " +
           format_fixed(out.high_mm, "%+.4f") + " mm at F" +
           format_fixed(out.feed_mm_per_min, "%.1f") + " (" +
           format_fixed(out.motor_speed_rad_per_s, "%.3f") + " rad/s)",
       false);
  line("G17 G90");

  // Into [low, high] at rapid if the axis stands outside (e.g. at a travel end).
  double position = std::round(o.start_mm / kPositionResolution_mm) * kPositionResolution_mm;
  if (position < out.low_mm || position > out.high_mm) {
    const double target = position < out.low_mm ? out.low_mm : out.high_mm;
    line("G00 " + axis + format_fixed(target, "%+.4f"));
    t_s += move_time(std::abs(target - position), o.rapid_mm_per_min / 60.0, a).total_s;
    position = target;
  }
  // The first pass goes to the farther reversal point (the positive one on a tie).
  int direction = out.high_mm - position >= position - out.low_mm ? 1 : -1;
  for (int p = 0; p < o.passes; ++p) {
    TraversePass pass;
    pass.direction = direction;
    pass.from_mm = position;
    pass.to_mm = direction > 0 ? out.high_mm : out.low_mm;
    pass.block_number = block;
    pass.start_s = t_s;
    const MoveTime time = move_time(std::abs(pass.to_mm - pass.from_mm), v, a);
    pass.duration_s = time.total_s;
    pass.constant_s = time.constant_s;
    line("G01 " + axis + format_fixed(pass.to_mm, "%+.4f") + " F" +
         format_fixed(out.feed_mm_per_min, "%.4f"));
    t_s += time.total_s;
    position = pass.to_mm;
    direction = -direction;
    out.passes.push_back(pass);
  }
  line("M30");
  out.duration_s = t_s;
  out.text += "N" + std::to_string(block) + " %" + out.program_name + " G71 *\n";
  return out;
}

}  // namespace drivecal::acquire
