// virtual-tnc: a simulated iTNC 530 with feed drives, spindle and impulse hammer, serving LSV-2
// over TCP (docs/virtual-tnc.md). Thin main: parses the command line, builds the VirtualTnc,
// prints the ready line and waits for SIGINT/SIGTERM.

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/profile/profile_io.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "drivecal/sim/drive_truth.hpp"
#include "drivecal/sim/machine_definition.hpp"
#include "drivecal/tncserver/virtual_tnc.hpp"

namespace {

int fail(const std::exception& e) {
  std::cerr << "virtual-tnc: " << e.what() << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"virtual-tnc: a simulated iTNC 530 serving LSV-2 (docs/virtual-tnc.md)"};
  drivecal::tncserver::VirtualTncOptions options;
  std::string machine_file;
  std::string job_file;
  bool print_default_machine = false;
  bool print_truth = false;
  std::string compare_file;
  bool version = false;
  app.add_option("--port", options.lsv2_port, "LSV-2 port (0: any free port)")
      ->capture_default_str();
  app.add_option("--bind", options.bind_address, "address both ports listen on")
      ->capture_default_str();
  app.add_option("--operator-port", options.operator_port,
                 "port of the simulated operator's line protocol (0: any free port)")
      ->capture_default_str();
  app.add_option("--machine", machine_file,
                 "JSON file with the simulated machine's true parameters "
                 "(see --print-default-machine)");
  app.add_option("--job", job_file,
                 "JSON file of a machining job: stock, material, tools, events "
                 "(docs/virtual-tnc.md, \"Job JSON\"); the machine then cuts");
  app.add_flag("--print-default-machine", print_default_machine,
               "print the built-in machine definition as JSON and exit");
  app.add_option("--compare", compare_file,
                 "with --print-truth: compare the profile PROFILE.json with the truth (a table of "
                 "identified against true values)");
  app.add_flag("--print-truth", print_truth,
               "print the true drive parameters of the machine (--machine or the built-in one) "
               "as drivecal refit identifies them (J_e, friction per direction) as JSON and exit");
  app.add_option("--realtime-factor", options.simulation.realtime_factor,
                 "simulated seconds per wall-clock second")
      ->capture_default_str();
  app.add_option("--max-connections", options.max_connections, "connections per port")
      ->capture_default_str();
  app.add_option("--idle-timeout-s", options.idle_timeout_s,
                 "close a connection idle for this long, s")
      ->capture_default_str();
  app.add_flag("--version", version, "print the version and exit");
  CLI11_PARSE(app, argc, argv);

  if (version) {
    std::cout << "virtual-tnc " << drivecal::kVersion << "\n";
    return 0;
  }
  try {
    if (print_default_machine) {
      std::cout << drivecal::sim::to_json(drivecal::sim::default_machine()).dump(2) << "\n";
      return 0;
    }
    const drivecal::sim::MachineDefinition machine =
        machine_file.empty() ? drivecal::sim::default_machine()
                             : drivecal::sim::machine_from_json(
                                   drivecal::read_json_file(machine_file), machine_file);

    if (print_truth) {
      const auto truth = drivecal::sim::drive_truth(machine);
      if (compare_file.empty()) {
        std::cout << drivecal::sim::to_json(truth).dump(2) << "\n";
      } else {
        std::cout << drivecal::sim::compare_with_profile(
            truth, drivecal::profile::read_profile_file(compare_file));
      }
      return 0;
    }
    if (!job_file.empty()) options.job = drivecal::sim::read_cutting_job(job_file);

    // Block the stop signals in every thread; the main thread waits for them below.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    drivecal::tncserver::VirtualTnc tnc(machine, options);
    tnc.start();
    std::cout << tnc.ready_line() << std::endl;  // flushed: tests wait for this line

    int signal_number = 0;
    sigwait(&stop_signals, &signal_number);
    std::cerr << "virtual-tnc: " << (signal_number == SIGINT ? "SIGINT" : "SIGTERM")
              << ", shutting down\n";
    tnc.stop();
    return 0;
  } catch (const std::exception& e) {
    return fail(e);
  }
}
