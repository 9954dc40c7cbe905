#pragma once
// Numbers typed by people (command-line values, answers, console commands): the whole text must be
// one finite number in C notation (strtod), nothing before or after it.

#include <optional>
#include <string>

namespace drivecal {

// The number `text` holds, or nullopt when it is empty, has anything besides the number, or is
// not finite (nan, inf, out of range).
std::optional<double> parse_finite_number(const std::string& text);

}  // namespace drivecal
