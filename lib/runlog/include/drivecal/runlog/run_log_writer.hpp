#pragma once
// Writes a run log (docs/run-log-format.md) while the monitor runs.
//
// push() is called from the real-time threads: noexcept, allocation-free and never blocking.
// It copies the row into a preallocated single-producer/single-consumer ring of its table; a
// background thread drains the rings, writes the rows to chunked, extendible HDF5 datasets and
// flushes the file every WriterOptions::flush_interval_s. While it is written the file is in
// HDF5 SWMR mode, so a killed monitor leaves a file that read_run_log() (and h5py with
// swmr=True) reads up to the last flush. close() drains everything, leaves SWMR mode and
// writes the final attributes (complete, stop_reason, end time, rows and dropped rows per
// table).
//
// A push into a full ring drops the row and counts it (stats().dropped; attribute
// `dropped_rows` of the table at close); the pushing thread is never held up by the disk.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "drivecal/runlog/run_header.hpp"
#include "drivecal/runlog/table_spec.hpp"

namespace drivecal::runlog {

struct WriterOptions {
  // Replace an existing file. false (default): an existing file is an InputError.
  bool overwrite = false;
  // Longest time between two flushes to the file, s. A killed writer loses at most about this
  // much of the newest rows. 0.01 ≤ flush_interval_s ≤ 60.
  double flush_interval_s = 1.0;
  // How often the writer thread drains the rings, s. 0.001 ≤ poll_interval_s ≤ flush_interval_s.
  double poll_interval_s = 0.02;
  // Rows per HDF5 chunk. 16 ≤ chunk_rows ≤ 1048576.
  std::size_t chunk_rows = 1024;
  // fsync() the file after every flush (survives a power loss, not only a killed process).
  bool sync_to_disk = true;

  // Throws InputError naming the violated field.
  void validate() const;
};

struct RunEnd {
  bool complete = true;                  // root attribute `complete` (1 / 0)
  std::string stop_reason = "finished";  // root attribute `stop_reason`, not empty
  // Further root attributes written at the end (strings), e.g. a summary.
  std::vector<std::pair<std::string, std::string>> attributes;
};

// Counters of one table. Monotonic; readable from any thread.
struct WriterStats {
  std::uint64_t pushed = 0;    // rows accepted by push()
  std::uint64_t dropped = 0;   // rows refused because the ring was full
  std::uint64_t rejected = 0;  // rows refused for a wrong number of values or texts
  std::uint64_t written = 0;   // rows handed to HDF5
  std::uint64_t flushed = 0;   // rows known to be flushed to the file
};

class RunLogWriter {
 public:
  // Creates the file with every table, dataset and attribute (complete = 0,
  // stop_reason = "not finished: ..."), switches it to SWMR mode and starts the writer thread.
  // Throws InputError for invalid specs/options/header, an existing file (without overwrite) or
  // a duplicate table name; IoError naming the path if the file cannot be created.
  RunLogWriter(const std::filesystem::path& path, const RunHeader& header,
               std::vector<TableSpec> tables, const WriterOptions& options = {});
  RunLogWriter(RunLogWriter&&) noexcept;
  RunLogWriter& operator=(RunLogWriter&&) noexcept;
  RunLogWriter(const RunLogWriter&) = delete;
  RunLogWriter& operator=(const RunLogWriter&) = delete;
  // Closes an open log as incomplete ("run log writer destroyed before close()"); never throws.
  ~RunLogWriter();

  const std::filesystem::path& path() const noexcept;
  std::size_t table_count() const noexcept;
  const TableSpec& spec(TableId table) const;  // InputError for an unknown id
  // Id of table `name`, index of a column in its rows; InputError naming them if absent.
  TableId table(std::string_view name) const;
  std::size_t column(TableId table, std::string_view name) const;
  std::size_t text_column(TableId table, std::string_view name) const;

  // Pushes one row: values[j] for numeric column j (spec order), texts[k] for text column k.
  // Real-time safe: noexcept, no allocation, no lock (except the spin lock of a multi_producer
  // table), no system call. Returns false if the row was not taken: the ring is full (counted
  // as dropped), the sizes do not match the table (rejected), the id is unknown or the log is
  // closed. Texts longer than their column's max_bytes are cut.
  bool push(TableId table, std::span<const double> values) noexcept;
  bool push(TableId table, std::span<const double> values,
            std::span<const std::string_view> texts) noexcept;

  WriterStats stats(TableId table) const noexcept;  // zeros for an unknown id
  std::uint64_t dropped_rows() const noexcept;      // dropped + rejected, all tables

  // The first failure of the writer thread (disk full, ...), or empty. After a failure nothing
  // more is written; what was flushed stays readable.
  std::string failure() const;

  // Writes and flushes everything pushed before the call; returns when it is on the file.
  // Throws IoError after a write failure. Not for the real-time threads.
  void flush();

  // Drains and writes everything pushed, stops the writer thread, leaves SWMR mode and writes
  // the final attributes. Pushes racing with close() may be dropped. Throws InputError if
  // already closed or end.stop_reason is empty, IoError if writing failed (the file then keeps
  // what was flushed, marked unfinished).
  void close(const RunEnd& end = {});
  bool closed() const noexcept;

  class Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace drivecal::runlog
