#pragma once
// `drivecal wizard CAPTURE.h5` (issue 6 §1, docs/wizard.md): the guided commissioning of a
// machine, from an unknown control to a validated profile and the command that starts monitoring.
//
// Steps (each says what it is about to do; every step that moves an axis asks first):
//   connect    the control at --host, or a local virtual-tnc (saying so)
//   identify   the control's identity and axes; the axes to commission
//   datasheet  K_t, screw lead and efficiency per axis (defaults from the control's machine
//              parameters where it offers them); they go into the capture's /machine/axes
//   sweep A    generate, upload and record the sweep program of axis A, plateaus live, gate
//   impulse A  the impulse test on the traversing axis hit by hit, each hit accepted or rejected
//              with its reason and the running coherence, gate
//   fit        drivecal refit with --report: summary, plots, bandwidth against the target
//   export     the profile checked as drivecal-monitor reads it, written where asked
//   monitor    the exact drivecal-monitor command line
// Progress lives in the capture (/wizard, wizard_state.hpp): running the wizard again on the same
// file continues where it stopped; a recording interrupted by Ctrl-C stays in the capture as an
// incomplete run and its step is offered again.

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/capture/capture.hpp"
#include "drivecal/wizard/quality_gates.hpp"
#include "drivecal/wizard/terminal.hpp"
#include "drivecal/wizard/wizard_state.hpp"

namespace drivecal::wizard {

struct WizardOptions {
  std::string capture_file;       // required; created at the datasheet step if absent
  acquire::ControlTarget target;  // host (empty: local virtual-tnc), port, --machine, timeout
  std::vector<std::string> axes;  // default answer of identify.axes; empty: the control's axes
  std::string profile_file;       // default answer of fit.profile; empty: CAPTURE stem + ".json"
  std::string report_directory;   // default of fit.report; empty: CAPTURE stem + "-report"
  int hits = 10;                  // hits of the impulse test
  double traverse_feed_mm_per_min = 1000.0;  // the axis's feed during the hits
  // Local virtual-tnc only: its clock relative to real time per recording (tests use 20 and 4),
  // and the scope intervals (tests record the sweep at 600 us).
  double sweep_sim_speed = 1.0;
  double impulse_sim_speed = 1.0;
  std::uint32_t sweep_interval_us = 100;
  std::uint32_t impulse_interval_us = 100;
  // Recordings of one step after which a failing gate no longer makes "redo" the default (so a
  // script never loops).
  int max_attempts = 3;
  GateOptions gates;
  void validate() const;  // InputError naming the option
};

// Exit status of run_wizard.
inline constexpr int kWizardFinished = 0;      // every step done (or the profile exported)
inline constexpr int kWizardInputError = 1;    // bad input, an unanswerable prompt, a failed step
inline constexpr int kWizardControlError = 2;  // the control could not be reached
inline constexpr int kWizardInterrupted = 3;   // Ctrl-C: everything recorded is kept
inline constexpr int kWizardPaused = 4;        // the user chose "quit": run again to continue

// Runs the wizard; never throws (errors are printed on the terminal with the prompt id or step).
int run_wizard(const WizardOptions& options, Terminal& terminal);

// Checks `state` against what the capture holds: accepted runs that are missing are forgotten,
// axes without a datasheet are dropped. Returns one sentence per change or fact worth telling
// (e.g. "sweep_X_2 was interrupted (incomplete): the sweep of X is offered again").
std::vector<std::string> reconcile_state(WizardState& state, const capture::Capture& capture);

// The drivecal-monitor command line for a profile and a process file (docs/monitor.md), shell-
// quoted; `host` empty: the local virtual-tnc.
std::string monitor_command(const std::string& profile_file, const std::string& process_file,
                            const std::string& host, std::uint16_t port);

// Quotes a word for a POSIX shell when it needs it.
std::string shell_quote(const std::string& word);

}  // namespace drivecal::wizard
