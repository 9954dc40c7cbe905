#pragma once
// What the workbench's output files record about where they came from: SHA-256 digests of input
// files and texts (OpenSSL EVP), and the UTC time they were made. Shared by the profile's
// provenance (lib/refit) and the process file's header (lib/machining).

#include <filesystem>
#include <string>
#include <string_view>

namespace drivecal::provenance {

// Lower-case hex SHA-256 of `bytes`. Throws IoError naming `what` if OpenSSL fails.
std::string sha256_hex(std::string_view bytes, const std::string& what);

// Lower-case hex SHA-256 of the file's bytes, read in 1 MiB pieces. Throws IoError naming the
// file if it cannot be read.
std::string sha256_file(const std::filesystem::path& path);

// The current time in UTC as ISO 8601 to the second, e.g. "2026-12-13T09:15:02Z".
std::string utc_now_iso8601();

}  // namespace drivecal::provenance
