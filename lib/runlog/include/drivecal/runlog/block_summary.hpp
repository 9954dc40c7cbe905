#pragma once
// The per-block summary of a run, like the log of Heidenhain AFC: for each NC block executed,
// the tool, the peak and mean load, the reference, the lowest and highest override and the
// number of events (docs/run-log-format.md, "Block summary"). The BlockSummarizer builds it at
// the control rate (noexcept, no allocation); the rows go to the /blocks table and to a CSV file.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace drivecal::runlog {

struct RunLog;

// Which load the controller holds for the block's tool.
enum class LoadQuantity {
  resultant_force,  // peak resultant tool-tip force in the feed plane, N
  spindle_torque,   // spindle cutting torque, N·m
};

// One control-rate sample of the run, as the summarizer sees it.
struct BlockSample {
  double t_s = 0.0;
  long block = 0;  // NC block number
  int tool = 0;    // T number in effect
  LoadQuantity quantity = LoadQuantity::resultant_force;
  double load = 0.0;               // measured load (N or N·m per quantity); NaN: not available
  double virtual_load = 0.0;       // virtual model's load at 100 % override; NaN: not available
  double reference = 0.0;          // the controller's reference; NaN: none (no control)
  double override_fraction = 1.0;  // override in effect, 1 = 100 %
  bool engaged = true;  // the virtual model says the tool cuts (loads of air are not averaged)
};

struct BlockSummary {
  long block = 0;
  int tool = 0;
  LoadQuantity quantity = LoadQuantity::resultant_force;
  double t_start_s = 0.0;
  double t_end_s = 0.0;
  std::size_t samples = 0;          // samples observed
  std::size_t engaged_samples = 0;  // of them engaged (the load statistics' base)
  double peak_load = 0.0;           // NaN if no engaged sample had a load
  double mean_load = 0.0;
  double peak_virtual_load = 0.0;
  double mean_virtual_load = 0.0;
  double reference = 0.0;  // last finite reference of the block; NaN if none
  double override_min = 1.0;
  double override_max = 1.0;
  std::size_t events = 0;
};

// Unit of a quantity's loads: "N" or "N*m".
const char* load_unit(LoadQuantity quantity) noexcept;

class BlockSummarizer {
 public:
  // Adds a sample. When its block differs from the current one, the current block is finished
  // and returned (the sample starts the next). noexcept, no allocation.
  std::optional<BlockSummary> observe(const BlockSample& sample) noexcept;
  // Counts an event in the current block (the next block if none has started).
  void count_event() noexcept;
  // Finishes the current block (end of the run); nothing if no sample was observed.
  std::optional<BlockSummary> finish() noexcept;

 private:
  void start(const BlockSample& sample) noexcept;
  std::optional<BlockSummary> current_;
  double load_sum_ = 0.0;
  double virtual_sum_ = 0.0;
  std::size_t load_count_ = 0;
  std::size_t virtual_count_ = 0;
  std::size_t pending_events_ = 0;
};

// Number of values of a /blocks row (blocks_table() columns).
inline constexpr std::size_t kBlockRowValues = 15;
// The /blocks row of a summary, in blocks_table() column order.
void block_row(const BlockSummary& summary, std::span<double, kBlockRowValues> row) noexcept;
// The summaries of a read run log's /blocks table. InputError naming the row for a bad code.
std::vector<BlockSummary> block_summaries(const RunLog& log);

// The CSV text: header line, then one line per block:
// block,tool,t_start_s,t_end_s,quantity,unit,peak_load,mean_load,virtual_peak_load,
// virtual_mean_load,reference,override_min_pct,override_max_pct,events
std::string block_summary_csv(std::span<const BlockSummary> summaries);
// Writes it to `path` (atomically: temporary file + rename). IoError naming the path.
void write_block_summary_csv(const std::filesystem::path& path,
                             std::span<const BlockSummary> summaries);

}  // namespace drivecal::runlog
