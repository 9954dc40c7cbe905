#pragma once
// Internal: names of the run log format (docs/run-log-format.md).

#include <string_view>

namespace drivecal::runlog::detail {

inline constexpr std::string_view kFormat = "drivecal-run";
inline constexpr long kFormatVersion = 1;

// Root attributes.
inline constexpr const char* kAttrFormat = "format";
inline constexpr const char* kAttrFormatVersion = "format_version";
inline constexpr const char* kAttrToolVersion = "tool_version";
inline constexpr const char* kAttrStartTime = "start_time_utc";
inline constexpr const char* kAttrEndTime = "end_time_utc";
inline constexpr const char* kAttrMachine = "machine";
inline constexpr const char* kAttrProfilePath = "profile_path";
inline constexpr const char* kAttrProfileSha = "profile_sha256";
inline constexpr const char* kAttrProcessPath = "process_path";
inline constexpr const char* kAttrProcessSha = "process_sha256";
inline constexpr const char* kAttrComplete = "complete";
inline constexpr const char* kAttrStopReason = "stop_reason";
// Table attributes.
inline constexpr const char* kAttrRate = "rate_hz";
inline constexpr const char* kAttrRows = "rows";
inline constexpr const char* kAttrDropped = "dropped_rows";
inline constexpr const char* kAttrUnit = "unit";

inline constexpr std::string_view kUnfinishedReason =
    "not finished: the writer stopped before close() (killed, crashed, or still writing)";

inline bool is_reserved_root_attribute(std::string_view name) noexcept {
  for (const char* reserved : {kAttrFormat, kAttrFormatVersion, kAttrToolVersion, kAttrStartTime,
                               kAttrEndTime, kAttrMachine, kAttrProfilePath, kAttrProfileSha,
                               kAttrProcessPath, kAttrProcessSha, kAttrComplete, kAttrStopReason}) {
    if (name == reserved) return true;
  }
  return false;
}

}  // namespace drivecal::runlog::detail
