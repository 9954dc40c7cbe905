#pragma once
// Validation helpers for the detectors' options (InputError naming the field).

#include <string>

namespace drivecal::detect::detail {

// Throws drivecal::InputError "<where>.<field>: <what>" unless lo <= value <= hi (finite).
void require_range(double value, double lo, double hi, const char* where, const char* field,
                   const char* what);
// Same, with lo < value.
void require_above(double value, double lo, double hi, const char* where, const char* field,
                   const char* what);

}  // namespace drivecal::detect::detail
