#include "live_impulse.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "drivecal/capture/format.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/frf/frf_estimator.hpp"

namespace drivecal::wizard {
namespace {

// Recorded time after a hit before it is judged: the FRF's analysis window (1.2 s for the
// traverse, docs/capture-format.md) with margin.
constexpr double kJudgeAfter_s = 1.4;

std::size_t column(const std::vector<std::string>& columns, std::string_view name) {
  return static_cast<std::size_t>(std::find(columns.begin(), columns.end(), name) -
                                  columns.begin());
}

}  // namespace

LiveImpulseView::LiveImpulseView(std::string axis, const capture::AxisParameters& datasheet,
                                 Terminal& terminal, const GateOptions& gates)
    : axis_(std::move(axis)), datasheet_(datasheet), terminal_(terminal), gates_(gates) {}

acquire::CaptureObserver LiveImpulseView::observer() {
  acquire::CaptureObserver o;
  o.on_rows = [this](const std::vector<std::string>& columns, const std::vector<double>& rows) {
    add_rows(columns, rows);
  };
  o.on_hit = [this](const acquire::LiveHit& hit) { hit_seen(hit); };
  return o;
}

std::string LiveImpulseView::line_start() const {
  return terminal_.colour() ? "\r\033[K" : "";  // over the progress bar's line
}

void LiveImpulseView::add_rows(const std::vector<std::string>& columns,
                               const std::vector<double>& rows) {
  const std::size_t width = columns.size();
  if (width == 0) return;
  const std::size_t t = column(columns, capture::kTime);
  const std::size_t i = column(columns, capture::kCurrent);
  const std::size_t v = column(columns, capture::kVelocity);
  const std::size_t f = column(columns, capture::kHammerForce);
  if (t >= width || i >= width || f >= width) return;
  for (std::size_t r = 0; r + width <= rows.size(); r += width) {
    time_s_.push_back(rows[r + t]);
    current_A_.push_back(rows[r + i]);
    if (v < width) velocity_.push_back(rows[r + v]);
    force_N_.push_back(rows[r + f]);
  }
  if (time_s_.size() >= 2 && sample_rate_hz_ == 0) {
    const double dt = time_s_[1] - time_s_[0];
    if (dt > 0) sample_rate_hz_ = 1.0 / dt;
  }
  if (!pending_hits_s_.empty() && !time_s_.empty() &&
      time_s_.back() >= pending_hits_s_.front() + kJudgeAfter_s) {
    analyse();
  }
}

void LiveImpulseView::hit_seen(const acquire::LiveHit& hit) {
  pending_hits_s_.push_back(hit.t_s);
  char text[160];
  std::snprintf(text, sizeof text, "  hit seen at %.2f s%s", hit.t_s,
                hit.counted ? "" : " (not counted: hit again)");
  terminal_.out() << line_start() << text << "\n" << std::flush;
}

void LiveImpulseView::analyse() {
  const Style style{terminal_.colour()};
  const double end_s = time_s_.back();
  while (!pending_hits_s_.empty() && pending_hits_s_.front() + kJudgeAfter_s <= end_s) {
    pending_hits_s_.erase(pending_hits_s_.begin());
  }
  if (sample_rate_hz_ <= 0) return;
  frf::ImpulseRecord record;
  record.source = "impulse test of " + axis_ + " (live)";
  record.sample_rate_hz = sample_rate_hz_;
  record.start_time_s = time_s_.front();
  record.hammer_force_N = force_N_;
  record.motor_torque_Nm.resize(current_A_.size());
  for (std::size_t k = 0; k < current_A_.size(); ++k) {
    record.motor_torque_Nm[k] = datasheet_.torque_constant_Nm_per_A * current_A_[k];
  }
  if (velocity_.size() == time_s_.size()) record.motor_velocity_rad_per_s = velocity_;
  record.screw_lead_mm = datasheet_.screw_lead_mm;
  record.efficiency = datasheet_.efficiency;
  try {
    const frf::HitAnalysis analysis = frf::analyse_hits(record);
    std::size_t accepted = 0;
    std::vector<const frf::HitDecision*> fresh;
    for (const frf::HitDecision& d : analysis.hits) {
      // A hit is judged once its window has been recorded.
      if (d.t_s + analysis.window_length_s > end_s) continue;
      if (d.accepted) ++accepted;
      const long key = std::lround(d.t_s * 100.0);  // 10 ms: the same hit in every analysis
      if (reported_ms_.count(key) || reported_ms_.count(key - 1) || reported_ms_.count(key + 1)) {
        continue;
      }
      reported_ms_.insert(key);
      fresh.push_back(&d);
    }
    if (fresh.empty()) return;
    if (accepted >= 2) {
      const frf::FrfResult result = frf::estimate_frf(record);
      coherence_ = check_coherence(result.frf.frequency_hz, result.frf.coherence,
                                   result.max_frequency_hz, gates_);
    }
    for (const frf::HitDecision* d : fresh) {
      char text[200];
      std::snprintf(text, sizeof text, "  hit %zu at %.2f s, peak %.0f N: ", d->index, d->t_s,
                    std::abs(d->peak_N));
      std::string line = text;
      if (d->accepted) {
        line += style.good("accepted");
        if (d->at_standstill) line += " (axis at standstill)";
      } else {
        std::string reason(frf::to_string(d->reason));
        if (!d->detail.empty()) reason += " (" + d->detail + ")";
        line += style.bad("rejected: " + reason) + " - " + hit_advice(reason);
      }
      terminal_.out() << line_start() << line << "\n";
    }
    char summary[200];
    if (coherence_) {
      std::snprintf(summary, sizeof summary,
                    "    %zu accepted so far; coherence %.2f over %.0f-%.0f Hz, lowest %.2f at "
                    "%.0f-%.0f Hz",
                    accepted, coherence_->mean, coherence_->band_low_hz, coherence_->band_high_hz,
                    coherence_->worst_mean, coherence_->worst_low_hz, coherence_->worst_high_hz);
    } else {
      std::snprintf(summary, sizeof summary,
                    "    %zu accepted so far; coherence from the second accepted hit on", accepted);
    }
    const bool low = coherence_ && coherence_->worst_mean < gates_.coherence_threshold;
    terminal_.out() << (low ? style.warn(summary) : std::string(summary)) << "\n" << std::flush;
  } catch (const Error& e) {
    terminal_.out() << line_start() << "  (live analysis: " << e.what() << ")\n" << std::flush;
  }
}

}  // namespace drivecal::wizard
