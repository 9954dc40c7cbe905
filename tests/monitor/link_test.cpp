// The runtime stays compact (issue 5 §1): drivecal-monitor and this test binary (which links
// lib/monitor) load neither Ceres, NLopt nor OpenCV (nor glog, which comes with Ceres).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <string>

namespace {

std::string run(const std::string& command, int* status) {
  std::string out;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return out;
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) out += buffer.data();
  *status = pclose(pipe);
  return out;
}

void expect_compact(const std::string& executable) {
  int status = -1;
  const std::string libraries = run("ldd '" + executable + "'", &status);
  ASSERT_EQ(status, 0) << libraries;
  // Positive controls: ldd lists the C and C++ runtime, and HDF5 (the run log) is there.
  EXPECT_NE(libraries.find("libc.so"), std::string::npos) << libraries;
  EXPECT_NE(libraries.find("libstdc++"), std::string::npos) << libraries;
  EXPECT_NE(libraries.find("libhdf5"), std::string::npos) << libraries;
  for (const char* forbidden : {"libceres", "libnlopt", "libopencv", "libglog"}) {
    EXPECT_EQ(libraries.find(forbidden), std::string::npos)
        << executable << " links " << forbidden << ":\n"
        << libraries;
  }
}

TEST(CompactRuntime, DrivecalMonitorLinksNeitherCeresNorNloptNorOpencv) {
  expect_compact(DRIVECAL_MONITOR_EXECUTABLE);
}

TEST(CompactRuntime, TheMonitorTestBinaryLinksNeitherCeresNorNloptNorOpencv) {
  std::array<char, 4096> path{};
  const ssize_t n = readlink("/proc/self/exe", path.data(), path.size() - 1);
  ASSERT_GT(n, 0);
  expect_compact(std::string(path.data(), static_cast<std::size_t>(n)));
}

TEST(CompactRuntime, DrivecalMonitorAnswersVersionAndHelp) {
  int status = -1;
  const std::string version =
      run(std::string("'") + DRIVECAL_MONITOR_EXECUTABLE + "' --version", &status);
  EXPECT_EQ(status, 0) << version;
  EXPECT_EQ(version.rfind("drivecal-monitor ", 0), 0u) << version;
  const std::string help =
      run(std::string("'") + DRIVECAL_MONITOR_EXECUTABLE + "' --help", &status);
  EXPECT_EQ(status, 0) << help;
  EXPECT_NE(help.find("--virtual-job"), std::string::npos) << help;
  // A missing profile is a one-line input error, exit status 1 (CLI11's check: 105 → the
  // monitor's own check for a file that exists but is not a profile is tested end to end).
  const std::string bad = run(std::string("'") + DRIVECAL_MONITOR_EXECUTABLE +
                                  "' --profile /nonexistent.json --process /nonexistent.h5",
                              &status);
  EXPECT_NE(status, 0) << bad;
}

TEST(CompactRuntime, DrivecalMonitorRefusesAProfileOfAnotherRateNamingTheField) {
  // The contract example is a one-axis profile at 10 kHz: refused for the missing Y axis.
  int status = -1;
  const std::string out =
      run(std::string("'") + DRIVECAL_MONITOR_EXECUTABLE + "' --profile '" + DRIVECAL_SOURCE_DIR +
              "/tests/profile/data/contract_example.json' --process '" + DRIVECAL_SOURCE_DIR +
              "/tests/profile/data/contract_example.json'",
          &status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("field 'axes.Y'"), std::string::npos) << out;
}

}  // namespace
