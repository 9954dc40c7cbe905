#include "drivecal/runlog/block_summary.hpp"

#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <system_error>

#include "drivecal/core/error.hpp"
#include "drivecal/runlog/run_log_reader.hpp"
#include "drivecal/runlog/standard_tables.hpp"

namespace drivecal::runlog {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double max_finite(double a, double b) noexcept {
  if (!std::isfinite(b)) return a;
  if (!std::isfinite(a)) return b;
  return a > b ? a : b;
}

std::string number(double value, const char* format = "%.6g") {
  if (!std::isfinite(value)) return "";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

}  // namespace

const char* load_unit(LoadQuantity quantity) noexcept {
  return quantity == LoadQuantity::spindle_torque ? "N*m" : "N";
}

void BlockSummarizer::start(const BlockSample& sample) noexcept {
  BlockSummary s;
  s.block = sample.block;
  s.tool = sample.tool;
  s.quantity = sample.quantity;
  s.t_start_s = sample.t_s;
  s.t_end_s = sample.t_s;
  s.peak_load = kNaN;
  s.mean_load = kNaN;
  s.peak_virtual_load = kNaN;
  s.mean_virtual_load = kNaN;
  s.reference = kNaN;
  s.override_min = sample.override_fraction;
  s.override_max = sample.override_fraction;
  s.events = pending_events_;
  pending_events_ = 0;
  current_ = s;
  load_sum_ = 0.0;
  virtual_sum_ = 0.0;
  load_count_ = 0;
  virtual_count_ = 0;
}

std::optional<BlockSummary> BlockSummarizer::observe(const BlockSample& sample) noexcept {
  std::optional<BlockSummary> done;
  if (current_ && current_->block != sample.block) done = finish();
  if (!current_) start(sample);
  BlockSummary& s = *current_;
  s.t_end_s = sample.t_s;
  s.tool = sample.tool;
  s.quantity = sample.quantity;
  ++s.samples;
  if (std::isfinite(sample.override_fraction)) {
    s.override_min = std::isfinite(s.override_min) && s.override_min < sample.override_fraction
                         ? s.override_min
                         : sample.override_fraction;
    s.override_max = std::isfinite(s.override_max) && s.override_max > sample.override_fraction
                         ? s.override_max
                         : sample.override_fraction;
  }
  if (std::isfinite(sample.reference)) s.reference = sample.reference;
  if (sample.engaged) {
    ++s.engaged_samples;
    if (std::isfinite(sample.load)) {
      s.peak_load = max_finite(s.peak_load, sample.load);
      load_sum_ += sample.load;
      ++load_count_;
    }
    if (std::isfinite(sample.virtual_load)) {
      s.peak_virtual_load = max_finite(s.peak_virtual_load, sample.virtual_load);
      virtual_sum_ += sample.virtual_load;
      ++virtual_count_;
    }
  }
  return done;
}

void BlockSummarizer::count_event() noexcept {
  if (current_) {
    ++current_->events;
  } else {
    ++pending_events_;
  }
}

std::optional<BlockSummary> BlockSummarizer::finish() noexcept {
  if (!current_) return std::nullopt;
  BlockSummary s = *current_;
  if (load_count_ > 0) s.mean_load = load_sum_ / static_cast<double>(load_count_);
  if (virtual_count_ > 0) s.mean_virtual_load = virtual_sum_ / static_cast<double>(virtual_count_);
  current_.reset();
  return s;
}

void block_row(const BlockSummary& s, std::span<double, kBlockRowValues> row) noexcept {
  row[0] = static_cast<double>(s.block);
  row[1] = static_cast<double>(s.tool);
  row[2] = s.quantity == LoadQuantity::spindle_torque ? 1.0 : 0.0;
  row[3] = s.t_start_s;
  row[4] = s.t_end_s;
  row[5] = static_cast<double>(s.samples);
  row[6] = static_cast<double>(s.engaged_samples);
  row[7] = s.peak_load;
  row[8] = s.mean_load;
  row[9] = s.peak_virtual_load;
  row[10] = s.mean_virtual_load;
  row[11] = s.reference;
  row[12] = s.override_min;
  row[13] = s.override_max;
  row[14] = static_cast<double>(s.events);
}

std::vector<BlockSummary> block_summaries(const RunLog& log) {
  const TableData& t = log.table(kBlocksTable);
  const std::string where = log.source + ": /" + std::string(kBlocksTable);
  auto column = [&](const char* name) -> const std::vector<double>* {
    return t.has(name) ? &t.values(name) : nullptr;
  };
  const auto* block = column("block");
  const auto* tool = column("tool");
  const auto* quantity = column("quantity");
  auto value = [&](const std::vector<double>* c, std::size_t i) { return c ? (*c)[i] : kNaN; };
  auto count = [](double v) {
    return std::isfinite(v) && v >= 0.0 ? static_cast<std::size_t>(v) : std::size_t{0};
  };
  std::vector<BlockSummary> out;
  out.reserve(t.rows);
  for (std::size_t i = 0; i < t.rows; ++i) {
    BlockSummary s;
    const double b = value(block, i);
    if (!std::isfinite(b)) {
      throw InputError("row " + std::to_string(i) + ": block number is not finite",
                       where + "/block");
    }
    s.block = static_cast<long>(b);
    const double tl = value(tool, i);
    s.tool = std::isfinite(tl) ? static_cast<int>(tl) : 0;
    const double q = value(quantity, i);
    if (std::isfinite(q) && q != 0.0 && q != 1.0) {
      throw InputError("row " + std::to_string(i) + ": quantity code " + number(q) +
                           " is neither 0 (force) nor 1 (torque)",
                       where + "/quantity");
    }
    s.quantity = q == 1.0 ? LoadQuantity::spindle_torque : LoadQuantity::resultant_force;
    s.t_start_s = value(column("t_start"), i);
    s.t_end_s = value(column("t_end"), i);
    s.samples = count(value(column("samples"), i));
    s.engaged_samples = count(value(column("engaged_samples"), i));
    s.peak_load = value(column("peak_load"), i);
    s.mean_load = value(column("mean_load"), i);
    s.peak_virtual_load = value(column("peak_virtual_load"), i);
    s.mean_virtual_load = value(column("mean_virtual_load"), i);
    s.reference = value(column("reference"), i);
    s.override_min = value(column("override_min"), i);
    s.override_max = value(column("override_max"), i);
    s.events = count(value(column("events"), i));
    out.push_back(s);
  }
  return out;
}

std::string block_summary_csv(std::span<const BlockSummary> summaries) {
  std::string text =
      "block,tool,t_start_s,t_end_s,quantity,unit,peak_load,mean_load,virtual_peak_load,"
      "virtual_mean_load,reference,override_min_pct,override_max_pct,events\n";
  for (const BlockSummary& s : summaries) {
    text += std::to_string(s.block) + "," + std::to_string(s.tool) + "," +
            number(s.t_start_s, "%.4f") + "," + number(s.t_end_s, "%.4f") + "," +
            (s.quantity == LoadQuantity::spindle_torque ? "spindle_torque" : "resultant_force") +
            "," + load_unit(s.quantity) + "," + number(s.peak_load) + "," + number(s.mean_load) +
            "," + number(s.peak_virtual_load) + "," + number(s.mean_virtual_load) + "," +
            number(s.reference) + "," + number(100.0 * s.override_min, "%.1f") + "," +
            number(100.0 * s.override_max, "%.1f") + "," + std::to_string(s.events) + "\n";
  }
  return text;
}

void write_block_summary_csv(const std::filesystem::path& path,
                             std::span<const BlockSummary> summaries) {
  const std::string text = block_summary_csv(summaries);
  const std::filesystem::path temporary = path.string() + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw IoError(std::string("cannot create the file (") + std::strerror(errno) + ")",
                    path.string(), "check that the directory exists and is writable");
    }
    out << text;
    out.flush();
    if (!out) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw IoError("cannot write the file", path.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(temporary, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw IoError("cannot rename the written file into place (" + ec.message() + ")",
                  path.string());
  }
}

}  // namespace drivecal::runlog
