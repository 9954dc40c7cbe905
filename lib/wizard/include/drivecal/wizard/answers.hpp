#pragma once
// The answers file of `drivecal wizard --answers FILE` (docs/wizard.md, "Answers file"): one
// `prompt-id = value` per line, so that a script answers every prompt of the wizard.
//
//   # commission X only, at the simulated machine
//   identify.axes = X
//   datasheet.X.kt = 1.2
//   sweep.X.start = yes
//   monitor.process = "pocket.h5"
//
// Blank lines and lines whose first non-blank character is '#' are ignored. The id is 1-128
// characters of [A-Za-z0-9_.-]; the value is the rest of the line, trimmed, or a double-quoted
// string (\" and \\ escapes) to keep spaces or '#'. An empty value takes the prompt's default.
// An id given on several lines answers the prompt's successive askings in order (e.g. "redo" then
// "accept"); the last value is used again once all were used.

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace drivecal::wizard {

class Answers {
 public:
  // Largest answers file accepted (it is a few lines of text).
  static constexpr std::size_t kMaxBytes = 1 << 20;
  static constexpr std::size_t kMaxIdLength = 128;

  Answers() = default;

  // Parses the text; InputError "SOURCE:LINE: ..." naming the line (and the id where known).
  static Answers parse(std::string_view text, const std::string& source);
  // Reads and parses a file; IoError if it cannot be read.
  static Answers read_file(const std::string& path);

  // The next answer to prompt `id` (see above); nullopt when the file does not answer it.
  std::optional<std::string> next(const std::string& id);
  bool has(const std::string& id) const { return entries_.count(id) > 0; }
  // The line of the first answer to `id` (0 if none), for messages.
  int line_of(const std::string& id) const;
  // Ids of the file that no prompt asked for (typing mistakes), in file order.
  std::vector<std::string> unused() const;
  const std::string& source() const noexcept { return source_; }
  std::size_t size() const noexcept { return entries_.size(); }

  // Whether `id` is a well-formed prompt id.
  static bool is_valid_id(std::string_view id) noexcept;

 private:
  struct Entry {
    std::vector<std::string> values;
    int first_line = 0;
    std::size_t used = 0;
  };
  std::string source_;
  std::map<std::string, Entry> entries_;
  std::vector<std::string> order_;
};

}  // namespace drivecal::wizard
