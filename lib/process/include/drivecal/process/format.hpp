#pragma once
// Identification of the virtual process file (docs/process-format.md): the root attributes
// `format` and `format_version`, and the fixed capacities shared by writer, reader and runtime.

#include <cstddef>
#include <string_view>

namespace drivecal::process {

inline constexpr std::string_view kFormatName = "drivecal-process";
inline constexpr int kFormatVersion = 1;

// Most flutes a tool in a process file may have (the same as cutting::kMaxFlutes; the process
// module does not depend on lib/cutting, so the value is repeated here and checked there).
inline constexpr std::size_t kMaxFlutes = 16;

// Default nominal time between two states (5 ms, i.e. 200 states per second of machining).
inline constexpr double kDefaultStatePeriod_s = 0.005;

}  // namespace drivecal::process
