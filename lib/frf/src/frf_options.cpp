#include "drivecal/frf/frf_options.hpp"

#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::frf {
namespace {

[[noreturn]] void bad(const std::string& field, const std::string& what) {
  throw InputError(what, "FrfOptions." + field);
}

bool positive(double v) { return v > 0.0 && std::isfinite(v); }
bool non_negative(double v) { return v >= 0.0 && std::isfinite(v); }

}  // namespace

void FrfOptions::validate() const {
  hits.validate();
  if (!non_negative(force_window_margin_s)) bad("force_window_margin_s", "must be ≥ 0 s");
  if (!non_negative(force_window_taper_s)) bad("force_window_taper_s", "must be ≥ 0 s");
  if (!non_negative(pretrigger_s)) bad("pretrigger_s", "must be ≥ 0 s");
  if (pretrigger_s < force_window_margin_s + force_window_taper_s) {
    bad("pretrigger_s", "must hold force_window_margin_s + force_window_taper_s");
  }
  if (!non_negative(pre_hit_mean_s)) bad("pre_hit_mean_s", "must be ≥ 0 s");
  if (window_length_s && !positive(*window_length_s)) {
    bad("window_length_s", "must be positive when given");
  }
  if (window_length_s && *window_length_s <= pretrigger_s) {
    bad("window_length_s", "must be longer than pretrigger_s");
  }
  if (!positive(decay_time_constants)) bad("decay_time_constants", "must be positive");
  if (!positive(min_window_length_s)) bad("min_window_length_s", "must be positive");
  if (!positive(max_window_length_s) || max_window_length_s < min_window_length_s) {
    bad("max_window_length_s", "must be positive and ≥ min_window_length_s");
  }
  if (fft_length && *fft_length < 2) bad("fft_length", "must be ≥ 2 when given");
  if (!(exponential_final_value > 0.0 && exponential_final_value <= 1.0)) {
    bad("exponential_final_value", "must be within (0, 1]");
  }
  if (!positive(input_rolloff_dB)) bad("input_rolloff_dB", "must be positive");
  if (!(max_frequency_fraction > 0.0 && max_frequency_fraction <= 0.5)) {
    bad("max_frequency_fraction", "must be within (0, 0.5]");
  }
  if (max_frequency_hz && !positive(*max_frequency_hz)) {
    bad("max_frequency_hz", "must be positive when given");
  }
  if (!non_negative(min_noise_record_s)) bad("min_noise_record_s", "must be ≥ 0 s");
  if (!positive(moving_velocity_rad_per_s)) bad("moving_velocity_rad_per_s", "must be positive");
  if (!(min_speed_fraction >= 0.0 && min_speed_fraction < 1.0)) {
    bad("min_speed_fraction", "must be within [0, 1)");
  }
  if (!non_negative(motion_smoothing_s)) bad("motion_smoothing_s", "must be ≥ 0 s");
  if (!non_negative(noise_settle_s)) bad("noise_settle_s", "must be ≥ 0 s");
}

}  // namespace drivecal::frf
