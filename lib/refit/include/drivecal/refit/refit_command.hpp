#pragma once
// `drivecal refit CAPTURE.h5 -o PROFILE.json [--report DIR] [--axes X,Y] [--sample-rate HZ]`
// (../shared/contract.md; docs/refit.md): runs refit_capture, prints the summary table, writes the
// profile atomically, and the report plots when asked.
//
// Exit status: 0 when every axis was fitted; 1 when some axis failed (the profile then holds the
// others, and each failure is one line on stderr naming the run and dataset); 1 with no profile
// written when no axis could be fitted or the capture cannot be read.

#include <map>
#include <optional>
#include <ostream>
#include <set>
#include <string>

#include "drivecal/refit/refit.hpp"

namespace drivecal::refit {

struct RefitCommand {
  std::string capture_file;
  std::string profile_file;
  std::string report_directory;  // empty: no report
  std::set<std::string> axes;    // empty: all
  std::optional<double> sample_rate_hz;
  bool quiet = false;  // no summary table
  // Fit a delay of the hammer channel against the drive's (docs/modal-fit.md §8a), e.g. for a
  // hammer recorded by an external DAQ; kept only where it earns its BIC gain.
  bool fit_channel_delay = false;
  // Per axis "auto", "none" or N·m (--load-torque Z=1.55); parsed by run_refit_command.
  std::map<std::string, std::string> load_torque;
};

// Never throws: every failure becomes a message on `err` and a non-zero status.
int run_refit_command(const RefitCommand& command, std::ostream& out, std::ostream& err);

}  // namespace drivecal::refit
