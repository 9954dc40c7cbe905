#pragma once
// `drivecal wizard CAPTURE.h5 [--answers FILE] [--yes] ...`: picks the terminal and runs the
// wizard (docs/wizard.md).
//   --answers FILE and/or --yes  AnswersTerminal (no person; an unanswered prompt is an error
//                                naming its id)
//   stdin a terminal             GNU readline, colours when stdout is a terminal
//   otherwise                    plain lines from stdin, no colours

#include <string>

#include "drivecal/wizard/wizard.hpp"

namespace drivecal::wizard {

struct WizardCommand {
  WizardOptions options;
  std::string answers_file;  // empty: none
  bool yes = false;          // accept every default
  bool no_colour = false;    // never colour, even on a terminal
};

// Runs the wizard on the process's terminal; returns the exit status of run_wizard (a bad answers
// file is kWizardInputError with the line it names). Never throws.
int run_wizard_command(const WizardCommand& command);

}  // namespace drivecal::wizard
