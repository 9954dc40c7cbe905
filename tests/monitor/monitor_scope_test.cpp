// The monitor's scope set-up (docs/monitor.md, "Scope"): the signals it selects on virtual-tnc,
// unit factors to SI (the spindle angle from degrees), and the profile checks that name the field.

#include "drivecal/monitor/monitor_scope.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivecal/core/error.hpp"
#include "monitor_fixture.hpp"

namespace drivecal::monitor {
namespace {

using testing::three_axis_profile;
using testing::virtual_tnc_channels;

std::vector<lsv2client::ScopeSignalInfo> infos_for(const MonitorScope& scope) {
  // Units as virtual-tnc reports them in S_OP, per selected signal.
  std::vector<lsv2client::ScopeSignalInfo> infos;
  for (const auto& s : scope.signals()) {
    lsv2client::ScopeSignalInfo i;
    i.signal = s;
    switch (s.channel) {
      case 0:
        i.unit = s.signal == 4 ? "deg" : "mm";
        break;
      case 3:
        i.unit = "rev/min";
        break;
      case 5:
        i.unit = "A";
        break;
      case 7:
        i.unit = "";
        break;
      case 8:
        i.unit = "N";
        break;
      case 9:
        i.unit = "Nm";
        break;
    }
    infos.push_back(i);
  }
  return infos;
}

TEST(MonitorScope, SelectsSixteenSignalsOnVirtualTnc) {
  const MonitorScope scope(default_monitor_scope_layout(), virtual_tnc_channels());
  EXPECT_EQ(scope.signals().size(), 16u);
  for (std::size_t i = 0; i < kMonitorSignalCount; ++i) {
    EXPECT_TRUE(scope.has(static_cast<MonitorSignal>(i)))
        << signal_name(static_cast<MonitorSignal>(i));
  }
  // The spindle angle is label 4 of channel 0, the block number D1000 of the PLC channel.
  EXPECT_EQ(scope.signals()[static_cast<std::size_t>(MonitorSignal::kSpindleAngle)],
            lsv2::ScopeSignal::axis(0, 4));
  EXPECT_EQ(scope.signals()[static_cast<std::size_t>(MonitorSignal::kBlockNumber)],
            lsv2::ScopeSignal::plc(7, lsv2::scope_plc_type::kD, 1000));
}

TEST(MonitorScope, LeavesOutOptionalSignalsTheControlLacks) {
  const MonitorScope scope(default_monitor_scope_layout(), virtual_tnc_channels(true));
  EXPECT_EQ(scope.signals().size(), 12u);
  EXPECT_FALSE(scope.has(MonitorSignal::kSpindleAngle));
  EXPECT_FALSE(scope.has(MonitorSignal::kDynamometerX));
  EXPECT_FALSE(scope.has(MonitorSignal::kCuttingTorque));
  EXPECT_TRUE(scope.has(MonitorSignal::kBlockNumber));
}

TEST(MonitorScope, RefusesAControlWithoutARequiredSignalNamingIt) {
  auto channels = virtual_tnc_channels();
  channels[5].labels = {"X", "Y", "Z"};  // I ist without the spindle
  try {
    MonitorScope scope(default_monitor_scope_layout(), channels);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("spindle_current"), std::string::npos) << e.what();
  }
}

TEST(MonitorScope, ConvertsTheStreamsUnitsToSi) {
  MonitorScope scope(default_monitor_scope_layout(), virtual_tnc_channels());
  scope.set_stream_units(infos_for(scope));
  lsv2client::ScopeBlock block;
  block.signal_count = scope.signals().size();
  block.samples_per_signal = 32;
  block.values.assign(block.signal_count * 32, 0.0);
  const auto put = [&](MonitorSignal s, double v) {
    const auto c = static_cast<std::size_t>(s);  // default layout: stream order = signal order
    for (std::size_t k = 0; k < 32; ++k) block.values[c * 32 + k] = v;
  };
  put(MonitorSignal::kPositionX, 12.5);     // mm
  put(MonitorSignal::kVelocityY, 600.0);    // rev/min
  put(MonitorSignal::kSpindleAngle, 90.0);  // deg
  put(MonitorSignal::kBlockNumber, 60.0);
  put(MonitorSignal::kCurrentZ, -1.25);      // A
  put(MonitorSignal::kDynamometerY, 321.0);  // N
  put(MonitorSignal::kCuttingTorque, 4.5);   // Nm
  RawSample s;
  scope.fill(block, 7, s);
  EXPECT_DOUBLE_EQ(s.position_m[0], 12.5e-3);
  EXPECT_NEAR(s.velocity_rad_per_s[1], 600.0 * 2.0 * std::numbers::pi / 60.0, 1e-12);
  EXPECT_TRUE(s.has_spindle_angle);
  EXPECT_NEAR(s.spindle_angle_rad, 0.5 * std::numbers::pi, 1e-15);
  EXPECT_EQ(s.block_number, 60);
  EXPECT_DOUBLE_EQ(s.current_A[2], -1.25);
  EXPECT_TRUE(s.has_dynamometer);
  EXPECT_DOUBLE_EQ(s.dynamometer_N[1], 321.0);
  EXPECT_TRUE(s.has_cutting_torque);
  EXPECT_DOUBLE_EQ(s.cutting_torque_Nm, 4.5);
}

TEST(MonitorScope, RefusesAUnitItCannotConvert) {
  MonitorScope scope(default_monitor_scope_layout(), virtual_tnc_channels());
  auto infos = infos_for(scope);
  infos[static_cast<std::size_t>(MonitorSignal::kSpindleAngle)].unit = "mm";
  try {
    scope.set_stream_units(infos);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.where()).find("spindle_angle"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(monitor_unit_factor("deg", "rad"), std::numbers::pi / 180.0, 1e-18);
  EXPECT_DOUBLE_EQ(monitor_unit_factor("Nm", "N*m"), 1.0);
  EXPECT_DOUBLE_EQ(monitor_unit_factor("mm", "m"), 1e-3);
}

TEST(ProfileScopeCheck, NamesTheSampleRateAndTheMissingAxis) {
  auto profile = three_axis_profile();
  EXPECT_NO_THROW(check_profile_fits_scope(profile, 100, "p.json"));
  try {
    check_profile_fits_scope(profile, 300, "p.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.where()), "p.json: field 'sample_rate_hz'");
  }
  profile.axes.erase("Y");
  try {
    check_profile_fits_scope(profile, 100, "p.json");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.where()), "p.json: field 'axes.Y'");
    EXPECT_NE(e.hint().find("X, Z"), std::string::npos) << e.hint();
  }
}

}  // namespace
}  // namespace drivecal::monitor
