#include "drivecal/wizard/answers.hpp"

#include <fstream>
#include <sstream>

#include "drivecal/core/error.hpp"

namespace drivecal::wizard {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && is_blank(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_blank(s.back())) s.remove_suffix(1);
  return s;
}

}  // namespace

bool Answers::is_valid_id(std::string_view id) noexcept {
  if (id.empty() || id.size() > kMaxIdLength) return false;
  for (const char c : id) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-';
    if (!ok) return false;
  }
  return true;
}

Answers Answers::parse(std::string_view text, const std::string& source) {
  if (text.size() > kMaxBytes) {
    throw InputError("the answers file is larger than " + std::to_string(kMaxBytes) + " bytes",
                     source, "an answers file holds one short line per prompt");
  }
  Answers answers;
  answers.source_ = source;
  int line_number = 0;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    const std::string_view raw = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_number;
    const std::string where = source + ":" + std::to_string(line_number);
    if (raw.find('\0') != std::string_view::npos) {
      throw InputError("the line holds a NUL character", where, "an answers file is plain text");
    }
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') {
      if (end == text.size()) break;
      continue;
    }
    const std::size_t equals = line.find('=');
    if (equals == std::string_view::npos) {
      throw InputError("expected 'prompt-id = value', found no '='", where,
                       "write one answer per line, e.g. 'sweep.X.start = yes'");
    }
    const std::string id(trim(line.substr(0, equals)));
    if (id.empty()) throw InputError("the prompt id before '=' is empty", where);
    if (!is_valid_id(id)) {
      throw InputError("prompt id '" + id + "' is not 1-128 characters of [A-Za-z0-9_.-]", where,
                       "the prompt ids are listed in docs/wizard.md");
    }
    std::string_view rest = trim(line.substr(equals + 1));
    std::string value;
    if (!rest.empty() && rest.front() == '"') {
      std::size_t k = 1;
      bool closed = false;
      for (; k < rest.size(); ++k) {
        const char c = rest[k];
        if (c == '\\') {
          if (k + 1 >= rest.size() || (rest[k + 1] != '"' && rest[k + 1] != '\\')) {
            throw InputError("answer to '" + id + "': only \\\" and \\\\ may follow a backslash",
                             where);
          }
          value += rest[++k];
        } else if (c == '"') {
          closed = true;
          break;
        } else {
          value += c;
        }
      }
      if (!closed) {
        throw InputError("answer to '" + id + "': the quoted value is not closed", where,
                         "end it with '\"' on the same line");
      }
      const std::string_view after = trim(rest.substr(k + 1));
      if (!after.empty() && after.front() != '#') {
        throw InputError("answer to '" + id + "': text after the closing quote", where);
      }
    } else {
      value = std::string(rest);
    }
    auto [it, inserted] = answers.entries_.try_emplace(id);
    if (inserted) {
      it->second.first_line = line_number;
      answers.order_.push_back(id);
    }
    it->second.values.push_back(std::move(value));
    if (end == text.size()) break;
  }
  return answers;
}

Answers Answers::read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot be read", path, "give the answers file's path to --answers");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

std::optional<std::string> Answers::next(const std::string& id) {
  const auto it = entries_.find(id);
  if (it == entries_.end()) return std::nullopt;
  Entry& e = it->second;
  const std::size_t k = std::min(e.used, e.values.size() - 1);
  ++e.used;
  return e.values[k];
}

int Answers::line_of(const std::string& id) const {
  const auto it = entries_.find(id);
  return it == entries_.end() ? 0 : it->second.first_line;
}

std::vector<std::string> Answers::unused() const {
  std::vector<std::string> ids;
  for (const auto& id : order_) {
    if (entries_.at(id).used == 0) ids.push_back(id);
  }
  return ids;
}

}  // namespace drivecal::wizard
