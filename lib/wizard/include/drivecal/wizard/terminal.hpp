#pragma once
// How the wizard talks to the person commissioning the machine (docs/wizard.md): every question
// is a Prompt with an id; a Terminal shows text and answers prompts. Three terminals:
//   ReadlineTerminal  a person at a terminal: GNU readline line editing and history, colours
//   StreamTerminal    a person or a pipe on plain streams (stdin not a terminal): no colours
//   AnswersTerminal   --answers FILE and/or --yes: no person; a prompt it cannot answer is an
//                     InputError naming the prompt id
// ask() validates the answer: a terminal with a person asks again, the others fail naming the id.

#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "drivecal/wizard/answers.hpp"

namespace drivecal::wizard {

struct Prompt {
  std::string id;        // answers-file key, e.g. "sweep.X.start" (docs/wizard.md lists them)
  std::string question;  // shown to the person, without the default
  // What an empty answer (Enter, --yes) means; nullopt: an answer is required.
  std::optional<std::string> default_answer;
  // Allowed answers (case-insensitive; a unique prefix is enough); empty: free text.
  std::vector<std::string> choices;
};

class Terminal {
 public:
  virtual ~Terminal() = default;
  // Where the wizard writes (the terminal, or stdout).
  virtual std::ostream& out() = 0;
  // Whether ANSI colours may be used (a terminal, not a pipe).
  virtual bool colour() const = 0;
  // Whether a person answers (an invalid answer is then asked again).
  virtual bool interactive() const = 0;
  // One raw answer, trimmed; "" takes the default. Throws InputError naming the prompt id when
  // there is no answer (end of input, or an answers file without it and no --yes). Ctrl-C at a
  // prompt sets acquire::stop_request() and throws InputError.
  virtual std::string read_answer(const Prompt& prompt) = 0;
};

// Checks an answer (already matched to a choice); returns an empty string when it is valid, else
// the reason shown to the person.
using AnswerCheck = std::function<std::string(const std::string& answer)>;

// Asks until the answer is valid: the default for an empty answer, a choice for a prefix, then
// `check`. Non-interactive terminals throw InputError "prompt 'ID': ..." for an invalid answer.
// After a Ctrl-C (acquire::stop_request() set) it throws InputError instead of asking.
std::string ask(Terminal& terminal, const Prompt& prompt, const AnswerCheck& check = {});

// A yes/no question; `id` answers "yes"/"no" (or y/n).
bool confirm(Terminal& terminal, const std::string& id, const std::string& question,
             bool default_yes);

// Plain streams: the question and its default on `out`, one line from `in`.
class StreamTerminal : public Terminal {
 public:
  StreamTerminal(std::istream& in, std::ostream& out, bool colour = false, bool echo = false);
  std::ostream& out() override { return out_; }
  bool colour() const override { return colour_; }
  bool interactive() const override { return true; }
  std::string read_answer(const Prompt& prompt) override;

 private:
  std::istream& in_;
  std::ostream& out_;
  bool colour_;
  bool echo_;  // write the answer after the question (input that is not echoed, e.g. a pipe)
};

// Answers from a file and/or the defaults (--yes); every question and its answer is printed, so
// that the output reads like an interactive session.
class AnswersTerminal : public Terminal {
 public:
  AnswersTerminal(std::optional<Answers> answers, bool accept_defaults, std::ostream& out,
                  bool colour = false);
  std::ostream& out() override { return out_; }
  bool colour() const override { return colour_; }
  bool interactive() const override { return false; }
  std::string read_answer(const Prompt& prompt) override;
  // Ids of the answers file no prompt asked for.
  std::vector<std::string> unused_answers() const;

 private:
  std::optional<Answers> answers_;
  bool accept_defaults_;
  std::ostream& out_;
  bool colour_;
};

// GNU readline on the process's terminal (stdin/stdout): line editing, history of this session
// (and of `history_file` if given), Ctrl-C ends the prompt (see Terminal::read_answer).
std::unique_ptr<Terminal> make_readline_terminal(const std::string& history_file = {});

// The text of a prompt as shown: "question [choices] (default): ".
std::string prompt_text(const Prompt& prompt);

// ANSI styling that is empty when the terminal has no colours.
struct Style {
  bool on = false;
  std::string bold(const std::string& s) const;
  std::string good(const std::string& s) const;  // green
  std::string bad(const std::string& s) const;   // red
  std::string warn(const std::string& s) const;  // yellow
  std::string step(const std::string& s) const;  // bold cyan
};

}  // namespace drivecal::wizard
