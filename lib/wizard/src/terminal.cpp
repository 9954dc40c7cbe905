#include "drivecal/wizard/terminal.hpp"

#include <algorithm>
#include <cctype>
#include <iostream>

#include "drivecal/acquire/capture_job.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::string join(const std::vector<std::string>& v, const char* separator) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? separator : "") + v[i];
  return s;
}

// The choice `answer` names (exactly or as a unique prefix, ignoring case), or an error text.
std::optional<std::string> match_choice(const std::vector<std::string>& choices,
                                        const std::string& answer, std::string& problem) {
  const std::string a = lower(answer);
  std::vector<std::string> hits;
  for (const auto& c : choices) {
    if (lower(c) == a) return c;
    if (lower(c).rfind(a, 0) == 0) hits.push_back(c);
  }
  if (hits.size() == 1) return hits.front();
  problem = hits.empty() ? "'" + answer + "' is not one of " + join(choices, ", ")
                         : "'" + answer + "' could be " + join(hits, " or ");
  return std::nullopt;
}

std::string colour(bool on, const char* code, const std::string& s) {
  return on ? std::string("\033[") + code + "m" + s + "\033[0m" : s;
}

}  // namespace

std::string prompt_text(const Prompt& prompt) {
  std::string text = prompt.question;
  if (!prompt.choices.empty()) text += " [" + join(prompt.choices, "/") + "]";
  if (prompt.default_answer) {
    text += prompt.default_answer->empty() ? " (default: none)"
                                           : " (default " + *prompt.default_answer + ")";
  }
  return text + ": ";
}

std::string ask(Terminal& terminal, const Prompt& prompt, const AnswerCheck& check) {
  const Style style{terminal.colour()};
  for (int attempt = 0;; ++attempt) {
    // Ctrl-C since the last prompt (e.g. during the fit) ends the wizard here.
    if (acquire::stop_request().load()) {
      throw InputError("interrupted before prompt '" + prompt.id + "'", "",
                       "run the wizard again on the same capture to continue");
    }
    std::string answer = trimmed(terminal.read_answer(prompt));
    std::string problem;
    if (answer.empty()) {
      if (prompt.default_answer) {
        answer = *prompt.default_answer;
      } else {
        problem = "an answer is needed";
      }
    }
    if (problem.empty() && !prompt.choices.empty()) {
      if (auto choice = match_choice(prompt.choices, answer, problem)) answer = *choice;
    }
    if (problem.empty() && check) problem = check(answer);
    if (problem.empty()) return answer;
    if (!terminal.interactive()) {
      throw InputError("prompt '" + prompt.id + "': " + problem, "",
                       "correct the answer to '" + prompt.id + "' in the answers file");
    }
    terminal.out() << style.bad("  " + problem) << "\n";
    if (attempt > 100) {
      throw InputError("prompt '" + prompt.id + "': no valid answer", "");
    }
  }
}

bool confirm(Terminal& terminal, const std::string& id, const std::string& question,
             bool default_yes) {
  const std::string answer =
      ask(terminal, Prompt{id, question, std::string(default_yes ? "yes" : "no"), {"yes", "no"}});
  return answer == "yes";
}

StreamTerminal::StreamTerminal(std::istream& in, std::ostream& out, bool colour, bool echo)
    : in_(in), out_(out), colour_(colour), echo_(echo) {}

std::string StreamTerminal::read_answer(const Prompt& prompt) {
  out_ << Style{colour_}.bold(prompt_text(prompt)) << std::flush;
  std::string line;
  if (!std::getline(in_, line)) {
    out_ << "\n";
    throw InputError("prompt '" + prompt.id + "': end of input", "",
                     "answer every prompt, or give --answers FILE / --yes");
  }
  if (echo_) out_ << line << "\n";
  return line;
}

AnswersTerminal::AnswersTerminal(std::optional<Answers> answers, bool accept_defaults,
                                 std::ostream& out, bool colour)
    : answers_(std::move(answers)), accept_defaults_(accept_defaults), out_(out), colour_(colour) {}

std::string AnswersTerminal::read_answer(const Prompt& prompt) {
  std::optional<std::string> answer;
  std::string from;
  if (answers_) {
    answer = answers_->next(prompt.id);
    if (answer) from = answers_->source() + ":" + std::to_string(answers_->line_of(prompt.id));
  }
  if (!answer && accept_defaults_ && prompt.default_answer) {
    answer = "";
    from = "--yes";
  }
  if (!answer) {
    std::string where = answers_ ? answers_->source() : std::string("--yes");
    throw InputError(
        "prompt '" + prompt.id + "' (" + prompt.question + ") has no answer", where,
        prompt.default_answer
            ? "add '" + prompt.id + " = ...' to the answers file, or give --yes for the default"
            : "add '" + prompt.id + " = ...' to the answers file (this prompt has no default)");
  }
  const std::string shown =
      answer->empty() ? (prompt.default_answer ? *prompt.default_answer : "") : *answer;
  out_ << Style{colour_}.bold(prompt_text(prompt)) << shown << "   [" << prompt.id << ", " << from
       << "]\n";
  return *answer;
}

std::vector<std::string> AnswersTerminal::unused_answers() const {
  return answers_ ? answers_->unused() : std::vector<std::string>{};
}

std::string Style::bold(const std::string& s) const { return colour(on, "1", s); }
std::string Style::good(const std::string& s) const { return colour(on, "32", s); }
std::string Style::bad(const std::string& s) const { return colour(on, "31", s); }
std::string Style::warn(const std::string& s) const { return colour(on, "33", s); }
std::string Style::step(const std::string& s) const { return colour(on, "1;36", s); }

}  // namespace drivecal::wizard
