#pragma once
// SHA-256 of a file, for the profile's provenance (which capture a profile was fitted from).

#include <filesystem>
#include <string>

namespace drivecal::refit {

// Lower-case hex SHA-256 of the file's bytes (OpenSSL EVP). Throws IoError naming the file if it
// cannot be read.
std::string sha256_file(const std::filesystem::path& path);

}  // namespace drivecal::refit
