#pragma once
// The limits of one axis for a generated test program (sweep, impulse traverse): the job's values
// where it gives them, else the control's machine parameters (docs/lsv2.md, "Machine
// parameters"), else an InputError asking for the option.

#include <cstddef>
#include <optional>
#include <string>

#include "drivecal/acquire/capture_job.hpp"

namespace drivecal::lsv2client {
class Client;
}

namespace drivecal::acquire::detail {

struct AxisLimits {
  std::size_t axis_index = 0;  // in the control's axis list (R_RI 22)
  double position_mm = 0.0;    // where the axis is now (the program's start)
  double travel_min_mm = 0.0;
  double travel_max_mm = 0.0;
  double rapid_mm_per_min = 0.0;
  double acceleration_mm_per_s2 = 0.0;
};

// `program` names the program in messages ("sweep program").
AxisLimits read_axis_limits(const CaptureJob& job, lsv2client::Client& control,
                            const char* program);

// A numeric machine parameter of the control; nullopt where the control has none. Throws
// InputError when the value is not a number.
std::optional<double> control_number(lsv2client::Client& control, const std::string& name);

}  // namespace drivecal::acquire::detail
