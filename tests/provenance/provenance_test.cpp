#include "drivecal/provenance/provenance.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::provenance {
namespace {

// FIPS 180-2 appendix B.1 and the digest of the empty message.
TEST(Provenance, Sha256OfTextMatchesThePublishedTestVectors) {
  EXPECT_EQ(sha256_hex("abc", "test"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("", "test"),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Provenance, Sha256OfAFileLargerThanOneReadEqualsThatOfItsBytes) {
  const auto path = std::filesystem::temp_directory_path() / "drivecal_provenance_test.bin";
  std::string bytes;
  for (int i = 0; i < (3 << 19); ++i) bytes += static_cast<char>((i * 131 + 7) & 0xff);
  std::ofstream(path, std::ios::binary) << bytes;
  EXPECT_EQ(sha256_file(path), sha256_hex(bytes, "bytes"));
  std::filesystem::remove(path);
}

TEST(Provenance, AMissingFileIsAnIoErrorNamingIt) {
  try {
    sha256_file("/nonexistent/drivecal/capture.h5");
    FAIL() << "no error";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/drivecal/capture.h5"), std::string::npos);
  }
}

TEST(Provenance, UtcTimeIsIso8601ToTheSecond) {
  EXPECT_TRUE(
      std::regex_match(utc_now_iso8601(), std::regex(R"(\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}Z)")));
}

}  // namespace
}  // namespace drivecal::provenance
