#include "afc_plant.hpp"

#include <algorithm>
#include <cmath>
#include <deque>

namespace drivecal::afc::test {
namespace {
constexpr double kMmPerM = 1000.0;
}

Plant::Plant(std::vector<Segment> segments, PlantOptions options)
    : segments_(std::move(segments)), options_(options) {
  double t = 0.0;
  for (const Segment& s : segments_) {
    starts_.push_back(t);
    t += s.duration_s;
  }
  duration_s_ = t;
  const auto n = static_cast<std::size_t>(std::ceil(duration_s_ / options_.table_dt_s)) + 1;
  for (std::size_t i = 0; i < n; ++i) table_.push_back(virtual_at(i * options_.table_dt_s));
}

std::size_t Plant::segment_at(double t) const {
  std::size_t i = 0;
  while (i + 1 < starts_.size() && t >= starts_[i + 1]) ++i;
  return i;
}

namespace {
double ramp(double from, double to, double t_in, double ramp_s) {
  if (ramp_s <= 0.0 || t_in >= ramp_s) return to;
  return from + (to - from) * std::max(t_in, 0.0) / ramp_s;
}
}  // namespace

double Plant::axial_mm(double t) const {
  const std::size_t i = segment_at(t);
  const double from = i == 0 ? 0.0 : segments_[i - 1].axial_end_mm;
  return ramp(from, segments_[i].axial_end_mm, t - starts_[i], segments_[i].ramp_s);
}

double Plant::immersion(double t) const {
  const std::size_t i = segment_at(t);
  const double from = i == 0 ? 0.0 : segments_[i - 1].immersion_end;
  return ramp(from, segments_[i].immersion_end, t - starts_[i], segments_[i].ramp_s);
}

VirtualLoad Plant::virtual_at(double t) const {
  VirtualLoad v;
  v.t_nominal_s = t;
  const double x = axial_mm(t) * immersion(t);  // a_p · φ, mm
  v.engaged = x > 1e-9;
  v.feed_per_tooth_m = options_.feed_per_tooth_mm / kMmPerM;
  // (P1) at o = 1 and its derivative in f_t (per m).
  v.load = x * (options_.Kc_N_per_mm2 * options_.feed_per_tooth_mm + options_.Ke_N_per_mm);
  v.gain_per_m = x * options_.Kc_N_per_mm2 * kMmPerM;
  return v;
}

double Plant::true_load(double t, double override) const {
  const double x = axial_mm(t) * immersion(t);
  if (x <= 1e-9) return 0.0;
  return x * (options_.true_cutting_factor * options_.Kc_N_per_mm2 * options_.feed_per_tooth_mm *
                  override +
              options_.true_edge_factor * options_.Ke_N_per_mm);
}

RunResult Plant::run(FeedController* controller, Driver driver,
                     const std::function<double(double)>& panel) const {
  RunResult r;
  std::mt19937 rng(options_.seed);
  std::normal_distribution<double> noise(0.0, options_.noise_fraction);
  const double dt = options_.dt_s;
  const double period = controller ? controller->options().period_s : 0.1;
  const auto steps_per_control = static_cast<long>(std::lround(period / dt));
  const auto delay_steps = static_cast<std::size_t>(std::lround(options_.delay_s / dt));
  const auto window_steps = static_cast<std::size_t>(std::lround(options_.revolution_s / dt));
  const auto est_steps = static_cast<std::size_t>(std::lround(options_.estimation_delay_s / dt));
  std::deque<double> command(delay_steps + 1, 1.0);  // panel · written, dead time
  std::vector<double> hist_nominal, hist_load, hist_override;
  double written = 1.0;
  double actual = 1.0;
  double nominal = 0.0;
  double t = 0.0;
  long k = 0;
  const double max_t = 20.0 * duration_s_ + 10.0;
  while (nominal < duration_s_ && t < max_t) {
    const double p = panel ? panel(t) : 1.0;
    if (k % steps_per_control == 0) {
      if (driver == Driver::kController && controller != nullptr) {
        ControlInput in;
        in.t_s = t;
        const auto i0 =
            std::min(static_cast<std::size_t>(nominal / options_.table_dt_s), table_.size() - 1);
        const double horizon = controller->options().horizon_s(1.5);
        const auto n = std::min(table_.size() - i0,
                                static_cast<std::size_t>(horizon / options_.table_dt_s) + 2);
        in.upcoming = std::span<const VirtualLoad>(table_.data() + i0, n);
        const std::size_t h = hist_load.size();
        if (h > window_steps + est_steps) {
          double peak = 0.0;
          for (std::size_t j = h - est_steps - window_steps; j < h - est_steps; ++j) {
            peak = std::max(peak, hist_load[j]);
          }
          const std::size_t mid = h - est_steps - window_steps / 2;
          in.has_measurement = true;
          in.measured_load = peak * (1.0 + noise(rng));
          in.measured_state = virtual_at(hist_nominal[mid]);
          in.measured_feed_ratio = hist_override[mid];
        }
        in.effective_override = command.back();  // PLC × panel now in effect (read back)
        const ControlOutput out = controller->step(in);
        written = out.override;
        r.mode.push_back(out.mode);
        if (out.reaction != Reaction::kNone) r.reactions.push_back(out.reaction);
      } else {
        written = 1.0;
      }
    }
    command.push_back(p * written);
    command.pop_front();
    const double commanded = command.front();
    // (P2) exact first-order step.
    actual += (commanded - actual) * (1.0 - std::exp(-dt / options_.lag_s));
    const double load = true_load(nominal, actual);
    hist_nominal.push_back(nominal);
    hist_load.push_back(load);
    hist_override.push_back(actual);
    r.t_s.push_back(t);
    r.nominal_s.push_back(nominal);
    r.true_load.push_back(load);
    r.written.push_back(written);
    r.actual_override.push_back(actual);
    nominal += actual * dt;
    t += dt;
    ++k;
  }
  r.machining_time_s = t;
  return r;
}

}  // namespace drivecal::afc::test
