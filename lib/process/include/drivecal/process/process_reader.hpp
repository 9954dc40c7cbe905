#pragma once
// Reads and validates a process file into memory (docs/process-format.md, "Reading").
// Every violation is an InputError naming the file and the object, e.g.
//   "part.h5: /states/t_nominal_s: row 812: time not increasing (4.06 after 4.06)"
//   "part.h5: /tool: diameter_m attribute missing"
// a missing or unreadable file an IoError. HDF5 prints nothing.

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>

#include "drivecal/process/process_data.hpp"

namespace drivecal::process {

struct ReadOptions {
  // Most states accepted (guards against files claiming absurd lengths): 10 M states are
  // 14 hours at 5 ms, about 3 GB in memory.
  std::size_t max_states = std::size_t{10'000'000};
  std::size_t max_blocks = std::size_t{10'000'000};
  std::size_t max_program_bytes = std::size_t{64} << 20;  // program text
};

// Reads and validates the process file at `path`.
ProcessData read_process(const std::filesystem::path& path, const ReadOptions& options = {});

// Reads and validates a process file held in memory (an HDF5 file image); `source_name` names
// it in messages. Never touches the file system.
ProcessData read_process_image(std::span<const std::byte> image, const std::string& source_name,
                               const ReadOptions& options = {});

}  // namespace drivecal::process
