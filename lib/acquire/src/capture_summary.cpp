#include <algorithm>
#include <cmath>
#include <iomanip>
#include <ostream>
#include <vector>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/acquire/progress.hpp"
#include "drivecal/acquire/sweep_plan.hpp"
#include "drivecal/capture/capture_reader.hpp"
#include "drivecal/capture/format.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/frf/frf_estimator.hpp"
#include "summary_analysis.hpp"

namespace drivecal::acquire {
namespace {}  // namespace

void analyse_recorded_run(const std::string& file, CaptureSummary& summary, const SweepPlan* plan) {
  const auto capture = capture::read_capture(file);
  const auto& run = capture.run(summary.run);
  summary.samples = run.samples;
  if (run.kind == capture::RunKind::kImpulse) {
    // The same hit finder and rules as the identification (drivecal refit), so that what the
    // summary calls accepted is what the FRF will average.
    const auto axis = capture.axes.find(run.axis);
    if (axis == capture.axes.end()) {
      throw InputError("the impulse run names axis '" + run.axis + "', which has no datasheet",
                       file + ": /runs/" + run.name, "write the capture with drivecal capture");
    }
    const frf::HitAnalysis analysis = frf::analyse_hits(frf::impulse_record(run, axis->second));
    summary.hits.clear();
    for (const frf::HitDecision& decision : analysis.hits) {
      HitSummary hit;
      hit.t_s = static_cast<double>(decision.trigger_sample) / run.sample_rate_hz;
      hit.peak_force_N = decision.peak_N;
      hit.pre_hit_velocity_rad_per_s = decision.pre_hit_velocity_rad_per_s;
      hit.accepted = decision.accepted;
      hit.double_hit = decision.reason == frf::HitRejection::kDoubleHit;
      hit.overload = decision.reason == frf::HitRejection::kOverload;
      if (!decision.accepted) {
        hit.verdict = std::string(frf::to_string(decision.reason));
        if (!decision.detail.empty()) hit.verdict += " (" + decision.detail + ")";
      } else if (decision.at_standstill) {
        hit.verdict = "axis at standstill";
      }
      summary.hits.push_back(std::move(hit));
    }
    return;
  }
  if (plan != nullptr) summarise_sweep(run, *plan, summary);
}

void CaptureSummary::print(std::ostream& out) const {
  const auto flags = out.flags();
  const auto precision = out.precision();
  out << "Run '" << run << "' in " << file << (complete ? "" : " (INCOMPLETE: " + stop_reason + ")")
      << "\n";
  out << "  control      " << control << (local_control ? " [local virtual-tnc]" : "") << "\n";
  out << "  recorded     " << samples << " samples at " << sample_rate_hz
      << " Hz = " << format_duration(duration_s) << ", lost blocks " << lost_blocks << "\n";
  out << std::fixed;
  if (!plateaus.empty()) {
    out << "  plateaus     " << plateaus.size() << " (velocity and current means per NC block)\n";
    out << "      dir  planned rad/s  measured rad/s   current A   std A   samples\n";
    for (const auto& p : plateaus) {
      out << "      " << (p.direction > 0 ? " + " : " - ") << std::setw(14) << std::setprecision(3)
          << p.nominal_velocity_rad_per_s << std::setw(16) << p.mean_velocity_rad_per_s
          << std::setw(12) << std::setprecision(4) << p.mean_current_A << std::setw(8)
          << p.std_current_A << std::setw(10) << p.samples << "\n";
    }
    out << "  ramps        " << ramps << " acceleration segments\n";
    out << "  pre-sliding  reversals up to " << std::setprecision(1) << presliding_amplitude_um
        << " um amplitude\n";
  }
  if (!hits.empty() || (sample_rate_hz > 0 && plateaus.empty())) {
    std::size_t good = 0;
    for (const auto& h : hits) good += h.accepted ? 1 : 0;
    out << "  hits         " << hits.size() << " found, " << good
        << " accepted by the FRF rules (docs/frf.md)\n";
    if (hits.empty() && traverse_feed_mm_per_min <= 0) {
      // nothing to say about the motion of a run without hits
    } else if (traverse_feed_mm_per_min > 0) {
      out << "  traverse     F" << std::setprecision(0) << traverse_feed_mm_per_min
          << " during the hits";
      if (hits_off_plateau > 0) {
        out << "; " << hits_off_plateau << " hits near a reversal or off the constant feed";
      }
      out << "\n";
    } else {
      out << "  traverse     none: hits at standstill (pre-sliding friction may carry part of "
             "each blow, docs/frf.md)\n";
    }
    for (std::size_t i = 0; i < hits.size(); ++i) {
      const auto& h = hits[i];
      out << "      " << std::setw(2) << i + 1 << "  t " << std::setw(7) << std::setprecision(3)
          << h.t_s << " s  peak " << std::setw(7) << std::setprecision(0) << h.peak_force_N << " N";
      if (h.pre_hit_velocity_rad_per_s) {
        out << "  Ω " << std::setw(7) << std::setprecision(2) << *h.pre_hit_velocity_rad_per_s
            << " rad/s";
      }
      out << (h.accepted ? "  accepted" : "  rejected") << (h.verdict.empty() ? "" : ": ")
          << h.verdict << "\n";
    }
  }
  out.flags(flags);
  out.precision(precision);
}

}  // namespace drivecal::acquire

namespace drivecal::acquire {

void summarise_sweep(const capture::Run& run, const SweepPlan& plan, CaptureSummary& summary) {
  if (!run.has_dataset("block_number")) return;  // the control gave no block numbers
  const auto& block = run.dataset("block_number").values;
  const auto& velocity = run.dataset(capture::kVelocity).values;
  const auto& current = run.dataset(capture::kCurrent).values;
  const auto& position = run.dataset(capture::kPosition).values;
  // A plateau sample is one in the plateau's blocks whose speed is within this band of the
  // planned one (the ramps into and out of the plateau share its block).
  constexpr double kPlateauBand = 0.03;
  constexpr double kPlateauBandFloor_rad_per_s = 0.01;
  // Speed smoothed over 20 ms: at low speed the encoder resolves only a few counts per sample.
  const std::size_t half =
      std::max<std::size_t>(1, static_cast<std::size_t>(0.01 * run.sample_rate_hz));
  std::vector<double> prefix(velocity.size() + 1, 0.0);
  for (std::size_t k = 0; k < velocity.size(); ++k) prefix[k + 1] = prefix[k] + velocity[k];
  auto smoothed = [&](std::size_t k) {
    const std::size_t lo = k > half ? k - half : 0;
    const std::size_t hi = std::min(velocity.size(), k + half + 1);
    return (prefix[hi] - prefix[lo]) / static_cast<double>(hi - lo);
  };
  for (const auto& segment : plan.program.segments) {
    const auto first = static_cast<double>(segment.first_block_number);
    const auto last = static_cast<double>(segment.last_block_number);
    if (segment.kind == SweepSegmentKind::kPlateau) {
      PlateauSummary p;
      p.direction = segment.direction;
      p.nominal_velocity_rad_per_s = segment.direction * segment.motor_speed_rad_per_s;
      const double band =
          std::max(kPlateauBandFloor_rad_per_s, kPlateauBand * segment.motor_speed_rad_per_s);
      double sum_v = 0, sum_i = 0, sum_i2 = 0;
      for (std::size_t k = 0; k < block.size(); ++k) {
        if (block[k] < first || block[k] > last) continue;
        if (std::abs(smoothed(k) - p.nominal_velocity_rad_per_s) > band) continue;
        sum_v += velocity[k];
        sum_i += current[k];
        sum_i2 += current[k] * current[k];
        ++p.samples;
      }
      if (p.samples > 0) {
        const double n = static_cast<double>(p.samples);
        p.mean_velocity_rad_per_s = sum_v / n;
        p.mean_current_A = sum_i / n;
        p.std_current_A =
            std::sqrt(std::max(0.0, sum_i2 / n - p.mean_current_A * p.mean_current_A));
      }
      summary.plateaus.push_back(p);
    } else if (segment.kind == SweepSegmentKind::kRamp) {
      const bool seen = std::any_of(block.begin(), block.end(),
                                    [&](double b) { return b >= first && b <= last; });
      summary.ramps += seen ? 1 : 0;
    } else if (segment.kind == SweepSegmentKind::kPresliding) {
      double lo = 1e300, hi = -1e300;
      for (std::size_t k = 0; k < block.size(); ++k) {
        if (block[k] < first || block[k] > last) continue;
        lo = std::min(lo, position[k]);
        hi = std::max(hi, position[k]);
      }
      if (hi >= lo) {
        summary.presliding_amplitude_um =
            std::max(summary.presliding_amplitude_um, 0.5 * (hi - lo) * 1000.0);
      }
    }
  }
}

}  // namespace drivecal::acquire
