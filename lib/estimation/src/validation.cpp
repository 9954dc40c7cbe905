#include "validation.hpp"

#include <cstdio>

namespace drivecal::estimation::detail {

std::string field_where(const std::string& source, const std::string& field) {
  return source + ": field '" + field + "'";
}

void require_positive(double value, double max, const std::string& where, const char* what) {
  if (std::isfinite(value) && value > 0.0 && value <= max) return;
  char text[160];
  std::snprintf(text, sizeof text, "%s %.6g is outside (0, %.6g]", what, value, max);
  throw InputError(text, where);
}

void validate_friction(const physics::LuGreParameters& p, const std::string& source,
                       const std::string& field) {
  try {
    p.validate(field);
  } catch (const InputError& e) {
    throw InputError(e.what_part(), field_where(source, e.where()), e.hint());
  }
}

}  // namespace drivecal::estimation::detail
