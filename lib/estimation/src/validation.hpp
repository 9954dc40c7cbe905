#pragma once
// Construction-time checks shared by the estimators (never used in step()).

#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"
#include "drivecal/physics/lugre.hpp"

namespace drivecal::estimation::detail {

// "<source>: field '<field>'", the profile reader's form.
std::string field_where(const std::string& source, const std::string& field);

inline void require(bool ok, const std::string& where, const std::string& what,
                    const std::string& hint = {}) {
  if (!ok) throw InputError(what, where, hint);
}

// A value in (0, max], finite.
void require_positive(double value, double max, const std::string& where, const char* what);

// LuGre parameters validated with the field path `field` (e.g. "axes.X.friction"), the error's
// where in the field_where form.
void validate_friction(const physics::LuGreParameters& p, const std::string& source,
                       const std::string& field);

}  // namespace drivecal::estimation::detail
