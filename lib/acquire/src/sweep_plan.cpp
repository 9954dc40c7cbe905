#include "drivecal/acquire/sweep_plan.hpp"

#include <algorithm>
#include <cstdlib>
#include <numbers>

#include "axis_limits.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/lsv2client/client.hpp"

namespace drivecal::acquire {
SweepPlan plan_sweep(const CaptureJob& job, const capture::AxisParameters& datasheet,
                     lsv2client::Client& control) {
  SweepProgramOptions options;
  options.axis = job.axis[0];
  const detail::AxisLimits limits = detail::read_axis_limits(job, control, "sweep program");
  options.start_mm = limits.position_mm;
  options.travel_max_mm = limits.travel_max_mm;
  options.travel_min_mm = limits.travel_min_mm;
  options.rapid_mm_per_min = limits.rapid_mm_per_min;
  options.acceleration_mm_per_s2 = limits.acceleration_mm_per_s2;
  // The top plateau runs at the highest programmable feed, which may be below rapid traverse.
  double max_feed_mm_per_min = options.rapid_mm_per_min;
  if (job.max_feed_mm_per_min) {
    max_feed_mm_per_min = *job.max_feed_mm_per_min;
  } else if (auto v =
                 detail::control_number(control, "drivecal." + job.axis + ".max_feed_mm_per_min")) {
    max_feed_mm_per_min = *v;
  }
  options.lead_mm = datasheet.screw_lead_mm;
  options.max_motor_speed_rad_per_s = 2.0 * std::numbers::pi *
                                      std::min(max_feed_mm_per_min, options.rapid_mm_per_min) /
                                      (60.0 * options.lead_mm);
  options.speed_count = job.speeds;
  options.plateau_s = job.plateau_s;
  SweepPlan plan;
  plan.program = make_sweep_program(options);
  plan.program_text = plan.program.text;
  plan.remote_path = "TNC:\\nc_prog\\" + plan.program.file_name;
  plan.nominal_duration_s = plan.program.duration_s;
  for (const auto& s : plan.program.segments) {
    plan.plateau_count += s.kind == SweepSegmentKind::kPlateau ? 1 : 0;
  }
  return plan;
}

}  // namespace drivecal::acquire
