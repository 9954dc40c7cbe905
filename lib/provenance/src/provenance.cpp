#include "drivecal/provenance/provenance.hpp"

#include <openssl/evp.h>

#include <array>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <memory>
#include <vector>

#include "drivecal/core/error.hpp"

namespace drivecal::provenance {
namespace {

using Context = std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)>;

Context start_sha256(const std::string& what) {
  Context context(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  if (!context || EVP_DigestInit_ex(context.get(), EVP_sha256(), nullptr) != 1) {
    throw IoError("OpenSSL could not start a SHA-256 digest", what);
  }
  return context;
}

std::string finish_hex(EVP_MD_CTX* context, const std::string& what) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_DigestFinal_ex(context, digest.data(), &length) != 1) {
    throw IoError("OpenSSL SHA-256 final failed", what);
  }
  std::string hex;
  hex.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    char pair[3];
    std::snprintf(pair, sizeof pair, "%02x", digest[i]);
    hex += pair;
  }
  return hex;
}

}  // namespace

std::string sha256_hex(std::string_view bytes, const std::string& what) {
  const Context context = start_sha256(what);
  if (EVP_DigestUpdate(context.get(), bytes.data(), bytes.size()) != 1) {
    throw IoError("OpenSSL SHA-256 update failed", what);
  }
  return finish_hex(context.get(), what);
}

std::string sha256_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open the file to compute its SHA-256", path.string());
  const Context context = start_sha256(path.string());
  std::vector<char> buffer(std::size_t{1} << 20);
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const auto got = in.gcount();
    if (got > 0 &&
        EVP_DigestUpdate(context.get(), buffer.data(), static_cast<std::size_t>(got)) != 1) {
      throw IoError("OpenSSL SHA-256 update failed", path.string());
    }
  }
  if (in.bad()) throw IoError("read error while computing the SHA-256", path.string());
  return finish_hex(context.get(), path.string());
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&now, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

}  // namespace drivecal::provenance
