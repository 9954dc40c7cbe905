// Parser of the ISO subset (docs/nc-programs.md). One pass over the text, line by line: a
// tokenizer turns a line into address words, then the modal state resolves them into a Block.
// Every error names FILE:LINE:COLUMN, what was found and what was expected.

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "drivecal/core/error.hpp"
#include "drivecal/nc/program.hpp"
#include "geometry.hpp"

namespace drivecal::nc {
namespace {

constexpr std::size_t kMaxNumberChars = 24;  // sign, digits and point of one number
constexpr int kMaxIntegerDigits = 9;         // G, M, N, T values (leading zeros not counted)
constexpr std::string_view kLetters = "NGMXYZIJKRFST";
constexpr double kMinArcRadius_mm = 1.0e-6;

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_ascii_letter(char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }
char to_upper(char c) { return (c >= 'a' && c <= 'z') ? static_cast<char>(c - 'a' + 'A') : c; }

// Printable form of a piece of the source for messages.
std::string printable(std::string_view text) {
  std::string out;
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\x%02X", u);
      out += buffer;
    }
  }
  return out;
}

std::string format_mm(double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4f", value);
  return buffer;
}

struct Word {
  char letter = 0;      // upper case
  double value = 0.0;   // numeric value
  long integer = 0;     // value for G, M, N, T
  std::size_t pos = 0;  // 0-based position of the letter in the line
  std::string text;     // letter and number as written, for messages
};

struct Line {
  std::vector<Word> words;
  bool program_line = false;  // a '%NAME' begin or end line
  std::string program_name;
  std::size_t percent_pos = 0;
  bool block_end = false;  // '*' seen
};

class LineParser {
 public:
  LineParser(std::string_view text, int line_number, const std::string& source)
      : text_(text), line_number_(line_number), source_(source) {}

  [[noreturn]] void fail(std::size_t pos, std::string what, std::string hint = {}) const {
    throw InputError(std::move(what),
                     source_ + ":" + std::to_string(line_number_) + ":" + std::to_string(pos + 1),
                     std::move(hint));
  }

  std::string found_at(std::size_t pos) const {
    if (pos >= text_.size()) return "the end of the line";
    // Appended rather than "'" + … + "'": GCC 12 at -O3 warns a false -Wrestrict on the latter.
    std::string quoted(1, '\'');
    quoted += printable(text_.substr(pos, 1));
    quoted += '\'';
    return quoted;
  }

  Line tokenize() const {
    Line line;
    std::size_t pos = 0;
    const std::size_t n = text_.size();
    while (pos < n) {
      const char c = text_[pos];
      if (is_space(c)) {
        ++pos;
      } else if (c == '(') {
        pos = skip_comment(pos);
      } else if (c == ';') {
        break;
      } else if (c == '*') {
        line.block_end = true;
        ++pos;
        check_rest_after_block_end(pos);
        break;
      } else if (c == '%') {
        read_program_name(line, pos);
      } else if (is_ascii_letter(c)) {
        line.words.push_back(read_word(pos));
      } else {
        fail(pos, "unexpected " + found_at(pos) +
                      ", expected an address letter (N G M X Y Z I J K R F S T), a comment or '*'");
      }
    }
    return line;
  }

 private:
  std::size_t skip_comment(std::size_t pos) const {
    const std::size_t close = text_.find(')', pos + 1);
    if (close == std::string_view::npos) {
      fail(pos, "comment opened with '(' is not closed, expected ')' before the end of the line");
    }
    return close + 1;
  }

  void check_rest_after_block_end(std::size_t pos) const {
    while (pos < text_.size()) {
      const char c = text_[pos];
      if (is_space(c)) {
        ++pos;
      } else if (c == '(') {
        pos = skip_comment(pos);
      } else if (c == ';') {
        return;
      } else {
        fail(pos, "expected the end of the block after '*', found " + found_at(pos));
      }
    }
  }

  void read_program_name(Line& line, std::size_t& pos) const {
    if (line.program_line) fail(pos, "second '%' in one line, expected one program name");
    for (const Word& w : line.words) {
      if (w.letter != 'N') {
        fail(pos, "found '%' after '" + w.text +
                      "', expected the program name at the start of the line (after an optional "
                      "N number)");
      }
    }
    line.program_line = true;
    line.percent_pos = pos;
    ++pos;
    const std::size_t start = pos;
    while (pos < text_.size() && (is_ascii_letter(text_[pos]) || is_digit(text_[pos]) ||
                                  text_[pos] == '_' || text_[pos] == '-' || text_[pos] == '.')) {
      ++pos;
    }
    if (pos == start) fail(pos, "expected a program name after '%', found " + found_at(pos));
    line.program_name = std::string(text_.substr(start, pos - start));
  }

  Word read_word(std::size_t& pos) const {
    Word word;
    word.pos = pos;
    word.letter = to_upper(text_[pos]);
    if (kLetters.find(word.letter) == std::string_view::npos) {
      fail(pos, "unknown address letter " + found_at(pos) +
                    ", expected one of N G M X Y Z I J K R F S T");
    }
    ++pos;
    while (pos < text_.size() && (text_[pos] == ' ' || text_[pos] == '\t')) ++pos;
    const std::size_t start = pos;
    bool has_sign = false;
    if (pos < text_.size() && (text_[pos] == '+' || text_[pos] == '-')) {
      has_sign = true;
      ++pos;
    }
    std::size_t digits = 0;
    while (pos < text_.size() && is_digit(text_[pos]) && pos - start <= kMaxNumberChars) {
      ++pos;
      ++digits;
    }
    bool has_point = false;
    if (pos < text_.size() && text_[pos] == '.') {
      has_point = true;
      ++pos;
      while (pos < text_.size() && is_digit(text_[pos]) && pos - start <= kMaxNumberChars) {
        ++pos;
        ++digits;
      }
    }
    const std::string letter(1, word.letter);
    if (digits == 0) {
      fail(start, "expected a number after '" + letter + "', found " + found_at(start));
    }
    if (pos - start > kMaxNumberChars) {
      fail(start, "number after '" + letter + "' is too long, expected at most " +
                      std::to_string(kMaxNumberChars) + " characters");
    }
    const std::string_view number = text_.substr(start, pos - start);
    word.text = letter + std::string(number);
    const bool integer_letter =
        word.letter == 'G' || word.letter == 'M' || word.letter == 'N' || word.letter == 'T';
    if (integer_letter) {
      if (has_sign || has_point) {
        fail(start, "expected an unsigned integer after '" + letter + "', found '" +
                        printable(number) + "'");
      }
      std::size_t first = 0;
      while (first + 1 < number.size() && number[first] == '0') ++first;
      if (number.size() - first > static_cast<std::size_t>(kMaxIntegerDigits)) {
        fail(start, "number '" + printable(number) + "' after '" + letter +
                        "' is too large, expected at most " + std::to_string(kMaxIntegerDigits) +
                        " digits");
      }
      long value = 0;
      for (std::size_t i = first; i < number.size(); ++i) value = value * 10 + (number[i] - '0');
      word.integer = value;
      word.value = static_cast<double>(value);
    } else {
      std::string_view unsigned_part = number;
      if (!unsigned_part.empty() && unsigned_part.front() == '+') unsigned_part.remove_prefix(1);
      double value = 0.0;
      const auto result =
          std::from_chars(unsigned_part.data(), unsigned_part.data() + unsigned_part.size(), value,
                          std::chars_format::fixed);
      if (result.ec != std::errc() || result.ptr != unsigned_part.data() + unsigned_part.size() ||
          !std::isfinite(value)) {
        fail(start, "expected a number after '" + letter + "', found '" + printable(number) + "'");
      }
      word.value = value;
    }
    return word;
  }

  std::string_view text_;
  int line_number_;
  const std::string& source_;
};

// The modal state carried from block to block.
struct Modal {
  Motion motion = Motion::kNone;  // last G0/G1/G2/G3 (kNone before the first)
  bool incremental = false;       // G91
  std::optional<double> feed_mm_per_min;
  Eigen::Vector3d position_mm{0, 0, 0};
  std::optional<std::string> program_name;  // from the begin line
  int end_line = 0;                         // line of the '%NAME' end line, 0 before it
};

const char* motion_code(Motion motion) {
  switch (motion) {
    case Motion::kRapid:
      return "G0";
    case Motion::kLinear:
      return "G1";
    case Motion::kArcCw:
      return "G2";
    case Motion::kArcCcw:
      return "G3";
    case Motion::kDwell:
      return "G4";
    case Motion::kNone:
      break;
  }
  return "none";
}

class ProgramBuilder {
 public:
  ProgramBuilder(const std::string& source, const Eigen::Vector3d& start_mm) : source_(source) {
    modal_.position_mm = start_mm;
  }

  void add_line(std::string_view text, int line_number, std::vector<Block>& blocks) {
    LineParser parser(text, line_number, source_);
    const Line line = parser.tokenize();
    if (line.words.empty() && !line.program_line && !line.block_end) return;  // blank or comment
    if (modal_.end_line != 0) {
      parser.fail(first_pos(line), "block after the program end line " +
                                       std::to_string(modal_.end_line) + ", expected nothing");
    }
    if (blocks.size() >= kMaxBlocks) {
      parser.fail(0, "program has more than " + std::to_string(kMaxBlocks) +
                         " blocks, expected at most that many");
    }
    blocks.push_back(make_block(parser, line, line_number, blocks.empty()));
  }

 private:
  static std::size_t first_pos(const Line& line) {
    std::size_t pos = line.program_line ? line.percent_pos : std::string::npos;
    for (const Word& w : line.words) pos = std::min(pos, w.pos);
    return pos == std::string::npos ? 0 : pos;
  }

  Block make_block(const LineParser& parser, const Line& line, int line_number, bool first) {
    Block block;
    block.line = line_number;
    block.block_number = line_number - 1;
    block.start_mm = modal_.position_mm;
    block.end_mm = modal_.position_mm;
    block.centre_mm = modal_.position_mm;

    // Addresses of this block. Axis-like words may appear once; G and M may repeat.
    std::array<const Word*, 26> single{};
    std::vector<const Word*> g_words;
    std::vector<const Word*> m_words;
    for (std::size_t i = 0; i < line.words.size(); ++i) {
      const Word& w = line.words[i];
      if (w.letter == 'G') {
        g_words.push_back(&w);
        continue;
      }
      if (w.letter == 'M') {
        m_words.push_back(&w);
        continue;
      }
      if (w.letter == 'N' && i != 0) {
        parser.fail(w.pos, "found the block number '" + w.text + "' after '" +
                               line.words[i - 1].text + "', expected it at the start of the block");
      }
      const Word*& slot = single[static_cast<std::size_t>(w.letter - 'A')];
      if (slot != nullptr) {
        parser.fail(w.pos, "found '" + std::string(1, w.letter) + "' a second time ('" + w.text +
                               "' after '" + slot->text + "'), expected each address once");
      }
      slot = &w;
    }
    auto word = [&single](char letter) { return single[static_cast<std::size_t>(letter - 'A')]; };

    if (const Word* n = word('N')) {
      block.number = n->integer;
      block.block_number = n->integer;
    }

    if (line.program_line) return program_line(parser, line, g_words, block, first);

    // G codes, by group.
    const Word* motion_word = nullptr;
    const Word* dwell_word = nullptr;
    const Word* distance_word = nullptr;
    const Word* blank_word = nullptr;
    for (const Word* g : g_words) {
      const Word** group = nullptr;
      switch (g->integer) {
        case 0:
        case 1:
        case 2:
        case 3:
          group = &motion_word;
          break;
        case 4:
          group = &dwell_word;
          break;
        case 17:
        case 40:
        case 71:
        case 94:
          break;  // XY plane, no radius compensation, mm, feed per minute: the only modes
        case 18:
        case 19:
          parser.fail(g->pos, "found '" + g->text + "' (" + (g->integer == 18 ? "ZX" : "YZ") +
                                  " plane), expected G17: only arcs in the XY plane are supported");
        case 70:
          parser.fail(g->pos, "found 'G70' (inch), expected G71: only millimetres are supported");
        case 90:
        case 91:
          group = &distance_word;
          break;
        case 30:
        case 31:
          group = &blank_word;
          break;
        default:
          parser.fail(g->pos, "unknown G code '" + g->text +
                                  "', expected one of G0 G1 G2 G3 G4 G17 G30 G31 G40 G70 G71 G90 "
                                  "G91 G94");
      }
      if (group == nullptr) continue;
      if (*group != nullptr && (*group)->integer != g->integer) {
        parser.fail(g->pos, "found '" + g->text + "' in a block that already has '" +
                                (*group)->text + "', expected one G code of each group");
      }
      *group = g;
    }
    if (distance_word) modal_.incremental = distance_word->integer == 91;

    // M functions.
    const Word* spindle_word = nullptr;
    for (const Word* m : m_words) {
      switch (m->integer) {
        case 3:
        case 4:
        case 5:
          if (spindle_word != nullptr && spindle_word->integer != m->integer) {
            parser.fail(m->pos, "found '" + m->text + "' in a block that already has '" +
                                    spindle_word->text + "', expected one spindle function");
          }
          spindle_word = m;
          break;
        case 6:
          break;  // tool change: executes the T word of the block (a T word alone calls it too)
        case 2:
        case 30:
          block.end_of_program = true;
          break;
        default:
          parser.fail(m->pos,
                      "unknown M function '" + m->text + "', expected one of M2 M3 M4 M5 M6 M30");
      }
    }
    if (spindle_word) {
      block.spindle = spindle_word->integer == 3   ? SpindleCommand::kCw
                      : spindle_word->integer == 4 ? SpindleCommand::kCcw
                                                   : SpindleCommand::kStop;
    }
    if (const Word* t = word('T')) block.tool = static_cast<int>(t->integer);
    if (const Word* s = word('S')) {
      if (s->value < 0.0 || s->value > kMaxSpindle_rpm) {
        parser.fail(s->pos, "found spindle speed '" + s->text + "', expected 0 to " +
                                format_mm(kMaxSpindle_rpm) + " rpm");
      }
      block.spindle_rpm = s->value;
    }

    const Word* f = word('F');
    const std::array<const Word*, 3> axes{word('X'), word('Y'), word('Z')};
    const std::array<const Word*, 3> offsets{word('I'), word('J'), word('K')};
    const Word* r = word('R');
    const Word* first_axis = nullptr;
    for (const Word* w : {axes[0], axes[1], axes[2], offsets[0], offsets[1], offsets[2], r}) {
      if (w == nullptr) continue;
      if (std::abs(w->value) > kMaxCoordinate_mm) {
        parser.fail(w->pos, "found '" + w->text + "', expected a value within +-" +
                                format_mm(kMaxCoordinate_mm) + " mm");
      }
      if (first_axis == nullptr || w->pos < first_axis->pos) first_axis = w;
    }
    const bool has_axes = axes[0] || axes[1] || axes[2];
    const bool has_centre = offsets[0] || offsets[1] || offsets[2];

    if (dwell_word) {
      if (motion_word) {
        parser.fail(motion_word->pos, "found '" + motion_word->text +
                                          "' in a G4 dwell block, expected the dwell alone");
      }
      if (first_axis) {
        parser.fail(first_axis->pos, "found '" + first_axis->text +
                                         "' in a G4 dwell block, expected only F (seconds)");
      }
      if (!f) parser.fail(dwell_word->pos, "found G4 without F, expected the dwell time as F (s)");
      if (f->value < 0.0 || f->value > kMaxDwell_s) {
        parser.fail(f->pos, "found dwell time '" + f->text + "', expected 0 to " +
                                format_mm(kMaxDwell_s) + " s");
      }
      block.motion = Motion::kDwell;
      block.dwell_s = f->value;
      block.feed_mm_per_min = modal_.feed_mm_per_min.value_or(0.0);
      return block;
    }

    if (f) {
      if (f->value < 0.0) {
        parser.fail(f->pos,
                    "found negative feed '" + f->text + "', expected a positive feed in mm/min");
      }
      if (f->value == 0.0) {
        parser.fail(f->pos, "found feed '" + f->text + "', expected a positive feed in mm/min");
      }
      if (f->value > kMaxFeed_mm_per_min) {
        parser.fail(f->pos, "found feed '" + f->text + "', expected at most " +
                                format_mm(kMaxFeed_mm_per_min) + " mm/min");
      }
      modal_.feed_mm_per_min = f->value;
    }
    block.feed_mm_per_min = modal_.feed_mm_per_min.value_or(0.0);

    if (blank_word) {  // Heidenhain BLK FORM (G30 min / G31 max corner): no motion
      if (motion_word) {
        parser.fail(motion_word->pos, "found '" + motion_word->text + "' in a '" +
                                          blank_word->text +
                                          "' blank form block, expected no motion");
      }
      if (has_centre || r) {
        const Word* w = has_centre ? (offsets[0]   ? offsets[0]
                                      : offsets[1] ? offsets[1]
                                                   : offsets[2])
                                   : r;
        parser.fail(w->pos, "found '" + w->text + "' in a blank form block, expected X, Y, Z");
      }
      return block;
    }

    if (motion_word)
      modal_.motion = static_cast<Motion>(static_cast<int>(Motion::kRapid) +
                                          static_cast<int>(motion_word->integer));
    const bool arc = modal_.motion == Motion::kArcCw || modal_.motion == Motion::kArcCcw;
    if (!has_axes && !has_centre && !r) {
      if (motion_word && arc) {
        parser.fail(motion_word->pos, "found '" + motion_word->text +
                                          "' without I/J or R, expected the centre (I, J) or the "
                                          "radius (R) and the end point");
      }
      return block;  // modal settings only
    }
    if (modal_.motion == Motion::kNone) {
      parser.fail(first_axis->pos, "found '" + first_axis->text +
                                       "' without a motion, expected G0, G1, G2 or G3 on this or "
                                       "an earlier block");
    }
    if (!arc && (has_centre || r)) {
      const Word* w = has_centre ? (offsets[0]   ? offsets[0]
                                    : offsets[1] ? offsets[1]
                                                 : offsets[2])
                                 : r;
      parser.fail(w->pos, "found '" + w->text + "' with " + motion_code(modal_.motion) +
                              ", expected I, J, K, R only with G2 or G3");
    }
    const std::size_t motion_pos = motion_word ? motion_word->pos : first_axis->pos;
    if (modal_.motion != Motion::kRapid && !modal_.feed_mm_per_min) {
      parser.fail(motion_pos, std::string("found a ") + motion_code(modal_.motion) +
                                  " move without a feed, expected F (mm/min) on this or an "
                                  "earlier block");
    }

    Eigen::Vector3d end = modal_.position_mm;
    for (int i = 0; i < 3; ++i) {
      const Word* w = axes[static_cast<std::size_t>(i)];
      if (!w) continue;
      end[i] = modal_.incremental ? end[i] + w->value : w->value;
      if (std::abs(end[i]) > kMaxCoordinate_mm) {
        parser.fail(w->pos, "'" + w->text + "' moves to " + format_mm(end[i]) +
                                " mm, expected a position within +-" +
                                format_mm(kMaxCoordinate_mm) + " mm");
      }
    }
    block.motion = modal_.motion;
    block.end_mm = end;
    if (arc) block.centre_mm = arc_centre(parser, block, offsets, r, motion_pos);
    modal_.position_mm = end;
    return block;
  }

  Eigen::Vector3d arc_centre(const LineParser& parser, const Block& block,
                             const std::array<const Word*, 3>& offsets, const Word* r,
                             std::size_t motion_pos) const {
    const Eigen::Vector3d& start = block.start_mm;
    const Eigen::Vector3d& end = block.end_mm;
    const bool has_centre = offsets[0] || offsets[1] || offsets[2];
    const char* code = motion_code(block.motion);
    if (!has_centre && !r) {
      parser.fail(motion_pos,
                  std::string("found ") + code +
                      " without I/J or R, expected the centre (I, J) or the radius (R)");
    }
    if (has_centre && r) {
      parser.fail(r->pos, "found '" + r->text +
                              "' together with I/J, expected either the centre or the radius");
    }
    const double chord = (end.head<2>() - start.head<2>()).norm();
    if (has_centre) {
      Eigen::Vector3d centre = start;
      for (int i = 0; i < 3; ++i) {
        if (const Word* w = offsets[static_cast<std::size_t>(i)]) centre[i] += w->value;
      }
      const double r_start = (start.head<2>() - centre.head<2>()).norm();
      const double r_end = (end.head<2>() - centre.head<2>()).norm();
      const Word* w = offsets[0] ? offsets[0] : offsets[1] ? offsets[1] : offsets[2];
      if (r_start <= kMinArcRadius_mm) {
        parser.fail(w->pos, std::string("found a ") + code +
                                " arc of radius 0 (centre at the start point), expected I, J "
                                "pointing from the start to the centre");
      }
      const double tolerance = kArcRadiusTolerance_mm + kArcRadiusRelativeTolerance * r_start;
      if (std::abs(r_end - r_start) > tolerance) {
        parser.fail(w->pos, std::string("found an inconsistent ") + code + " arc: radius " +
                                format_mm(r_start) + " mm at the start, " + format_mm(r_end) +
                                " mm at the end, expected them equal within " +
                                format_mm(tolerance) + " mm");
      }
      return centre;
    }
    const double radius = r->value;
    if (std::abs(radius) <= kMinArcRadius_mm) {
      parser.fail(r->pos, "found '" + r->text + "', expected a non-zero radius");
    }
    if (chord <= detail::kFullCircleChord_mm) {
      parser.fail(r->pos, "found a full circle given by '" + r->text +
                              "' (end point = start point), expected I, J for a full circle");
    }
    const double half = 0.5 * chord;
    const double tolerance =
        kArcRadiusTolerance_mm + kArcRadiusRelativeTolerance * std::abs(radius);
    if (half > std::abs(radius) + tolerance) {
      parser.fail(r->pos, "found '" + r->text + "' for a chord of " + format_mm(chord) +
                              " mm, expected |R| >= " + format_mm(half) + " mm");
    }
    const double h = std::sqrt(std::max(0.0, radius * radius - half * half));
    const Eigen::Vector2d u = (end.head<2>() - start.head<2>()) / chord;
    const Eigen::Vector2d left(-u.y(), u.x());
    // R > 0: the short arc (<= 180 deg), whose centre lies left of the chord for G3, right for G2.
    double side = block.motion == Motion::kArcCcw ? 1.0 : -1.0;
    if (radius < 0.0) side = -side;
    const Eigen::Vector2d mid = 0.5 * (start.head<2>() + end.head<2>());
    const Eigen::Vector2d c = mid + side * h * left;
    return Eigen::Vector3d(c.x(), c.y(), start.z());
  }

  Block program_line(const LineParser& parser, const Line& line,
                     const std::vector<const Word*>& g_words, Block& block, bool first) {
    for (const Word& w : line.words) {
      if (w.letter == 'N' || w.letter == 'G') continue;
      parser.fail(w.pos, "found '" + w.text + "' after the program name, expected G71 or '*'");
    }
    for (const Word* g : g_words) {
      if (g->integer == 70) {
        parser.fail(g->pos, "found 'G70' (inch), expected G71: only millimetres are supported");
      }
      if (g->integer != 71) {
        parser.fail(g->pos, "found '" + g->text + "' after the program name, expected G71 or '*'");
      }
    }
    if (first) {
      modal_.program_name = line.program_name;
      return block;
    }
    if (modal_.program_name && *modal_.program_name != line.program_name) {
      parser.fail(line.percent_pos + 1, "found end line of program '" + line.program_name +
                                            "', expected '" + *modal_.program_name +
                                            "' as on the begin line");
    }
    modal_.end_line = block.line;
    block.end_of_program = true;
    return block;
  }

  const std::string& source_;
  Modal modal_;
};

}  // namespace

Program parse_program(std::string_view text, const std::string& source_name,
                      const Eigen::Vector3d& start_mm) {
  if (text.size() > kMaxProgramBytes) {
    throw InputError("program has " + std::to_string(text.size()) + " bytes, expected at most " +
                         std::to_string(kMaxProgramBytes),
                     source_name + ":1:1");
  }
  if (!start_mm.allFinite() || start_mm.cwiseAbs().maxCoeff() > kMaxCoordinate_mm) {
    throw InputError("start position is not finite or beyond +-1e6 mm", source_name,
                     "pass the axis position before the program");
  }
  Program program;
  program.source_name = source_name;
  ProgramBuilder builder(source_name, start_mm);
  std::size_t begin = 0;
  int line_number = 0;
  while (begin < text.size()) {
    ++line_number;
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    if (line.size() > kMaxLineBytes) {
      throw InputError("line has " + std::to_string(line.size()) +
                           " characters, expected at most " + std::to_string(kMaxLineBytes),
                       source_name + ":" + std::to_string(line_number) + ":" +
                           std::to_string(kMaxLineBytes + 1));
    }
    builder.add_line(line, line_number, program.blocks);
    begin = end + 1;
  }
  return program;
}

}  // namespace drivecal::nc
