// ChatterDetectorOptions::validate names the violated field.

#include "drivecal/chatter/chatter_options.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "drivecal/chatter/chatter_detector.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::chatter {
namespace {

void expect_field(const std::function<void(ChatterDetectorOptions&)>& change,
                  const std::string& field) {
  ChatterDetectorOptions o;
  change(o);
  try {
    o.validate();
    FAIL() << "expected InputError for " << field;
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "chatter options: field '" + field + "'") << e.what();
  }
}

TEST(ChatterOptions, DefaultsAreValid) { EXPECT_NO_THROW(ChatterDetectorOptions{}.validate()); }

TEST(ChatterOptions, NamesTheViolatedField) {
  expect_field([](auto& o) { o.sample_rate_hz = 0.0; }, "sample_rate_hz");
  expect_field([](auto& o) { o.channels = kMaxChannels + 1; }, "channels");
  expect_field([](auto& o) { o.window_samples = 32; }, "window_samples");
  expect_field([](auto& o) { o.hop_samples = 0; }, "hop_samples");
  expect_field([](auto& o) { o.hop_samples = 1000; }, "hop_samples");  // 100 ms > 50 ms
  expect_field([](auto& o) { o.band_low_hz = -1.0; }, "band_low_hz");
  expect_field([](auto& o) { o.band_high_hz = 6000.0; }, "band_high_hz");  // above Nyquist
  expect_field([](auto& o) { o.band_high_hz = o.band_low_hz + 10.0; }, "band_high_hz");
  expect_field([](auto& o) { o.mode_bands = {{700.0, 800.0}, {900.0, 850.0}}; }, "mode_bands[1]");
  expect_field([](auto& o) { o.mode_bands = {{3000.0, 3100.0}}; }, "mode_bands[0]");
  expect_field([](auto& o) { o.tooth_exclusion_half_width_hz = -1.0; },
               "tooth_exclusion_half_width_hz");
  expect_field([](auto& o) { o.spindle_min_spacing_bins = 0.0; }, "spindle_min_spacing_bins");
  expect_field([](auto& o) { o.forced_band_ratio = 1.0; }, "forced_band_ratio");
  expect_field([](auto& o) { o.snr_on = 1.0; }, "snr_on");
  expect_field([](auto& o) { o.forced_ratio_on = 0.0; }, "forced_ratio_on");
  expect_field([](auto& o) { o.release_fraction = 1.5; }, "release_fraction");
  expect_field([](auto& o) { o.confirm_windows = 0; }, "confirm_windows");
  expect_field([](auto& o) { o.release_windows = 0; }, "release_windows");
  expect_field([](auto& o) { o.min_spindle_hz = 0.0; }, "min_spindle_hz");
  expect_field([](auto& o) { o.max_speed_variation = 0.0; }, "max_speed_variation");
  expect_field([](auto& o) { o.max_level_change = 1.0; }, "max_level_change");
  expect_field([](auto& o) { o.strong_indicator = 0.5; }, "strong_indicator");
}

TEST(ChatterOptions, TheDetectorRefusesInvalidOptions) {
  ChatterDetectorOptions o;
  o.channels = 0;
  EXPECT_THROW(ChatterDetector{o}, InputError);
}

TEST(ChatterOptions, DefaultExclusionsFollowTheBinWidth) {
  ChatterDetectorOptions o;
  o.window_samples = 4000;
  EXPECT_DOUBLE_EQ(o.bin_hz(), 2.5);
  EXPECT_DOUBLE_EQ(o.tooth_half_width_hz(), 5.0);
  EXPECT_DOUBLE_EQ(o.spindle_half_width_hz(), 2.5);
  o.spindle_exclusion_half_width_hz = -1.0;
  EXPECT_LT(o.spindle_half_width_hz(), 0.0);
  o.tooth_exclusion_half_width_hz = 4.0;
  EXPECT_DOUBLE_EQ(o.tooth_half_width_hz(), 4.0);
}

}  // namespace
}  // namespace drivecal::chatter
