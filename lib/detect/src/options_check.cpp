#include "options_check.hpp"

#include <cmath>
#include <sstream>

#include "drivecal/core/error.hpp"

namespace drivecal::detect::detail {
namespace {
[[noreturn]] void fail(double value, const char* where, const char* field, const char* what,
                       const std::string& rule) {
  std::ostringstream os;
  os << what << " is " << value << ", must be " << rule;
  throw InputError(os.str(), std::string(where) + "." + field,
                   "see docs/detection.md for the options and their defaults");
}
}  // namespace

void require_range(double value, double lo, double hi, const char* where, const char* field,
                   const char* what) {
  if (!std::isfinite(value) || value < lo || value > hi) {
    std::ostringstream rule;
    rule << "in [" << lo << ", " << hi << "]";
    fail(value, where, field, what, rule.str());
  }
}

void require_above(double value, double lo, double hi, const char* where, const char* field,
                   const char* what) {
  if (!std::isfinite(value) || value <= lo || value > hi) {
    std::ostringstream rule;
    rule << "in (" << lo << ", " << hi << "]";
    fail(value, where, field, what, rule.str());
  }
}

}  // namespace drivecal::detect::detail
