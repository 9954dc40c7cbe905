// `drivecal virtual`: the command pipeline in-process (summary, process file, report, errors
// with nothing left under the output name) and the executable end to end.

#include "drivecal/machining/virtual_command.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/process/process_reader.hpp"
#include "machining_fixture.hpp"

namespace drivecal::machining {
namespace {

using ::testing::HasSubstr;

VirtualCommand fig3_2000(const std::filesystem::path& dir) {
  VirtualCommand c;
  c.program_file = (testing::parts_dir() / "fig3_slot_2000rpm.nc").string();
  c.material = "Al7075-T6";
  c.stock_mm = "0,0,-30,120,60,0";
  c.output_file = (dir / "fig3.h5").string();
  c.options.resolution_m = 0.5e-3;
  return c;
}

TEST(ParseStock, ReadsSixNumbersInMillimetresInAnyCornerOrder) {
  const auto s = parse_stock_mm("120,0,0,0,60,-30");
  EXPECT_EQ(s.min_m, Eigen::Vector3d(0.0, 0.0, -30e-3));
  EXPECT_EQ(s.max_m, Eigen::Vector3d(120e-3, 60e-3, 0.0));
}

TEST(ParseStock, RejectsMalformedListsNamingTheOption) {
  for (const char* bad :
       {"0,0,0,1,1", "0,0,0,1,1,1,1", "0,0,x,1,1,1", "0,0,0,0,1,1", "", "1,2,3,4,5,"}) {
    SCOPED_TRACE(bad);
    try {
      parse_stock_mm(bad);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "--stock");
    }
  }
}

TEST(DataFiles, FindsTheShippedMaterialAndToolTables) {
  EXPECT_TRUE(std::filesystem::is_regular_file(find_data_file("materials/materials.json")));
  EXPECT_TRUE(std::filesystem::is_regular_file(find_data_file("tools/tools.json")));
  EXPECT_THROW(find_data_file("materials/no-such-file.json"), IoError);
}

TEST(VirtualCommand, WritesTheProcessFileAndPrintsTheSummary) {
  testing::TempDir dir;
  const auto c = fig3_2000(dir.path());
  std::ostringstream out, err;
  ASSERT_EQ(run_virtual_command(c, out, err), 0) << err.str();
  EXPECT_THAT(out.str(), HasSubstr("machining time"));
  EXPECT_THAT(out.str(), HasSubstr("removed volume"));
  EXPECT_THAT(out.str(), HasSubstr("T1 "));
  const auto d = process::read_process(c.output_file);
  EXPECT_EQ(d.header.tool.id, 1);  // from the program's T word
  EXPECT_EQ(d.header.program_name, "fig3_slot_2000rpm.nc");
  EXPECT_FALSE(std::filesystem::exists(c.output_file + ".tmp"));
}

TEST(VirtualCommand, ErrorsLeaveNothingUnderTheOutputName) {
  testing::TempDir dir;
  // A program that cuts with the spindle stopped: the error comes after part of the run.
  const auto program = dir.path() / "stopped.nc";
  {
    std::ofstream f(program);
    f << "N10 T1 M6\nN20 G0 X-25 Y30 Z10\nN30 G0 Z-4\nN40 G1 X145 F800\nN50 M30\n";
  }
  auto c = fig3_2000(dir.path());
  c.program_file = program.string();
  std::ostringstream out, err;
  EXPECT_EQ(run_virtual_command(c, out, err), 1);
  EXPECT_THAT(err.str(), HasSubstr("stopped.nc:4"));
  EXPECT_THAT(err.str(), HasSubstr("spindle stopped"));
  EXPECT_FALSE(std::filesystem::exists(c.output_file));
  EXPECT_FALSE(std::filesystem::exists(c.output_file + ".tmp"));

  auto unknown = fig3_2000(dir.path());
  unknown.material = "Unobtainium";
  err.str("");
  EXPECT_EQ(run_virtual_command(unknown, out, err), 1);
  EXPECT_THAT(err.str(), HasSubstr("Al7075-T6"));  // the known names are listed
  EXPECT_FALSE(std::filesystem::exists(unknown.output_file));

  auto mismatch = fig3_2000(dir.path());
  mismatch.tool_id = 3;
  err.str("");
  EXPECT_EQ(run_virtual_command(mismatch, out, err), 1);
  EXPECT_THAT(err.str(), HasSubstr("fig3_slot_2000rpm.nc:9:5"));
  EXPECT_FALSE(std::filesystem::exists(mismatch.output_file));
}

TEST(VirtualCommand, WritesTheReport) {
  testing::TempDir dir;
  auto c = fig3_2000(dir.path());
  c.report_directory = (dir.path() / "report").string();
  std::ostringstream out, err;
  ASSERT_EQ(run_virtual_command(c, out, err), 0) << err.str();
  for (const char* f :
       {"index.md", "workpiece.png", "forces.png", "engagement.png", "forces_path.png"}) {
    const auto p = dir.path() / "report" / f;
    ASSERT_TRUE(std::filesystem::exists(p)) << f;
    EXPECT_GT(std::filesystem::file_size(p), 1000u) << f;
  }
  const std::string index = testing::read_file(dir.path() / "report" / "index.md");
  EXPECT_THAT(index, HasSubstr("forces.png"));
  EXPECT_THAT(index, HasSubstr("removed volume"));
}

#ifdef DRIVECAL_EXECUTABLE
TEST(VirtualCli, RunsAPartWithReportEndToEnd) {
  testing::TempDir dir;
  const auto out = dir.path() / "out.h5";
  const auto report = dir.path() / "rep";
  const auto log = dir.path() / "log.txt";
  const std::string command =
      std::string("'") + DRIVECAL_EXECUTABLE + "' virtual '" +
      (testing::parts_dir() / "immersion_steps.nc").string() +
      "' --tool 4 --material Al7075-T6 --stock 0,0,-20,100,50,0 --resolution 0.5 -o '" +
      out.string() + "' --report '" + report.string() + "' > '" + log.string() + "' 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << testing::read_file(log);
  const std::string text = testing::read_file(log);
  EXPECT_THAT(text, HasSubstr("cutting time"));
  EXPECT_THAT(text, HasSubstr("process file written"));
  EXPECT_TRUE(std::filesystem::exists(report / "index.md"));
  EXPECT_TRUE(std::filesystem::exists(report / "forces.png"));
  EXPECT_TRUE(std::filesystem::exists(report / "workpiece.png"));
  EXPECT_EQ(process::read_process(out).header.tool.id, 4);

  // A bad stock: status 1, a message naming the option, no file.
  const auto bad = dir.path() / "bad.h5";
  const std::string bad_command = std::string("'") + DRIVECAL_EXECUTABLE + "' virtual '" +
                                  (testing::parts_dir() / "immersion_steps.nc").string() +
                                  "' --material Al7075-T6 --stock 0,0,-20,100,50 -o '" +
                                  bad.string() + "' > '" + log.string() + "' 2>&1";
  const int status = std::system(bad_command.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_THAT(testing::read_file(log), HasSubstr("--stock"));
  EXPECT_FALSE(std::filesystem::exists(bad));
}
#endif

}  // namespace
}  // namespace drivecal::machining
