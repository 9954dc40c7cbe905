#include "drivecal/chatter/chatter_options.hpp"

#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::chatter {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& what,
                       const std::string& hint = {}) {
  throw InputError(what, "chatter options: field '" + field + "'", hint);
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

void ChatterDetectorOptions::validate() const {
  if (!finite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    fail("sample_rate_hz", "must be a positive finite rate");
  }
  if (channels < 1 || channels > kMaxChannels) {
    fail("channels", "must be 1 … " + std::to_string(kMaxChannels));
  }
  if (window_samples < 64 || window_samples > 65536) {
    fail("window_samples", "must be 64 … 65536");
  }
  if (hop_samples < 1 || hop_samples > window_samples) {
    fail("hop_samples", "must be 1 … window_samples");
  }
  if (hop_samples / sample_rate_hz > 0.050 + 1e-12) {
    fail("hop_samples", "must span at most 50 ms", "issue 5 §6: evaluate at least every 50 ms");
  }
  const double nyquist = 0.5 * sample_rate_hz;
  if (!finite(band_low_hz) || band_low_hz < 0.0) fail("band_low_hz", "must be ≥ 0");
  if (!finite(band_high_hz) || band_high_hz <= band_low_hz || band_high_hz > nyquist) {
    fail("band_high_hz", "must be above band_low_hz and at most the Nyquist frequency");
  }
  if (band_high_hz - band_low_hz < 8.0 * bin_hz()) {
    fail("band_high_hz", "the search band must span at least 8 bins",
         "lengthen window_samples or widen the band");
  }
  for (std::size_t i = 0; i < mode_bands.size(); ++i) {
    const FrequencyBand& b = mode_bands[i];
    const std::string f = "mode_bands[" + std::to_string(i) + "]";
    if (!finite(b.low_hz) || !finite(b.high_hz) || b.low_hz < 0.0 || b.high_hz <= b.low_hz) {
      fail(f, "needs 0 ≤ low_hz < high_hz");
    }
    if (b.high_hz < band_low_hz || b.low_hz > band_high_hz) {
      fail(f, "lies outside the search band [band_low_hz, band_high_hz]");
    }
  }
  if (!finite(tooth_exclusion_half_width_hz) || tooth_exclusion_half_width_hz < 0.0) {
    fail("tooth_exclusion_half_width_hz", "must be ≥ 0 (0: 2 bins)");
  }
  if (!finite(spindle_exclusion_half_width_hz)) {
    fail("spindle_exclusion_half_width_hz", "must be finite");
  }
  if (!finite(max_level_change) || max_level_change <= 1.0) {
    fail("max_level_change", "must be > 1");
  }
  if (!finite(strong_indicator) || strong_indicator < 1.0) {
    fail("strong_indicator", "must be ≥ 1");
  }
  if (!finite(spindle_min_spacing_bins) || spindle_min_spacing_bins <= 0.0) {
    fail("spindle_min_spacing_bins", "must be > 0");
  }
  if (!finite(forced_band_ratio) || forced_band_ratio <= 1.0) {
    fail("forced_band_ratio", "must be > 1");
  }
  if (!finite(snr_on) || snr_on <= 1.0) fail("snr_on", "must be > 1");
  if (!finite(forced_ratio_on) || forced_ratio_on <= 0.0) {
    fail("forced_ratio_on", "must be > 0");
  }
  if (!finite(release_fraction) || release_fraction <= 0.0 || release_fraction > 1.0) {
    fail("release_fraction", "must be in (0, 1]");
  }
  if (confirm_windows < 1) fail("confirm_windows", "must be ≥ 1");
  if (release_windows < 1) fail("release_windows", "must be ≥ 1");
  if (!finite(min_spindle_hz) || min_spindle_hz <= 0.0) fail("min_spindle_hz", "must be > 0");
  if (!finite(max_speed_variation) || max_speed_variation <= 0.0) {
    fail("max_speed_variation", "must be > 0");
  }
}

double ChatterDetectorOptions::tooth_half_width_hz() const noexcept {
  return tooth_exclusion_half_width_hz > 0.0 ? tooth_exclusion_half_width_hz : 2.0 * bin_hz();
}

double ChatterDetectorOptions::spindle_half_width_hz() const noexcept {
  if (spindle_exclusion_half_width_hz < 0.0) return -1.0;
  return spindle_exclusion_half_width_hz > 0.0 ? spindle_exclusion_half_width_hz : 1.0 * bin_hz();
}

}  // namespace drivecal::chatter
