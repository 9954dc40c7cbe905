#include "drivecal/runlog/run_header.hpp"

#include <ctime>
#include <set>
#include <string_view>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/table_spec.hpp"
#include "format.hpp"

namespace drivecal::runlog {

namespace {

void require_sha256(const std::string& value, const char* field) {
  if (value.empty()) return;
  bool ok = value.size() == 64;
  for (const char c : value) ok = ok && ((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'));
  if (!ok) {
    throw InputError("'" + value + "' is not 64 lowercase hex digits",
                     std::string("RunHeader::") + field,
                     "give the SHA-256 of the file, or nothing");
  }
}

}  // namespace

void RunHeader::validate() const {
  require_sha256(profile_sha256, "profile_sha256");
  require_sha256(process_sha256, "process_sha256");
  std::set<std::string, std::less<>> names;
  for (const auto& [key, value] : attributes) {
    if (!is_valid_name(key)) {
      throw InputError("attribute name '" + key + "' is not 1 to 64 letters, digits or '_'",
                       "RunHeader::attributes");
    }
    if (detail::is_reserved_root_attribute(key)) {
      throw InputError("attribute name '" + key + "' is reserved", "RunHeader::attributes");
    }
    if (!names.insert(key).second) {
      throw InputError("duplicate attribute '" + key + "'", "RunHeader::attributes");
    }
  }
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return buffer;
}

}  // namespace drivecal::runlog
