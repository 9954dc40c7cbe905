// The spindle angle on the scope (docs/lsv2.md, "Scope"): label 4 `S` of channel 0 `s ist`
// carries the measured spindle angle in degrees, which the runtime monitor uses to cut spindle
// revolutions and tooth periods (issue 5 §4).

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "drivecal/lsv2/scope.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/tncserver/scope_channels.hpp"
#include "drivecal/tncserver/simulation_runner.hpp"
#include "drivecal/tncserver/virtual_control.hpp"

namespace drivecal::tncserver {
namespace {

constexpr const char* kSpindleProgram =
    "%S G71 *\n"
    "N10 G90 *\n"
    "N20 S1000 M3 *\n"
    "N30 G04 F2 *\n"
    "N40 M30 *\n"
    "N99999 %S G71 *\n";

TEST(SpindleAngleSignal, IsLabelFourOfTheMeasuredPositionChannelInDegrees) {
  const auto channels = scope_channels();
  ASSERT_GE(channels.size(), 1u);
  const ScopeChannelSpec& position = channels[0];
  EXPECT_EQ(position.name, "s ist");
  ASSERT_EQ(position.labels.size(), 5u);
  EXPECT_EQ(position.labels[3], "-");
  EXPECT_EQ(position.labels[4], "S");
  const auto resolved = resolve_scope_signal(lsv2::ScopeSignal::axis(0, 4));
  ASSERT_TRUE(std::holds_alternative<ScopeSignalSpec>(resolved));
  const auto& spec = std::get<ScopeSignalSpec>(resolved);
  EXPECT_EQ(spec.ring, RingSignal::kSpindleAngle);
  EXPECT_EQ(spec.unit, "deg");
  EXPECT_DOUBLE_EQ(spec.factor, 1e-4);
  // The placeholder is not selectable and the axes keep their signal numbers.
  EXPECT_FALSE(
      std::holds_alternative<ScopeSignalSpec>(resolve_scope_signal(lsv2::ScopeSignal::axis(0, 3))));
  EXPECT_EQ(std::get<ScopeSignalSpec>(resolve_scope_signal(lsv2::ScopeSignal::axis(0, 2))).ring,
            RingSignal::kPositionZ);
  // R_OC lists the label.
  const auto descriptions = scope_channel_descriptions();
  ASSERT_EQ(descriptions[0].labels.size(), 5u);
  EXPECT_EQ(descriptions[0].labels[4], "S");
}

TEST(SpindleAngleSignal, AdvancesWithTheSpindleSpeedAndWrapsAtOneTurn) {
  OemPlc plc{itnc_system_parameters()};
  SimulationRunner runner{sim::default_machine(), plc};
  ASSERT_GT(runner.select_program("TNC:\\S.I", kSpindleProgram), 0u);
  runner.cycle_start();
  runner.advance(1.5);  // ramp to 1000 rev/min (8000 rev/min/s) and run at speed
  const SampleRing& ring = runner.ring();
  const std::size_t n = 1000;  // the last 0.1 s: 1.67 turns at 1000 rev/min
  std::vector<std::int32_t> angle(n), speed(n);
  ASSERT_TRUE(ring.gather(ring.end() - n, 1, RingSignal::kSpindleAngle, angle));
  ASSERT_TRUE(ring.gather(ring.end() - n, 1, RingSignal::kSpindleSpeed, speed));
  const double f = ring_factor(RingSignal::kSpindleAngle);
  double unwrapped_deg = 0.0;
  int wraps = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = angle[i] * f;
    EXPECT_GE(a, 0.0);
    EXPECT_LT(a, 360.0);
    if (i > 0) {
      double d = a - angle[i - 1] * f;
      if (d < -180.0) {
        d += 360.0;
        ++wraps;
      }
      unwrapped_deg += d;
    }
  }
  // 1000 rev/min = 6000 °/s: 99.9 ms between the first and the last sample.
  const double mean_speed_rpm = speed[n / 2] * ring_factor(RingSignal::kSpindleSpeed);
  EXPECT_NEAR(mean_speed_rpm, 1000.0, 5.0);
  EXPECT_NEAR(unwrapped_deg, 6000.0 * 0.0999, 6000.0 * 0.0999 * 0.01);
  EXPECT_GE(wraps, 1);
  EXPECT_LE(wraps, 2);
}

}  // namespace
}  // namespace drivecal::tncserver
