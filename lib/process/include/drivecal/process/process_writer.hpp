#pragma once
// Writes a process file incrementally while the virtual machining model runs
// (docs/process-format.md, "Writing").
//
//   auto writer = ProcessWriter::create("part.h5", header);
//   for (...) writer.append(state);          // in program order, as the simulation goes
//   writer.finish(blocks);                    // writes /blocks, publishes "part.h5"
//
// Atomic publish: everything is written to "part.h5.tmp" (any such leftover is replaced); only
// finish() renames it to "part.h5" after the last byte is on disk. A writer destroyed without
// finish() (an exception in the simulation) or abort() removes the temporary file, so a failed
// simulation never leaves a file, half or whole, under the final name; an existing file there
// stays untouched until finish() replaces it.

#include <cstddef>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

#include "drivecal/process/process_block.hpp"
#include "drivecal/process/process_data.hpp"
#include "drivecal/process/process_header.hpp"
#include "drivecal/process/process_state.hpp"

namespace drivecal::process {

struct WriterOptions {
  std::size_t chunk_rows = 4096;  // rows per HDF5 chunk and per buffered write, >= 1
  int deflate_level = 4;          // gzip level 0..9 (0: no compression filter)
  bool sync_to_disk = true;       // fsync the temporary file before the rename
  void validate() const;          // InputError naming the field
};

class ProcessWriter {
 public:
  // Validates `header` (InputError) and creates `path` + ".tmp" with the header written
  // (IoError if it cannot be created). The final file does not exist until finish().
  static ProcessWriter create(const std::filesystem::path& path, const ProcessHeader& header,
                              const WriterOptions& options = {});

  ProcessWriter(ProcessWriter&&) noexcept;
  ProcessWriter& operator=(ProcessWriter&&) noexcept;
  ProcessWriter(const ProcessWriter&) = delete;
  ProcessWriter& operator=(const ProcessWriter&) = delete;
  ~ProcessWriter();  // abort() unless finished

  // Appends one state. Checks it against the previous one (t strictly increasing, s_total and
  // block_index non-decreasing, values finite and in range; InputError naming the state row and
  // field, the state is then not appended and the writer stays usable). Buffered: chunk_rows
  // rows are written at a time. IoError on a write failure.
  void append(const ProcessState& state);

  // Writes the blocks table and publishes the file. blocks[k].block_index must be k, every
  // appended state's block_index < blocks.size() with matching block_number. first_state and
  // state_count are computed here from the appended states (the values given are ignored).
  // Checks the blocks as the reader does (with append()'s checks of each state, everything
  // the reader validates), then fsyncs and renames. Afterwards the writer is closed.
  // InputError / IoError; on error the temporary file is removed and the writer is closed.
  void finish(std::span<const ProcessBlock> blocks);

  // Removes the temporary file; no-op after finish(). noexcept.
  void abort() noexcept;

  std::size_t rows() const noexcept;  // states appended so far
  bool finished() const noexcept;
  const std::filesystem::path& path() const noexcept;  // the final name
  std::filesystem::path temporary_path() const;        // path() + ".tmp"

 private:
  struct Impl;
  explicit ProcessWriter(std::unique_ptr<Impl> impl) noexcept;
  std::unique_ptr<Impl> impl_;
};

// Writes `data` in one go (create, append every state, finish with data.blocks).
void write_process(const std::filesystem::path& path, const ProcessData& data,
                   const WriterOptions& options = {});

}  // namespace drivecal::process
