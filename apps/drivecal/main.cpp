// drivecal: the workbench. Thin main: parses the command line and calls one library pipeline
// per subcommand.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/acquire/inspect.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/machining/virtual_command.hpp"
#include "drivecal/refit/refit_command.hpp"
#include "drivecal/runreport/report_command.hpp"
#include "drivecal/wizard/wizard_command.hpp"

namespace {

using drivecal::acquire::CaptureJob;
using drivecal::acquire::ControlTarget;

void add_control_options(CLI::App& app, ControlTarget& target) {
  app.add_option("--host", target.host,
                 "address of the control; without it a local virtual-tnc is started");
  app.add_option("--port", target.port, "LSV-2 port of the control")->capture_default_str();
  app.add_option("--machine", target.local_machine_file,
                 "machine definition for the local virtual-tnc (see virtual-tnc "
                 "--print-default-machine)");
  app.add_option("--timeout", target.timeout_s, "deadline of one exchange with the control, s")
      ->capture_default_str();
  app.add_option_function<double>(
         "--sim-speed",
         [&target](double factor) {
           target.local_arguments = {"--realtime-factor", std::to_string(factor)};
         },
         "clock of the local virtual-tnc relative to real time (tests; default 1)")
      ->check(CLI::Range(0.1, 20.0));
}

void add_capture_options(CLI::App& app, CaptureJob& job) {
  app.add_option("--axis", job.axis, "the feed axis (X, Y, Z, ...)")->required();
  app.add_option("-o,--output", job.output_file,
                 "capture file (HDF5); an existing capture gets a new run")
      ->required();
  app.add_option("--run", job.run_name, "run name (default <kind>_<axis>_<n>)");
  app.add_option("--kt", job.datasheet.torque_constant_Nm_per_A,
                 "motor torque constant K_t, N·m/A (datasheet)");
  app.add_option("--lead", job.datasheet.screw_lead_mm, "ball-screw lead, mm");
  app.add_option("--efficiency", job.datasheet.efficiency, "drive efficiency η, 0 < η ≤ 1");
  app.add_option("--machine-data", job.datasheet.machine_data_file,
                 "JSON with datasheet values per axis: {\"axes\": {\"X\": {...}}}");
  app.add_option("--interval-us", job.interval_us, "scope interval, µs (100 = 10 kHz)")
      ->capture_default_str();
  app.add_option("--scope-map", job.scope_map_file,
                 "JSON naming the control's scope channels (docs/file-formats.md, \"Scope map\")");
  app.add_option("--flush-s", job.flush_interval_s, "longest time between flushes to disk, s")
      ->capture_default_str();
  app.add_option("--travel-min", job.travel_min_mm, "negative end of the usable travel, mm");
  app.add_option("--travel-max", job.travel_max_mm, "positive end of the usable travel, mm");
  app.add_option("--rapid", job.rapid_mm_per_min, "rapid feed of the axis, mm/min");
  app.add_option("--max-feed", job.max_feed_mm_per_min,
                 "highest programmable feed of the axis, mm/min (top plateau)");
  app.add_option("--acceleration", job.acceleration_mm_per_s2,
                 "path acceleration of the control, mm/s²");
  app.add_option("--max-duration-s", job.max_duration_s,
                 "stop recording after this long (0: from the test, with margin)");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"drivecal: identification and calibration workbench for CNC feed drives"};
  app.set_version_flag("--version", std::string("drivecal ") + drivecal::kVersion);
  app.require_subcommand(1);

  ControlTarget target;
  CaptureJob job;
  auto* capture = app.add_subcommand("capture", "record a test of one axis over LSV-2");
  capture->require_subcommand(1);
  auto* sweep = capture->add_subcommand(
      "sweep", "constant-velocity plateaus both ways, ramps and pre-sliding reversals");
  add_control_options(*sweep, target);
  add_capture_options(*sweep, job);
  sweep->add_option("--speeds", job.speeds, "plateau speeds per direction")->capture_default_str();
  sweep->add_option("--plateau-s", job.plateau_s, "shortest plateau, s")->capture_default_str();
  sweep->callback([&] { job.kind = drivecal::capture::RunKind::kSweep; });
  auto* impulse =
      capture->add_subcommand("impulse", "record impulse-hammer hits on the axis's table");
  add_control_options(*impulse, target);
  add_capture_options(*impulse, job);
  impulse->add_option("--hits", job.hits, "number of hits")->capture_default_str();
  impulse->add_option("--hit-interval-s", job.hit_interval_s, "time between hits, s")
      ->capture_default_str();
  impulse->add_option("--tail-s", job.impulse_tail_s, "recorded after the last hit, s")
      ->capture_default_str();
  impulse
      ->add_option("--traverse-feed", job.traverse_feed_mm_per_min,
                   "feed the axis traverses at during the hits, mm/min (0: hits at standstill, "
                   "where stiction carries part of the blow; docs/frf.md)")
      ->capture_default_str();
  impulse
      ->add_option("--impulse-window-s", job.impulse_window_s,
                   "constant-feed time each hit needs before a reversal, s")
      ->capture_default_str();
  impulse->callback([&] { job.kind = drivecal::capture::RunKind::kImpulse; });

  drivecal::refit::RefitCommand refit;
  std::string refit_axes;
  auto* refit_cmd =
      app.add_subcommand("refit", "identify every axis of a capture and write the machine profile");
  refit_cmd->add_option("CAPTURE", refit.capture_file, "capture file (HDF5)")
      ->required()
      ->check(CLI::ExistingFile);
  refit_cmd->add_option("-o,--output", refit.profile_file, "machine profile to write (JSON)")
      ->required();
  refit_cmd->add_option("--report", refit.report_directory,
                        "directory for the report plots (PNG) and index.md");
  refit_cmd->add_option("--axes", refit_axes, "axes to fit, comma-separated (default: all)");
  refit_cmd->add_option("--sample-rate", refit.sample_rate_hz,
                        "runtime sample rate the compensator is built for, Hz (default: the "
                        "impulse runs' rate)");
  refit_cmd->add_flag("--fit-channel-delay", refit.fit_channel_delay,
                      "also fit a lead of the hammer channel against the drive's (an external "
                      "DAQ's filters; kept only where it is significant)");
  std::vector<std::string> refit_load_torque;
  refit_cmd
      ->add_option("--load-torque", refit_load_torque,
                   "constant load torque per axis, AXIS=auto|none|N·m (e.g. Z=1.55, the net "
                   "weight of a vertical axis at the motor); default auto: estimated when the "
                   "sweep shows one")
      ->delimiter(',');
  refit_cmd->add_flag("-q,--quiet", refit.quiet, "no summary table");

  drivecal::machining::VirtualCommand virt;
  auto* virtual_cmd = app.add_subcommand(
      "virtual", "simulate a part program: engagement, forces, torque, power -> process file");
  virtual_cmd->add_option("PROGRAM", virt.program_file, "NC part program (ISO subset)")
      ->required()
      ->check(CLI::ExistingFile);
  virtual_cmd->add_option("--tool", virt.tool_id,
                          "tool id of the tool table (default: the program's T word)");
  virtual_cmd->add_option("--tools", virt.tools_file,
                          "tool table JSON (default: the shipped datasets/tools/tools.json)");
  virtual_cmd->add_option("--material", virt.material, "work material, a name of the table")
      ->required();
  virtual_cmd->add_option(
      "--materials", virt.materials_file,
      "material table JSON (default: the shipped datasets/materials/materials.json)");
  virtual_cmd->add_option("--stock", virt.stock_mm, "stock box X0,Y0,Z0,X1,Y1,Z1 in mm")
      ->required();
  virtual_cmd->add_option("-o,--output", virt.output_file, "process file to write (HDF5)")
      ->required();
  virtual_cmd->add_option("--report", virt.report_directory,
                          "directory for the report plots (PNG) and index.md");
  virtual_cmd->add_option_function<double>(
      "--resolution", [&virt](double mm) { virt.options.resolution_m = mm * 1e-3; },
      "z-map cell size, mm (default 0.25)");
  virtual_cmd
      ->add_option("--axial-slices", virt.options.axial_slices,
                   "engagement slices over the engaged depth")
      ->capture_default_str();
  virtual_cmd
      ->add_option("--samples-per-tooth", virt.options.samples_per_tooth,
                   "force samples per tooth period")
      ->capture_default_str();
  virtual_cmd->add_option_function<double>(
      "--state-period-ms", [&virt](double ms) { virt.options.state_period_s = ms * 1e-3; },
      "nominal time between process states, ms (default 5)");
  virtual_cmd->add_flag("-q,--quiet", virt.quiet, "no summary");

  drivecal::runreport::ReportCommand report;
  auto* report_cmd = app.add_subcommand(
      "report", "plot a drivecal-monitor run log: measured vs virtual load, override, events");
  report_cmd->add_option("RUN", report.run_file, "run log of drivecal-monitor (HDF5)")
      ->required()
      ->check(CLI::ExistingFile);
  report_cmd
      ->add_option("-o,--output", report.output_directory,
                   "directory for the plots (PNG) and index.md")
      ->required();
  report_cmd->add_option("--csv", report.csv_file, "also write the per-block summary as CSV");
  report_cmd->add_option("--width", report.options.width_px, "plot width, pixels")
      ->capture_default_str();
  report_cmd->add_option("--height", report.options.height_px, "plot height, pixels")
      ->capture_default_str();
  report_cmd->add_flag("-q,--quiet", report.quiet, "no list of the files written");

  drivecal::wizard::WizardCommand wizard;
  std::string wizard_axes;
  auto* wizard_cmd = app.add_subcommand(
      "wizard", "guided commissioning: connect, datasheet, sweeps, impulse tests, fit, profile");
  wizard_cmd->add_option("CAPTURE", wizard.options.capture_file,
                         "capture file (HDF5) holding the recordings and the wizard's progress; "
                         "run again on it to continue (default: PROFILE's name with .h5, else "
                         "commissioning.h5)");
  add_control_options(*wizard_cmd, wizard.options.target);
  wizard_cmd->add_option("--answers", wizard.answers_file,
                         "answer the prompts from FILE (id = value lines, docs/wizard.md)");
  wizard_cmd->add_flag("-y,--yes", wizard.yes, "accept the default of every prompt not answered");
  wizard_cmd->add_option("--axes", wizard_axes, "default axes to commission, e.g. X,Y,Z");
  wizard_cmd->add_option("-o,--output,--profile", wizard.options.profile_file,
                         "profile file to write (default: CAPTURE's name with .json)");
  wizard_cmd->add_option("--report", wizard.options.report_directory,
                         "default report directory (default: CAPTURE's name with -report)");
  wizard_cmd->add_option("--hits", wizard.options.hits, "hits of each impulse test")
      ->capture_default_str();
  wizard_cmd
      ->add_option("--traverse-feed", wizard.options.traverse_feed_mm_per_min,
                   "feed of the axis during the hits, mm/min")
      ->capture_default_str();
  wizard_cmd
      ->add_option("--sweep-sim-speed", wizard.options.sweep_sim_speed,
                   "local virtual-tnc: clock during the sweeps (tests; default 1)")
      ->check(CLI::Range(0.1, 20.0));
  wizard_cmd
      ->add_option("--impulse-sim-speed", wizard.options.impulse_sim_speed,
                   "local virtual-tnc: clock during the impulse tests (tests; default 1)")
      ->check(CLI::Range(0.1, 20.0));
  wizard_cmd
      ->add_option("--sweep-interval-us", wizard.options.sweep_interval_us,
                   "scope interval of the sweeps, us")
      ->capture_default_str();
  wizard_cmd
      ->add_option("--impulse-interval-us", wizard.options.impulse_interval_us,
                   "scope interval of the impulse tests, us")
      ->capture_default_str();
  wizard_cmd
      ->add_option("--target-bandwidth", wizard.options.gates.target_bandwidth_hz,
                   "compensated bandwidth the profile should reach, Hz")
      ->capture_default_str();
  wizard_cmd
      ->add_option("--max-attempts", wizard.options.max_attempts,
                   "recordings of a step after which a failed gate no longer defaults to redo")
      ->capture_default_str()
      ->check(CLI::Range(1, 20));
  wizard_cmd->add_flag("--no-colour", wizard.no_colour, "plain output even on a terminal");

  std::string inspect_file;
  auto* inspect = app.add_subcommand("inspect", "show what a capture file holds");
  inspect->add_option("FILE", inspect_file, "capture file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  try {
    if (*refit_cmd) {
      std::stringstream axes(refit_axes);
      for (std::string axis; std::getline(axes, axis, ',');) {
        if (!axis.empty()) refit.axes.insert(axis);
      }
      for (const std::string& item : refit_load_torque) {
        const auto equals = item.find('=');
        if (equals == std::string::npos || equals == 0) {
          std::cerr << "drivecal refit: --load-torque '" << item
                    << "': expected AXIS=auto, AXIS=none or AXIS=<N·m>\n";
          return 1;
        }
        refit.load_torque[item.substr(0, equals)] = item.substr(equals + 1);
      }
      return drivecal::refit::run_refit_command(refit, std::cout, std::cerr);
    }
    if (*virtual_cmd) return drivecal::machining::run_virtual_command(virt, std::cout, std::cerr);
    if (*wizard_cmd) {
      if (wizard.options.capture_file.empty()) {
        // The contract's form `drivecal wizard [-o PROFILE.json]`: the capture beside the profile.
        wizard.options.capture_file = wizard.options.profile_file.empty()
                                          ? std::string("commissioning.h5")
                                          : std::filesystem::path(wizard.options.profile_file)
                                                .replace_extension(".h5")
                                                .string();
      }
      std::stringstream axes(wizard_axes);
      for (std::string axis; std::getline(axes, axis, ',');) {
        if (!axis.empty()) wizard.options.axes.push_back(axis);
      }
      return drivecal::wizard::run_wizard_command(wizard);
    }
    if (*report_cmd) return drivecal::runreport::run_report_command(report, std::cout, std::cerr);
    if (*inspect) {
      drivecal::acquire::inspect_capture(inspect_file, std::cout);
      return 0;
    }
    drivecal::acquire::install_stop_handlers();
    const auto summary = drivecal::acquire::run_capture(target, job, std::cout);
    summary.print(std::cout);
    return summary.complete ? 0 : 3;
  } catch (const drivecal::Error& e) {
    std::cerr << "drivecal: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "drivecal: unexpected error: " << e.what() << "\n";
    return 2;
  }
}
