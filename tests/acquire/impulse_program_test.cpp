// The traverse program of an impulse test (impulse_program.hpp): what it says, that lib/nc parses
// it, and that the interpolator runs it as planned (passes at the feed between the reversal points,
// nominal times).

#include "drivecal/acquire/impulse_program.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivecal/core/error.hpp"
#include "drivecal/nc/interpolator.hpp"
#include "drivecal/nc/program.hpp"

namespace drivecal::acquire {
namespace {

constexpr double kDt = 0.001;

TraverseProgramOptions options_for(double start_mm, int passes) {
  TraverseProgramOptions o;
  o.travel_min_mm = -300.0;
  o.travel_max_mm = 300.0;
  o.travel_margin_mm = 5.0;
  o.start_mm = start_mm;
  o.lead_mm = 10.0;
  o.feed_mm_per_min = 1000.0;
  o.rapid_mm_per_min = 30000.0;
  o.acceleration_mm_per_s2 = 2500.0;
  o.passes = passes;
  return o;
}

TEST(TraverseProgram, TraversesBetweenTheMarginsAtTheFeedAndEndsWithM30) {
  const TraverseProgram p = make_traverse_program(options_for(0.0, 4));
  EXPECT_EQ(p.program_name, "IMPULSEX");
  EXPECT_EQ(p.file_name, "IMPULSEX.I");
  EXPECT_THAT(p.text, ::testing::StartsWith("%IMPULSEX G71 *\n"));
  EXPECT_THAT(p.text, ::testing::HasSubstr("M30 *\n"));
  EXPECT_THAT(p.text, ::testing::EndsWith("%IMPULSEX G71 *\n"));
  EXPECT_DOUBLE_EQ(p.low_mm, -295.0);
  EXPECT_DOUBLE_EQ(p.high_mm, 295.0);
  EXPECT_NEAR(p.motor_speed_rad_per_s, 2.0 * std::numbers::pi * 1000.0 / 60.0 / 10.0, 1e-12);
  ASSERT_EQ(p.passes.size(), 4u);
  // From the middle the first pass goes to the positive end (a tie), then back and forth.
  EXPECT_EQ(p.passes[0].direction, 1);
  EXPECT_DOUBLE_EQ(p.passes[0].from_mm, 0.0);
  for (std::size_t k = 1; k < p.passes.size(); ++k) {
    EXPECT_EQ(p.passes[k].direction, -p.passes[k - 1].direction);
    EXPECT_DOUBLE_EQ(p.passes[k].from_mm, p.passes[k - 1].to_mm);
    EXPECT_NEAR(p.passes[k].start_s, p.passes[k - 1].start_s + p.passes[k - 1].duration_s, 1e-9);
  }
  // 590 mm at 16.67 mm/s: 35.4 s at constant feed, 2 × 6.7 ms of ramps.
  EXPECT_NEAR(p.full_pass_constant_s, 590.0 / (1000.0 / 60.0) - (1000.0 / 60.0) / 2500.0, 1e-9);
  EXPECT_NEAR(p.passes[1].constant_s, p.full_pass_constant_s, 1e-9);

  const nc::Program parsed = nc::parse_program(p.text, p.file_name);
  for (const nc::Block& b : parsed.blocks) EXPECT_EQ(b.block_number, b.line - 1);
  std::size_t moves = 0;
  for (const nc::Block& b : parsed.blocks) {
    if (b.motion != nc::Motion::kLinear) continue;
    EXPECT_EQ(b.block_number, p.passes[moves].block_number);
    EXPECT_DOUBLE_EQ(b.end_mm.x(), p.passes[moves].to_mm);
    EXPECT_DOUBLE_EQ(b.feed_mm_per_min, 1000.0);
    ++moves;
  }
  EXPECT_EQ(moves, 4u);
}

TEST(TraverseProgram, TheInterpolatorRunsItAsPlanned) {
  TraverseProgramOptions o = options_for(-120.0, 3);
  o.travel_min_mm = -150.0;
  o.travel_max_mm = 150.0;
  o.feed_mm_per_min = 3000.0;
  const TraverseProgram p = make_traverse_program(o);
  EXPECT_EQ(p.passes[0].direction, 1);  // the farther end is the positive one
  nc::InterpolatorLimits limits;
  limits.max_acceleration_mm_per_s2 = o.acceleration_mm_per_s2;
  limits.rapid_mm_per_min = o.rapid_mm_per_min;
  limits.max_feed_mm_per_min = o.rapid_mm_per_min;
  const Eigen::Vector3d start(o.start_mm, 0.0, 0.0);
  nc::Interpolator ip(nc::parse_program(p.text, p.file_name, start), limits, start);
  double t = 0.0, lowest = 1e9, highest = -1e9, fastest = 0.0;
  int reversals = 0;
  double last = o.start_mm;
  int last_direction = 0;
  while (!ip.finished() && t < 2.0 * p.duration_s + 5.0) {
    const nc::Setpoint& sp = ip.step(kDt, 1.0, 1.0);
    t += kDt;
    const double x = sp.position_mm[0];
    lowest = std::min(lowest, x);
    highest = std::max(highest, x);
    fastest = std::max(fastest, sp.path_velocity_mm_per_s);
    const int direction = x > last + 1e-9 ? 1 : (x < last - 1e-9 ? -1 : 0);
    if (direction != 0 && last_direction != 0 && direction != last_direction) ++reversals;
    if (direction != 0) last_direction = direction;
    last = x;
  }
  EXPECT_TRUE(ip.finished());
  EXPECT_NEAR(highest, 145.0, 0.02);  // the jerk filter settles within this
  EXPECT_NEAR(lowest, -145.0, 0.02);
  EXPECT_EQ(reversals, 2);
  EXPECT_NEAR(fastest, 50.0, 1e-6);
  EXPECT_NEAR(t, p.duration_s, 0.02 * p.duration_s);
}

TEST(TraverseProgram, MovesIntoTheTravelAtRapidFromOutsideTheMargins) {
  const TraverseProgram p = make_traverse_program(options_for(299.0, 2));
  EXPECT_THAT(p.text, ::testing::HasSubstr("G00 X+295.0000 *"));
  EXPECT_DOUBLE_EQ(p.passes[0].from_mm, 295.0);
  EXPECT_EQ(p.passes[0].direction, -1);
  EXPECT_GT(p.passes[0].start_s, 0.0);
  EXPECT_NEAR(p.passes[0].constant_s, p.full_pass_constant_s, 1e-9);
}

TEST(TraverseProgram, RejectsBadOptionsNamingTheField) {
  const auto field_of = [](const TraverseProgramOptions& o) {
    try {
      make_traverse_program(o);
    } catch (const InputError& e) {
      return e.where();
    }
    return std::string("valid");
  };
  TraverseProgramOptions o = options_for(0.0, 2);
  EXPECT_EQ(field_of(o), "valid");
  o.feed_mm_per_min = 0.0;
  EXPECT_EQ(field_of(o), "TraverseProgramOptions.feed_mm_per_min");
  o = options_for(0.0, 2);
  o.feed_mm_per_min = 40000.0;  // above rapid
  EXPECT_EQ(field_of(o), "TraverseProgramOptions.feed_mm_per_min");
  o = options_for(0.0, 0);
  EXPECT_EQ(field_of(o), "TraverseProgramOptions.passes");
  o = options_for(0.0, 2);
  o.travel_margin_mm = 300.0;
  EXPECT_EQ(field_of(o), "TraverseProgramOptions.travel_margin_mm");
  o = options_for(0.0, 2);
  o.axis = 'A';
  EXPECT_EQ(field_of(o), "TraverseProgramOptions.axis");
}

}  // namespace
}  // namespace drivecal::acquire
