#include "drivecal/report/report_index.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "report_test_support.hpp"

namespace drivecal::report {
namespace {

TEST(ReportIndex, ListsEachAxisImagesByRelativePathAndTheSkippedPlots) {
  test::ScratchDirectory dir("index");
  AxisReport x;
  x.files = {{dir.path() / "X_frf.png", "X: disturbance FRF"},
             {dir.path() / "X_stribeck.png", "X: static friction map [N·m]"}};
  x.skipped = {"inertia: not identified: only 3 samples"};
  AxisReport y;
  y.skipped = {"frf: no FRF result given"};
  write_report_index(dir.path(), {{"X", x}, {"Y", y}}, "drivecal refit report");
  std::ifstream in(dir.path() / "index.md");
  ASSERT_TRUE(in);
  std::stringstream text;
  text << in.rdbuf();
  const std::string md = text.str();
  EXPECT_EQ(md.rfind("# drivecal refit report\n", 0), 0u) << md;
  EXPECT_NE(md.find("## Axis X"), std::string::npos);
  EXPECT_NE(md.find("## Axis Y"), std::string::npos);
  EXPECT_NE(md.find("](X_frf.png)"), std::string::npos) << md;
  EXPECT_NE(md.find("![X: static friction map \\[N·m\\]](X_stribeck.png)"), std::string::npos)
      << md;
  EXPECT_NE(md.find("- inertia: not identified: only 3 samples"), std::string::npos);
  EXPECT_NE(md.find("No plot was written for this axis."), std::string::npos);
  EXPECT_LT(md.find("## Axis X"), md.find("## Axis Y"));
}

TEST(ReportIndex, LinksImagesOutsideTheDirectoryByTheirFullPath) {
  AxisReport x;
  x.files = {{"/elsewhere/X_frf.png", "FRF"}};
  const std::string md = report_index_markdown("/tmp/report", {{"X", x}}, "t");
  EXPECT_NE(md.find("](/elsewhere/X_frf.png)"), std::string::npos) << md;
}

TEST(ReportIndex, UnwritableDirectoryGivesIoErrorNamingTheFile) {
  test::ScratchDirectory dir("index_bad");
  const auto missing = dir.path() / "missing";
  try {
    write_report_index(missing, {}, "t");
    FAIL() << "no IoError";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find((missing / "index.md").string()), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace drivecal::report
