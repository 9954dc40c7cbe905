// Writes the seed corpus of fuzz_run_log_reader (fuzz/run_log_reader/corpus/) with the real
// writer:   run_log_fuzz_seeds OUT_DIR
// small run logs: a finished one with every standard table (events with texts, block summaries),
// one copied while it was being written (SWMR marks set, no final attributes), and one whose
// signals ring overflowed (dropped rows).
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/run_log_writer.hpp"
#include "drivecal/runlog/standard_tables.hpp"

namespace {

using namespace drivecal::runlog;

std::vector<TableSpec> tables(std::size_t signal_ring) {
  std::vector<TableSpec> t = {signals_table(1000.0), control_table(10.0), events_table(),
                              blocks_table()};
  t[0].ring_rows = signal_ring;
  return t;
}

RunHeader header() {
  RunHeader h;
  h.tool_version = "run_log_fuzz_seeds";
  h.start_time_utc = "2026-12-13T10:00:00Z";
  h.profile_sha256 = std::string(64, 'b');
  return h;
}

void push_rows(RunLogWriter& w, std::size_t signals) {
  const TableId s = w.table("signals");
  std::vector<double> row(w.spec(s).columns.size(), 0.0);
  for (std::size_t i = 0; i < signals; ++i) {
    row[0] = static_cast<double>(i) * 1e-3;
    row[1] = 10.0 + static_cast<double>(i / 20);
    for (std::size_t j = 2; j < row.size(); ++j) row[j] = std::sin(0.01 * i + j);
    (void)w.push(s, row);
  }
  const TableId c = w.table("control");
  std::vector<double> crow(w.spec(c).columns.size(), 1.0);
  for (int i = 0; i < 4; ++i) {
    crow[0] = 0.01 * i;
    (void)w.push(c, crow);
  }
  const TableId e = w.table("events");
  std::vector<double> erow(w.spec(e).columns.size(), 2.0);
  const std::string_view texts[] = {"tooth_breakage", "tooth 2 lost in block 12"};
  (void)w.push(e, erow, texts);
  BlockSummarizer summarizer;
  std::vector<BlockSummary> blocks;
  for (int i = 0; i < 6; ++i) {
    if (auto b = summarizer.observe({0.01 * i, 10 + i / 2, 3, LoadQuantity::resultant_force,
                                     100.0 + i, 110.0, 120.0, 1.0, i > 1})) {
      blocks.push_back(*b);
    }
  }
  if (auto b = summarizer.finish()) blocks.push_back(*b);
  const TableId bt = w.table("blocks");
  std::array<double, kBlockRowValues> brow{};
  for (const BlockSummary& b : blocks) {
    block_row(b, brow);
    (void)w.push(bt, brow);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: run_log_fuzz_seeds OUT_DIR\n");
    return 2;
  }
  const std::filesystem::path out = argv[1];
  try {
    std::filesystem::create_directories(out);
    WriterOptions o;
    o.sync_to_disk = false;
    o.chunk_rows = 16;
    o.overwrite = true;
    {
      RunLogWriter w(out / "finished.h5", header(), tables(4096), o);
      push_rows(w, 60);
      w.close({true, "program finished", {}});
    }
    {
      RunLogWriter w(out / "writing.tmp.h5", header(), tables(4096), o);
      push_rows(w, 40);
      w.flush();
      std::filesystem::copy_file(out / "writing.tmp.h5", out / "being_written.h5",
                                 std::filesystem::copy_options::overwrite_existing);
      w.close();
      std::filesystem::remove(out / "writing.tmp.h5");
    }
    {
      WriterOptions slow = o;
      slow.flush_interval_s = 10.0;
      slow.poll_interval_s = 10.0;
      RunLogWriter w(out / "dropped.h5", header(), tables(8), slow);
      push_rows(w, 50);
      w.close({false, "stopped by the operator", {}});
    }
  } catch (const drivecal::Error& e) {
    std::fprintf(stderr, "run_log_fuzz_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
