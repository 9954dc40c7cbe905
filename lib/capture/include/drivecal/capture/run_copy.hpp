#pragma once
// Writing a run held in memory (as CaptureReader returns it, or as a test or another tool builds
// it) into a capture file: its kind, axis, rate, datasets with units and its string, integer and
// float attributes, as one finished run.

#include <string>

#include "drivecal/capture/capture.hpp"
#include "drivecal/capture/capture_writer.hpp"

namespace drivecal::capture {

// Appends `run` to `writer` under `name` (empty: run.name). `time` is written first, the other
// datasets in name order; attributes the writer manages itself (kind, axis, sample_rate_hz,
// complete, samples, stop_reason) are not copied, and the run is finished as run.complete with
// run.stop_reason (or "finished"). Throws InputError for a run that is not valid for writing (the
// message names the run and dataset), IoError if the file cannot be written.
void write_run(CaptureWriter& writer, const Run& run, const std::string& name = {});

}  // namespace drivecal::capture
