// The shipped part programs (datasets/parts): each parses with lib/nc's ISO subset, names a
// stock, a tool of the shipped table and a material of the shipped table in its header, is
// described in the README, and simulates without error.

#include <gtest/gtest.h>

#include "drivecal/nc/program.hpp"
#include "machining_fixture.hpp"

namespace drivecal::machining {
namespace {

using testing::part;
using testing::part_files;

// Coarse raster for the tests that only need the program's timing: 0.5 mm.
constexpr double kCoarseResolution_m = 0.5e-3;

TEST(PartPrograms, TheShippedSetHasTheProgramsTheIssueAsksFor) {
  const auto files = part_files();
  for (const char* name : {"fig3_slot_1000rpm.nc", "fig3_slot_2000rpm.nc", "immersion_steps.nc",
                           "corners_depth_steps.nc", "pocket.nc"}) {
    EXPECT_NE(std::find(files.begin(), files.end(), name), files.end()) << name;
  }
}

TEST(PartPrograms, EveryProgramParsesAndEndsWithM30) {
  for (const auto& file : part_files()) {
    SCOPED_TRACE(file);
    const auto p = part(file);  // parse_program throws on any error
    ASSERT_FALSE(p.program.blocks.empty());
    bool end = false;
    for (const auto& b : p.program.blocks) end = end || b.end_of_program;
    EXPECT_TRUE(end);
  }
}

TEST(PartPrograms, EveryHeaderNamesAShippedToolAndMaterialThatTheProgramCalls) {
  for (const auto& file : part_files()) {
    SCOPED_TRACE(file);
    const auto p = part(file);
    EXPECT_NO_THROW(testing::shipped_tools().find(p.tool_id, file));
    EXPECT_NO_THROW(testing::shipped_materials().find(p.material, file));
    EXPECT_EQ(program_tool(p.program), p.tool_id);
  }
}

TEST(PartPrograms, TheReadmeDescribesEveryProgram) {
  const std::string readme = testing::read_file(testing::parts_dir() / "README.md");
  for (const auto& file : part_files()) {
    EXPECT_NE(readme.find(file), std::string::npos) << file;
    EXPECT_NE(readme.find(part(file).stock_mm), std::string::npos) << file << " stock";
  }
}

// At the default raster (the pocket takes a few seconds here: the benchmark's run).
TEST(PartPrograms, EveryProgramSimulatesAndCutsItsStock) {
  for (const auto& file : part_files()) {
    SCOPED_TRACE(file);
    const auto& r = testing::simulated(file, kDefaultResolution_m);
    EXPECT_GT(r.summary.removed_volume_m3, 0.0);
    EXPECT_GT(r.summary.cutting_time_s, 0.0);
    EXPECT_GT(r.summary.max_mean_resultant_N, 0.0);
    EXPECT_EQ(r.summary.blocks, part(file).program.blocks.size());
  }
}

TEST(PartPrograms, ThePocketRunsFiveToTenMinutes) {
  const auto& r = testing::simulated("pocket.nc", kCoarseResolution_m);
  EXPECT_GE(r.summary.machining_time_s, 300.0);
  EXPECT_LE(r.summary.machining_time_s, 600.0);
}

}  // namespace
}  // namespace drivecal::machining
