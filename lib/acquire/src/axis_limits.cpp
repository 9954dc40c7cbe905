#include "axis_limits.hpp"

#include <cstdlib>

#include "drivecal/core/error.hpp"
#include "drivecal/lsv2client/client.hpp"

namespace drivecal::acquire::detail {
namespace {

// An axis limit: the job's value, else the control's iTNC machine parameter "<number>.<axis
// index>" (docs/lsv2.md, "Machine parameters") scaled into the unit the program needs.
double limit(const std::optional<double>& given, lsv2client::Client& control,
             std::size_t axis_index, const char* parameter, double scale, const std::string& axis,
             const char* what, const char* option, const char* program) {
  if (given) return *given;
  const std::string name = std::string(parameter) + "." + std::to_string(axis_index);
  if (auto v = control_number(control, name)) return *v * scale;
  throw InputError(std::string("the control does not state the ") + what + " of axis " + axis +
                       " (machine parameter " + name + ")",
                   program, std::string("give ") + option);
}

}  // namespace

std::optional<double> control_number(lsv2client::Client& control, const std::string& name) {
  try {
    const std::string text = control.read_machine_parameter(name);
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == text.c_str()) {
      throw InputError("machine parameter value '" + text + "' is not a number",
                       "control parameter " + name);
    }
    return v;
  } catch (const lsv2client::Lsv2Error&) {
    return std::nullopt;
  }
}

AxisLimits read_axis_limits(const CaptureJob& job, lsv2client::Client& control,
                            const char* program) {
  AxisLimits limits;
  const auto positions = control.axes_positions();
  limits.axis_index = positions.size();
  for (std::size_t i = 0; i < positions.size(); ++i) {
    if (positions[i].axis == job.axis) {
      limits.axis_index = i;
      limits.position_mm = positions[i].position;
    }
  }
  if (limits.axis_index == positions.size()) {
    throw InputError("the control reports no axis " + job.axis, "run info (R_RI 22)",
                     "check --axis");
  }
  const std::size_t i = limits.axis_index;
  // iTNC 530 numbering: MP910/MP920 software limits (mm), MP1010 rapid traverse (mm/min),
  // MP1060 acceleration (m/s²).
  limits.travel_max_mm = limit(job.travel_max_mm, control, i, "910", 1.0, job.axis,
                               "positive software limit", "--travel-max", program);
  limits.travel_min_mm = limit(job.travel_min_mm, control, i, "920", 1.0, job.axis,
                               "negative software limit", "--travel-min", program);
  limits.rapid_mm_per_min = limit(job.rapid_mm_per_min, control, i, "1010", 1.0, job.axis,
                                  "rapid traverse", "--rapid", program);
  limits.acceleration_mm_per_s2 = limit(job.acceleration_mm_per_s2, control, i, "1060", 1000.0,
                                        job.axis, "acceleration", "--acceleration", program);
  return limits;
}

}  // namespace drivecal::acquire::detail
