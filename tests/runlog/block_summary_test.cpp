// BlockSummarizer: per-block peak/mean of engaged samples only, override range, events, the
// /blocks row and back, and the CSV like AFC's log.
#include "drivecal/runlog/block_summary.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/run_log_writer.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "test_support.hpp"

namespace drivecal::runlog {
namespace {

// Block 10: 10 air samples; block 20: 20 engaged samples, load 100 + k (k = 0..19), virtual
// 110, override 1.0 → 0.81 in steps; block 30: torque-controlled, 5 samples.
std::vector<BlockSummary> summarize(BlockSummarizer& s) {
  std::vector<BlockSummary> out;
  double t = 0.0;
  auto add = [&](const BlockSample& sample) {
    if (auto done = s.observe(sample)) out.push_back(*done);
    t += 0.1;
  };
  for (int k = 0; k < 10; ++k) {
    add({t, 10, 3, LoadQuantity::resultant_force, 5.0, 0.0, 200.0, 1.2, false});
  }
  for (int k = 0; k < 20; ++k) {
    add({t, 20, 3, LoadQuantity::resultant_force, 100.0 + k, 110.0, 200.0, 1.0 - 0.01 * k, true});
    if (k == 4 || k == 9) s.count_event();
  }
  for (int k = 0; k < 5; ++k) {
    add({t, 30, 5, LoadQuantity::spindle_torque, 2.0, std::nan(""), 2.5, 0.9, true});
  }
  if (auto done = s.finish()) out.push_back(*done);
  return out;
}

TEST(BlockSummarizer, SummarizesEngagedLoadsOverrideRangeAndEventsPerBlock) {
  BlockSummarizer s;
  const std::vector<BlockSummary> b = summarize(s);
  ASSERT_EQ(b.size(), 3U);
  EXPECT_EQ(b[0].block, 10);
  EXPECT_EQ(b[0].samples, 10U);
  EXPECT_EQ(b[0].engaged_samples, 0U);
  EXPECT_TRUE(std::isnan(b[0].peak_load));  // air: no load statistics
  EXPECT_DOUBLE_EQ(b[0].override_min, 1.2);
  EXPECT_EQ(b[1].block, 20);
  EXPECT_EQ(b[1].tool, 3);
  EXPECT_EQ(b[1].samples, 20U);
  EXPECT_DOUBLE_EQ(b[1].peak_load, 119.0);
  EXPECT_DOUBLE_EQ(b[1].mean_load, 109.5);
  EXPECT_DOUBLE_EQ(b[1].peak_virtual_load, 110.0);
  EXPECT_DOUBLE_EQ(b[1].mean_virtual_load, 110.0);
  EXPECT_DOUBLE_EQ(b[1].reference, 200.0);
  EXPECT_DOUBLE_EQ(b[1].override_min, 0.81);
  EXPECT_DOUBLE_EQ(b[1].override_max, 1.0);
  EXPECT_EQ(b[1].events, 2U);
  EXPECT_NEAR(b[1].t_start_s, 1.0, 1e-9);
  EXPECT_NEAR(b[1].t_end_s, 2.9, 1e-9);
  EXPECT_EQ(b[2].quantity, LoadQuantity::spindle_torque);
  EXPECT_TRUE(std::isnan(b[2].mean_virtual_load));
  EXPECT_DOUBLE_EQ(b[2].mean_load, 2.0);
  EXPECT_FALSE(s.finish().has_value());
}

TEST(BlockSummarizer, RoundTripsThroughTheBlocksTableAndWritesTheCsv) {
  BlockSummarizer s;
  const std::vector<BlockSummary> b = summarize(s);
  testing::TempDir dir;
  const auto path = dir.file("run.h5");
  {
    RunLogWriter writer(path, testing::known_header(), testing::known_tables(),
                        testing::fast_options());
    const TableId blocks = writer.table("blocks");
    ASSERT_EQ(writer.spec(blocks).columns.size(), kBlockRowValues);
    std::array<double, kBlockRowValues> row{};
    for (const BlockSummary& summary : b) {
      block_row(summary, row);
      ASSERT_TRUE(writer.push(blocks, row));
    }
    writer.close();
  }
  const std::vector<BlockSummary> back = block_summaries(read_run_log(path));
  ASSERT_EQ(back.size(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i) {
    EXPECT_EQ(back[i].block, b[i].block);
    EXPECT_EQ(back[i].tool, b[i].tool);
    EXPECT_EQ(back[i].quantity, b[i].quantity);
    EXPECT_EQ(back[i].events, b[i].events);
    EXPECT_EQ(back[i].samples, b[i].samples);
    EXPECT_EQ(back[i].override_min, b[i].override_min);
    if (std::isfinite(b[i].mean_load)) {
      EXPECT_EQ(back[i].mean_load, b[i].mean_load);
    }
  }
  const auto csv = dir.file("blocks.csv");
  write_block_summary_csv(csv, back);
  std::ifstream in(csv);
  std::string header, line10, line20;
  std::getline(in, header);
  std::getline(in, line10);
  std::getline(in, line20);
  EXPECT_EQ(header,
            "block,tool,t_start_s,t_end_s,quantity,unit,peak_load,mean_load,virtual_peak_load,"
            "virtual_mean_load,reference,override_min_pct,override_max_pct,events");
  EXPECT_EQ(line10, "10,3,0.0000,0.9000,resultant_force,N,,,,,200,120.0,120.0,0");
  EXPECT_EQ(line20, "20,3,1.0000,2.9000,resultant_force,N,119,109.5,110,110,200,81.0,100.0,2");
  EXPECT_THROW(write_block_summary_csv(dir.file("no/dir/b.csv"), back), IoError);
}

}  // namespace
}  // namespace drivecal::runlog
