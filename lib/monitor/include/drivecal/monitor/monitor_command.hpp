#pragma once
// `drivecal-monitor` as a library pipeline (docs/monitor.md, "Command line"): loads and checks
// the profile, the process file and the limits, opens the run log, reaches the control (or starts
// a local virtual-tnc running the process file's program with a cutting job built from the
// process header), runs a MonitorSession until the program ends and writes the summary.
// The app (apps/drivecal-monitor) only parses the command line into a MonitorCommand.

#include <atomic>
#include <cstdint>
#include <iosfwd>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/monitor/monitor_session.hpp"
#include "drivecal/process/process_header.hpp"

namespace drivecal::monitor {

// Exit codes of drivecal-monitor (docs/monitor.md, "Exit status").
inline constexpr int kExitFinished = 0;      // the program ran to its end
inline constexpr int kExitInputError = 1;    // bad input (profile, process, limits, options)
inline constexpr int kExitRuntimeError = 2;  // the control could not be reached / failed
inline constexpr int kExitInterrupted = 3;   // SIGINT / SIGTERM
inline constexpr int kExitNotFinished = 4;   // the program stopped before its end (NC stop, error)

struct MonitorCommand {
  std::string profile_file;
  std::string process_file;
  std::string tools_file;   // tool table (for the local virtual-tnc's job); empty: the header's
  std::string limits_file;  // LIMITS.json; empty: defaults for every tool
  std::string log_file;     // run log (HDF5); empty: none
  bool overwrite_log = false;
  std::string csv_file;      // per-block summary CSV; empty: none
  std::string summary_file;  // machine-readable summary JSON; empty: none
  // Control: empty host starts a local virtual-tnc.
  std::string host;
  std::uint16_t port = 19000;
  std::string virtual_job_file;      // events (and overrides) for the local job
  std::string virtual_machine_file;  // --machine of the local virtual-tnc
  double realtime_factor = 1.0;      // local virtual-tnc's clock
  // Spindle (override the profile's spindle section).
  std::optional<double> spindle_torque_constant_Nm_per_A;
  std::optional<double> spindle_inertia_kgm2;
  bool control_enabled = true;  // false: --no-control (monitor only)
  bool feedback_only = false;   // the controller without the virtual model's feedforward
  bool chatter_enabled = true;
  double max_duration_s = 0.0;
  bool quiet = false;  // no status line
  std::atomic<bool>* stop_request = nullptr;

  void validate() const;  // InputError naming the option
};

// The cutting job (virtual-tnc "drivecal-cutting-job") that makes a local virtual-tnc cut what the
// process file simulated: stock, material with its nominal coefficients, the tool of the header
// (or of `tools_file`); `overrides` (a --virtual-job document) adds events and replaces fields.
// Relative *_file paths of the overrides are made absolute against `overrides_dir`.
nlohmann::json cutting_job_from_process(const process::ProcessHeader& header,
                                        const std::string& tools_file,
                                        const nlohmann::json* overrides,
                                        const std::string& overrides_dir);

// TNC:\nc_prog\<NAME>.I for the process's program (upper case, characters [A-Z0-9_]).
std::string remote_program_path(const process::ProcessHeader& header);

// The summary as JSON (docs/monitor.md, "Summary"). `scripted_events`: the job's events (local
// mode) used to classify detections; `sim_time_offset_s`: simulated time − scope time.
nlohmann::json summary_to_json(const SessionSummary& summary, const process::ProcessData& data,
                               const nlohmann::json& scripted_events, double sim_time_offset_s);

// The whole run; messages and the status line go to `log`. Returns the exit code; errors are
// reported on `log` as one line and mapped to kExitInputError / kExitRuntimeError.
int run_monitor(const MonitorCommand& command, std::ostream& log);

}  // namespace drivecal::monitor
