// The interactive terminal: GNU readline's alternate (callback) interface, so that a Ctrl-C at a
// prompt ends the prompt cleanly (the wizard then stops, keeping everything recorded) instead of
// readline's default signal handling.
#include <readline/history.h>
#include <readline/readline.h>
#include <sys/select.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <iostream>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/wizard/terminal.hpp"

namespace drivecal::wizard {
namespace {

// The line handler's result (readline's callback interface has no user pointer).
struct LineResult {
  bool done = false;
  bool end_of_input = false;
  std::string line;
};
LineResult g_result;

extern "C" void on_line(char* line) {
  g_result.done = true;
  if (line == nullptr) {
    g_result.end_of_input = true;
  } else {
    g_result.line = line;
    if (*line != '\0') add_history(line);
    std::free(line);
  }
  rl_callback_handler_remove();
}

// Readline counts every prompt character as visible unless marked: ANSI sequences go between
// RL_PROMPT_START_IGNORE and RL_PROMPT_END_IGNORE.
std::string readline_prompt(const std::string& text, bool colour) {
  if (!colour) return text;
  return std::string(1, RL_PROMPT_START_IGNORE) + "\033[1m" + RL_PROMPT_END_IGNORE + text +
         RL_PROMPT_START_IGNORE + "\033[0m" + RL_PROMPT_END_IGNORE;
}

class ReadlineTerminal : public Terminal {
 public:
  explicit ReadlineTerminal(std::string history_file)
      : history_file_(std::move(history_file)), colour_(::isatty(STDOUT_FILENO) != 0) {
    rl_catch_signals = 0;
    rl_catch_sigwinch = 1;
    using_history();
    if (!history_file_.empty()) read_history(history_file_.c_str());
  }
  ~ReadlineTerminal() override {
    if (!history_file_.empty()) write_history(history_file_.c_str());
  }

  std::ostream& out() override { return std::cout; }
  bool colour() const override { return colour_; }
  bool interactive() const override { return true; }

  std::string read_answer(const Prompt& prompt) override {
    std::cout.flush();
    g_result = LineResult{};
    const std::string text = readline_prompt(prompt_text(prompt), colour_);
    rl_callback_handler_install(text.c_str(), on_line);
    while (!g_result.done) {
      if (acquire::stop_request().load()) {
        rl_callback_handler_remove();
        std::cout << "\n";
        throw InputError("interrupted at prompt '" + prompt.id + "'", "",
                         "run the wizard again on the same capture to continue");
      }
      fd_set read_set;
      FD_ZERO(&read_set);
      FD_SET(STDIN_FILENO, &read_set);
      timeval timeout{0, 100000};
      const int ready = ::select(STDIN_FILENO + 1, &read_set, nullptr, nullptr, &timeout);
      if (ready < 0 && errno != EINTR) {
        rl_callback_handler_remove();
        throw IoError("cannot read the terminal", "prompt '" + prompt.id + "'");
      }
      if (ready > 0) rl_callback_read_char();
    }
    if (g_result.end_of_input) {
      std::cout << "\n";
      throw InputError("prompt '" + prompt.id + "': end of input (Ctrl-D)", "",
                       "run the wizard again on the same capture to continue");
    }
    return g_result.line;
  }

 private:
  std::string history_file_;
  bool colour_;
};

}  // namespace

std::unique_ptr<Terminal> make_readline_terminal(const std::string& history_file) {
  return std::make_unique<ReadlineTerminal>(history_file);
}

}  // namespace drivecal::wizard
