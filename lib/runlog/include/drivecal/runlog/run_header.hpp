#pragma once
// What a run log says about its run (root attributes, docs/run-log-format.md): which drivecal
// wrote it, when, and from which profile and process file (their SHA-256, so that a run can be
// matched to the exact files; the monitor computes them).

#include <string>
#include <utility>
#include <vector>

namespace drivecal::runlog {

struct RunHeader {
  std::string tool_version;    // e.g. "drivecal-monitor 0.5.0"; empty: "drivecal <kVersion>"
  std::string start_time_utc;  // ISO 8601 UTC ("2026-12-13T10:30:00Z"); empty: the open time
  std::string machine;         // free text (control address, machine name); optional
  std::string profile_path;    // machine profile (JSON) the monitor loaded; optional
  std::string profile_sha256;  // 64 lowercase hex digits, or empty
  std::string process_path;    // virtual process file (HDF5); optional
  std::string process_sha256;  // 64 lowercase hex digits, or empty
  // Further root attributes (strings), e.g. {"limits_path", "LIMITS.json"}. Names as column
  // names; they must not collide with the attributes above.
  std::vector<std::pair<std::string, std::string>> attributes;

  // Throws InputError naming the field: a sha256 that is not 64 hex digits, a bad or reserved
  // attribute name, a duplicate attribute.
  void validate() const;
};

// The current time as ISO 8601 UTC with seconds ("2026-12-13T10:30:00Z").
std::string utc_now_iso8601();

}  // namespace drivecal::runlog
