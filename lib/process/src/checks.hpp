#pragma once
// Internal: value checks shared by validate(), the writer and the reader. Each throws
// InputError(what, where) with what naming the field or column and the offending value.

#include <cmath>
#include <cstdio>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::process::detail {

inline std::string number_text(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

inline void require_finite(double value, const std::string& field, const std::string& where) {
  if (!std::isfinite(value)) {
    throw InputError(field + " is " + number_text(value) + ", expected a finite value", where);
  }
}

inline void require_positive(double value, const std::string& field, const std::string& where) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    throw InputError(field + " is " + number_text(value) + ", expected a finite value > 0", where);
  }
}

inline void require_nonnegative(double value, const std::string& field, const std::string& where) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw InputError(field + " is " + number_text(value) + ", expected a finite value >= 0", where);
  }
}

inline void require_text(const std::string& value, const std::string& field,
                         const std::string& where) {
  if (value.empty()) throw InputError(field + " is empty", where);
}

}  // namespace drivecal::process::detail
