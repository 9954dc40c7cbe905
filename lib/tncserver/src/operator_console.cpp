#include "drivecal/tncserver/operator_console.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"
#include "drivecal/core/number_text.hpp"
#include "drivecal/sim/cutting_job.hpp"
#include "log.hpp"

namespace drivecal::tncserver {
namespace {

std::vector<std::string> split_words(std::string_view line) {
  std::vector<std::string> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) words.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

double parse_double(const std::string& text, const std::string& key) {
  const std::optional<double> v = parse_finite_number(text);
  if (!v) throw InputError("'" + text + "' is not a number", key);
  return *v;
}

bool parse_flag(const std::string& text, const std::string& key) {
  if (text == "1" || text == "true" || text == "yes") return true;
  if (text == "0" || text == "false" || text == "no") return false;
  throw InputError("'" + text + "' is not 0 or 1", key);
}

std::string number(double v, const char* fmt = "%.4g") {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, fmt, v);
  return buffer;
}

std::string message_of(const Error& e) {
  if (e.where().empty()) return e.what_part();
  return e.where() + ": " + e.what_part();
}

std::string_view mode_name(lsv2::ExecutionState m) {
  switch (m) {
    case lsv2::ExecutionState::kManual:
      return "manual";
    case lsv2::ExecutionState::kMdi:
      return "mdi";
    case lsv2::ExecutionState::kPassReferences:
      return "references";
    case lsv2::ExecutionState::kSingleStep:
      return "single_step";
    case lsv2::ExecutionState::kAutomatic:
      return "automatic";
    case lsv2::ExecutionState::kUndefined:
      break;
  }
  return "undefined";
}

}  // namespace

std::string OperatorConsole::execute(std::string_view line, bool& quit) {
  quit = false;
  const std::string_view text = trim(line);
  const std::vector<std::string> words = split_words(text);
  if (words.empty())
    return "error empty command (expected select, start, stop, hammer, panel, status, job, event, "
           "quit)";
  const std::string& verb = words.front();
  try {
    if (verb == "select") {
      if (words.size() < 2) return "error select needs a path, e.g. select TNC:\\nc_prog\\DEMO.I";
      return select(trim(text.substr(verb.size())));
    }
    if (verb == "start") {
      control_.machine().cycle_start();
      log_line(LogLevel::kInfo, "operator: cycle start");
      return "ok started";
    }
    if (verb == "stop") {
      control_.machine().cycle_stop();
      log_line(LogLevel::kInfo, "operator: cycle stop");
      return "ok stopped";
    }
    if (verb == "hammer") return hammer(words);
    if (verb == "panel") return panel(words);
    if (verb == "status") return status();
    if (verb == "job") return job(trim(text.substr(verb.size())));
    if (verb == "event") return event(words);
    if (verb == "quit") {
      quit = true;
      return "ok bye";
    }
    return "error unknown command '" + verb +
           "' (expected select, start, stop, hammer, panel, status, job, event, quit)";
  } catch (const Error& e) {
    return "error " + message_of(e);
  } catch (const std::exception& e) {
    return std::string("error ") + e.what();
  }
}

std::string OperatorConsole::select(std::string_view path_text) {
  FileSystem& fs = control_.files();
  const auto path = fs.resolve(path_text, FileSystem::kRoot);
  if (!path) return "error '" + std::string(path_text) + "' is not a TNC path";
  std::string text;
  if (Refusal r = fs.read_file(*path, text)) {
    return "error " + *path + ": " +
           (*r == lsv2::StatusCode::kNoFile ? "no such file" : "not a file");
  }
  const std::string stored = fs.stored_path(*path).value_or(*path);
  const std::size_t blocks = control_.machine().select_program(stored, text);
  log_line(LogLevel::kInfo, "operator: selected " + stored);
  return "ok selected " + stored + " blocks=" + std::to_string(blocks);
}

std::string OperatorConsole::hammer(const std::vector<std::string>& words) {
  if (words.size() < 2) return "error hammer needs an axis (X, Y or Z)";
  HammerRequest request;
  const std::string& axis = words[1];
  if (axis == "X" || axis == "x") {
    request.axis = 0;
  } else if (axis == "Y" || axis == "y") {
    request.axis = 1;
  } else if (axis == "Z" || axis == "z") {
    request.axis = 2;
  } else {
    return "error unknown axis '" + axis + "' (expected X, Y or Z)";
  }
  for (std::size_t i = 2; i < words.size(); ++i) {
    const std::size_t eq = words[i].find('=');
    if (eq == std::string::npos) return "error expected key=value, found '" + words[i] + "'";
    const std::string key = words[i].substr(0, eq);
    const std::string value = words[i].substr(eq + 1);
    if (key == "count") {
      const double c = parse_double(value, key);
      if (c != std::floor(c) || c < 1 || c > 1000) return "error count must be 1..1000";
      request.count = static_cast<int>(c);
    } else if (key == "interval_s") {
      request.interval_s = parse_double(value, key);
    } else if (key == "peak_N") {
      request.peak_force_N = parse_double(value, key);
    } else if (key == "double") {
      request.double_hit = parse_flag(value, key);
    } else if (key == "overload") {
      request.overload = parse_flag(value, key);
    } else {
      return "error unknown hammer option '" + key +
             "' (expected count, interval_s, peak_N, double, overload)";
    }
  }
  const int hits = control_.machine().swing_hammer(request);
  log_line(LogLevel::kInfo, "operator: hammer " + axis + " hits=" + std::to_string(hits));
  return "ok hammer hits=" + std::to_string(hits);
}

std::string OperatorConsole::panel(const std::vector<std::string>& words) {
  OverrideFractions panel = control_.machine().snapshot().panel;
  for (std::size_t i = 1; i < words.size(); ++i) {
    const std::size_t eq = words[i].find('=');
    if (eq == std::string::npos) return "error expected key=value, found '" + words[i] + "'";
    const std::string key = words[i].substr(0, eq);
    const double v = parse_double(words[i].substr(eq + 1), key);
    if (key == "feed") {
      panel.feed = v;
    } else if (key == "spindle") {
      panel.spindle = v;
    } else if (key == "rapid") {
      panel.rapid = v;
    } else {
      return "error unknown panel option '" + key + "' (expected feed, spindle, rapid)";
    }
  }
  control_.machine().set_panel_overrides(panel);
  return "ok panel";
}

std::string OperatorConsole::job(std::string_view argument) {
  if (argument.empty()) return "ok job " + control_.machine().job_status();
  if (argument == "clear") {
    control_.machine().clear_job();
    log_line(LogLevel::kInfo, "operator: job cleared");
    return "ok job cleared";
  }
  sim::CuttingJob job;
  if (argument.substr(0, 5) == "file ") {
    job = sim::read_cutting_job(std::string(trim(argument.substr(5))));
  } else if (argument.front() == '{') {
    job = sim::cutting_job_from_json(parse_json(std::string(argument), "job"), "job",
                                     std::filesystem::current_path());
  } else {
    return "error job expects a JSON object, 'file <path>' or 'clear'";
  }
  control_.machine().set_up_job(job);
  log_line(LogLevel::kInfo, "operator: job set up (" + job.material.name + ")");
  return "ok job tools=" + std::to_string(job.tools.tools.size()) +
         " events=" + std::to_string(job.events.size());
}

std::string OperatorConsole::event(const std::vector<std::string>& words) {
  if (words.size() < 2) return "error event needs a type (tooth_breakage, tip_loss, chatter)";
  nlohmann::json object = {{"type", words[1]}};
  for (std::size_t i = 2; i < words.size(); ++i) {
    const std::size_t eq = words[i].find('=');
    if (eq == std::string::npos) return "error expected key=value, found '" + words[i] + "'";
    const std::string key = words[i].substr(0, eq);
    const double v = parse_double(words[i].substr(eq + 1), key);
    if (key == "tooth" || key == "block" || key == "end_block") {
      if (v != std::floor(v)) return "error " + key + " must be a whole number";
      object[key] = static_cast<long long>(v);
    } else {
      object[key] = v;
    }
  }
  const sim::CuttingEvent e = sim::cutting_event_from_json(object, "event");
  control_.machine().add_cutting_event(e);
  log_line(LogLevel::kInfo, "operator: event " + words[1]);
  return "ok event " + words[1];
}

std::string OperatorConsole::status() {
  const ControlSnapshot s = control_.machine().snapshot();
  return "ok state=" + std::string(to_string(s.state)) +
         " block=" + std::to_string(s.block_number) + " t_s=" + number(s.t_s, "%.4f") +
         " program=" + (s.program_path.empty() ? std::string("-") : s.program_path) +
         " hits_pending=" + std::to_string(s.hammer_hits_pending) +
         " feed_override=" + number(s.overrides.feed) +
         " spindle_override=" + number(s.overrides.spindle) +
         " rapid_override=" + number(s.overrides.rapid) +
         " mode=" + std::string(mode_name(s.execution_mode)) +
         " errors=" + std::to_string(s.errors.size());
}

}  // namespace drivecal::tncserver
