#pragma once
// Reading and writing LIMITS.json (docs/afc-limits.md). Errors are InputError naming the file
// and the field path (e.g. "tools[2].min_override_percent"); IoError when a file cannot be read.

#include <string>

#include "drivecal/afc/limits.hpp"

namespace drivecal::afc {

inline constexpr const char* kLimitsFormat = "drivecal-limits";
inline constexpr int kLimitsFormatVersion = 1;

// Parses LIMITS.json text; `source` names it in errors. Unknown fields are rejected.
LimitsTable parse_limits(const std::string& text, const std::string& source);
LimitsTable read_limits_file(const std::string& file_name);
// The table as LIMITS.json text (every field written; parse_limits reads it back equal).
std::string limits_to_text(const LimitsTable& table);
void write_limits_file(const LimitsTable& table, const std::string& file_name);

}  // namespace drivecal::afc
