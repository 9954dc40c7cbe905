#include "drivecal/core/number_text.hpp"

#include <cmath>
#include <cstdlib>

namespace drivecal {

std::optional<double> parse_finite_number(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace drivecal
