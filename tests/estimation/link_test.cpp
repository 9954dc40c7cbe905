// The runtime stays compact (issue 5 §1): neither the estimation library's smallest executable
// nor this test binary loads Ceres, NLopt or OpenCV (or glog, which comes with Ceres).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

std::string run(const std::string& command, int* status = nullptr) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out += buffer.data();
  const int rc = pclose(pipe);
  if (status != nullptr) *status = rc;
  return out;
}

void expect_compact(const std::string& executable) {
  int status = -1;
  const std::string libraries = run("ldd '" + executable + "'", &status);
  ASSERT_EQ(status, 0) << libraries;
  // Positive control: ldd listed the C and C++ runtime.
  EXPECT_NE(libraries.find("libc.so"), std::string::npos) << libraries;
  EXPECT_NE(libraries.find("libstdc++"), std::string::npos) << libraries;
  for (const char* forbidden : {"libceres", "libnlopt", "libopencv", "libglog"}) {
    EXPECT_EQ(libraries.find(forbidden), std::string::npos)
        << executable << " links " << forbidden << ":\n"
        << libraries;
  }
}

TEST(CompactRuntime, TheEstimationProbeLinksNeitherCeresNorNloptNorOpencv) {
  expect_compact(ESTIMATION_LINK_PROBE);
}

TEST(CompactRuntime, TheEstimationTestBinaryLinksNeitherCeresNorNloptNorOpencv) {
  // The path of this process's executable (ldd's own /proc/self would be ldd).
  std::array<char, 4096> path{};
  const ssize_t n = readlink("/proc/self/exe", path.data(), path.size() - 1);
  ASSERT_GT(n, 0);
  expect_compact(std::string(path.data(), static_cast<std::size_t>(n)));
}

TEST(CompactRuntime, TheProbeRunsTheContractExampleProfile) {
  int status = -1;
  const std::string out =
      run(std::string("'") + ESTIMATION_LINK_PROBE + "' '" + DRIVECAL_SOURCE_DIR +
              "/tests/profile/data/contract_example.json'",
          &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_EQ(out.rfind("X: ", 0), 0u) << out;
}

}  // namespace
