// drivecal-monitor: the compact runtime. Thin main: parses the command line into a
// MonitorCommand and runs the library pipeline (docs/monitor.md).

#include <CLI/CLI.hpp>
#include <iostream>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/monitor/monitor_command.hpp"

int main(int argc, char** argv) {
  using drivecal::monitor::MonitorCommand;
  CLI::App app{
      "drivecal-monitor: sensorless force estimation, tool-breakage and chatter detection and "
      "adaptive feed control on a live machine, from the machine profile and the virtual process"};
  app.set_version_flag("--version", std::string("drivecal-monitor ") + drivecal::kVersion);
  MonitorCommand c;
  app.add_option("--profile", c.profile_file, "machine profile (JSON, drivecal refit)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--process", c.process_file, "virtual process file (HDF5, drivecal virtual)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--tools", c.tools_file,
                 "tool table (JSON) for the local virtual-tnc's job (default: the process "
                 "header's tool)")
      ->check(CLI::ExistingFile);
  app.add_option("--limits", c.limits_file, "per-tool limits (LIMITS.json, docs/afc-limits.md)")
      ->check(CLI::ExistingFile);
  app.add_option("--log", c.log_file, "run log to write (HDF5, docs/run-log-format.md)");
  app.add_flag("--overwrite", c.overwrite_log, "replace an existing run log");
  app.add_option("--csv", c.csv_file, "per-block summary to write (CSV)");
  app.add_option("--summary", c.summary_file, "machine-readable summary to write (JSON)");
  app.add_option("--host", c.host,
                 "address of the control; without it a local virtual-tnc is started");
  app.add_option("--port", c.port, "LSV-2 port of the control")->capture_default_str();
  app.add_option("--virtual-job", c.virtual_job_file,
                 "local virtual-tnc: a cutting job JSON whose fields (events, ...) are added to "
                 "the job built from the process header")
      ->check(CLI::ExistingFile);
  app.add_option("--virtual-machine", c.virtual_machine_file,
                 "local virtual-tnc: machine definition (virtual-tnc --machine)")
      ->check(CLI::ExistingFile);
  app.add_option("--realtime-factor", c.realtime_factor,
                 "local virtual-tnc: simulated seconds per wall-clock second")
      ->capture_default_str();
  app.add_option_function<double>(
      "--spindle-torque-constant", [&c](double v) { c.spindle_torque_constant_Nm_per_A = v; },
      "spindle motor torque constant K_t,s, N·m/A (overrides the profile's spindle section)");
  app.add_option_function<double>(
      "--spindle-inertia", [&c](double v) { c.spindle_inertia_kgm2 = v; },
      "spindle rotor + spindle + tool inertia J_s, kg·m²");
  bool no_control = false, no_chatter = false;
  app.add_flag("--no-control", no_control, "monitor only: never write the feed override");
  app.add_flag("--feedback-only", c.feedback_only,
               "feed control without the virtual model's feedforward (comparison runs)");
  app.add_flag("--no-chatter", no_chatter, "no chatter detection");
  app.add_option("--max-duration", c.max_duration_s, "stop after this many seconds (0: none)")
      ->capture_default_str();
  app.add_flag("-q,--quiet", c.quiet, "no status line");
  CLI11_PARSE(app, argc, argv);
  c.control_enabled = !no_control;
  c.chatter_enabled = !no_chatter;
  drivecal::acquire::install_stop_handlers();
  c.stop_request = &drivecal::acquire::stop_request();
  return drivecal::monitor::run_monitor(c, std::cerr);
}
