#include "drivecal/acquire/impulse_plan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "axis_limits.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/lsv2client/client.hpp"

namespace drivecal::acquire {
namespace {

constexpr int kMaxPasses = 10000;
// The simulated operator swings about 0.3 s after being asked, and the velocity settles after
// a hit: a planning allowance per hit on top of the job's hit interval.
constexpr double kHitOverhead_s = 0.5;

}  // namespace

ImpulsePlan plan_impulse(const CaptureJob& job, const capture::AxisParameters& datasheet,
                         lsv2client::Client& control) {
  const detail::AxisLimits limits =
      detail::read_axis_limits(job, control, "impulse traverse program");
  TraverseProgramOptions options;
  options.axis = job.axis[0];
  options.start_mm = limits.position_mm;
  options.travel_min_mm = limits.travel_min_mm;
  options.travel_max_mm = limits.travel_max_mm;
  options.rapid_mm_per_min = limits.rapid_mm_per_min;
  options.acceleration_mm_per_s2 = limits.acceleration_mm_per_s2;
  options.lead_mm = datasheet.screw_lead_mm;
  options.feed_mm_per_min = job.traverse_feed_mm_per_min;
  options.passes = 1;
  TraverseProgram probe = make_traverse_program(options);  // validates, gives the pass time

  // Hits in one full pass: the first after the plateau has settled, each needing the delay and
  // the window before the reversal.
  const double pass_s = probe.full_pass_constant_s;
  const double per_hit_s = kImpulsePlateauSettle_s + kInitialHitDelay_s + job.impulse_window_s;
  if (pass_s < per_hit_s) {
    char what[256];
    std::snprintf(what, sizeof what,
                  "a pass from %.1f to %.1f mm at F%.0f lasts %.2f s at constant feed, a hit "
                  "needs %.2f s (settling, the operator's delay and the %.2f s window)",
                  probe.low_mm, probe.high_mm, probe.feed_mm_per_min, pass_s, per_hit_s,
                  job.impulse_window_s);
    throw InputError(what, "impulse traverse program",
                     "lower --traverse-feed, widen the travel (--travel-min/--travel-max) or hit "
                     "at standstill with --traverse-feed 0");
  }
  const double spacing_s = job.hit_interval_s + kHitOverhead_s;
  ImpulsePlan plan;
  plan.hits_per_pass = 1 + static_cast<int>(std::floor((pass_s - per_hit_s) / spacing_s));
  const int needed = (job.hits + plan.hits_per_pass - 1) / plan.hits_per_pass;
  options.passes = std::min(kMaxPasses, 2 * needed + 2);
  plan.program = make_traverse_program(options);
  plan.program_text = plan.program.text;
  plan.remote_path = "TNC:\\nc_prog\\" + plan.program.file_name;
  plan.start_mm = limits.position_mm;
  plan.nominal_duration_s = plan.program.duration_s;
  return plan;
}

}  // namespace drivecal::acquire
