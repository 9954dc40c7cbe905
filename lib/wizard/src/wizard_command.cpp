#include "drivecal/wizard/wizard_command.hpp"

#include <unistd.h>

#include <iostream>

#include "drivecal/core/error.hpp"

namespace drivecal::wizard {

int run_wizard_command(const WizardCommand& command) {
  const bool colour = !command.no_colour && ::isatty(STDOUT_FILENO) != 0;
  try {
    if (!command.answers_file.empty() || command.yes) {
      std::optional<Answers> answers;
      if (!command.answers_file.empty()) answers = Answers::read_file(command.answers_file);
      AnswersTerminal terminal(std::move(answers), command.yes, std::cout, colour);
      const int status = run_wizard(command.options, terminal);
      for (const auto& id : terminal.unused_answers()) {
        std::cout << "drivecal wizard: warning: " << command.answers_file << ":"
                  << " answer '" << id << "' was never asked for (a typing mistake?)\n";
      }
      return status;
    }
    if (::isatty(STDIN_FILENO) != 0) {
      auto terminal = make_readline_terminal();
      return run_wizard(command.options, *terminal);
    }
    StreamTerminal terminal(std::cin, std::cout, false, true);
    return run_wizard(command.options, terminal);
  } catch (const Error& e) {
    std::cout << "drivecal wizard: " << e.what() << "\n";
    return kWizardInputError;
  }
}

}  // namespace drivecal::wizard
