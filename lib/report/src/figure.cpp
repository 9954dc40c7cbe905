#include "drivecal/report/figure.hpp"

#include <fcntl.h>
#include <plplot/plplot.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <string>
#include <system_error>
#include <utility>

#include "drivecal/core/error.hpp"

namespace drivecal::report {
namespace {

// --- palette --------------------------------------------------------------------------------
// cmap0 layout: 0 background (white), 1 frame and text (black), 2 grid, then the Colour values.
constexpr int kBackgroundIndex = 0;
constexpr int kFrameIndex = 1;
constexpr int kGridIndex = 2;
constexpr int kFirstColourIndex = 3;
constexpr std::array<Rgb, 12> kPalette = {{
    {0, 0, 0},        // black
    {31, 119, 180},   // blue
    {255, 127, 14},   // orange
    {44, 160, 44},    // green
    {214, 39, 40},    // red
    {148, 103, 189},  // purple
    {140, 86, 75},    // brown
    {227, 119, 194},  // pink
    {127, 127, 127},  // grey
    {188, 189, 34},   // olive
    {23, 190, 207},   // cyan
    {199, 199, 199},  // light grey
}};
constexpr Rgb kGridRgb = {226, 226, 226};

int colour_index(Colour colour) { return kFirstColourIndex + static_cast<int>(colour); }

// --- layout (in text heights) ---------------------------------------------------------------
constexpr double kTextHeightFraction = 0.019;  // of the smaller page dimension (4:3 adjusted)
constexpr double kTitleBand = 2.8;             // page title band
constexpr double kPanelTop = 2.0;              // panel title above the viewport
constexpr double kPanelBottomWithLabel = 3.9;  // tick labels and the x label
constexpr double kPanelBottomBare = 2.2;       // tick labels only
constexpr double kPanelLeft = 8.0;             // horizontal tick labels and the y label
constexpr double kPanelRight = 2.0;
constexpr double kYLabelDisplacement = 6.0;
constexpr double kXLabelDisplacement = 2.9;
constexpr double kTitleDisplacement = 0.8;
constexpr double kPadFraction = 0.05;  // auto range padding, of the span
constexpr double kLegendTextScale = 0.8;
constexpr double kMarkerLabelScale = 0.75;
constexpr double kPageTitleScale = 1.2;
constexpr double kMarkerLabelOffset = 1.05;  // label centre from its line, label heights
constexpr double kLogLabelWidth = 3.2;       // a decade label "10^-3" along an x axis, text heights
constexpr double kLogLabelHeight = 2.4;      // ... along a y axis (with its superscript)
constexpr double kLinearLabelWidth = 6.0;    // room per tick label of a linear x axis
constexpr double kLinearLabelHeight = 1.7;   // ... of a linear y axis
constexpr int kMaxLinearTicks = 8;
constexpr int kMaxTickDigits = 6;
constexpr const char* kDevice = "pngcairo";  // plplot-driver-cairo
constexpr int kSolidStyle = 1;
constexpr int kDashedStyle = 3;  // PLplot's long dashes, long gaps

// --- PLplot error hooks -----------------------------------------------------------------------
// PLplot keeps global state and is not thread-safe: every figure is drawn under this mutex, and
// the handlers report into the session that holds it.
std::mutex& plplot_mutex() {
  static std::mutex mutex;
  return mutex;
}

struct HookContext {
  std::string abort_messages;
};
HookContext* g_hook_context = nullptr;  // guarded by plplot_mutex()

// plexit() would print and call exit(): inside a session it unwinds to write_png instead.
struct PlplotExit {
  std::string message;
};

int on_plplot_exit(const char* message) {
  if (g_hook_context != nullptr) throw PlplotExit{message != nullptr ? message : ""};
  return 1;  // outside write_png: PLplot's own behaviour
}

void on_plplot_abort(const char* message) {
  if (g_hook_context == nullptr || message == nullptr) return;
  if (!g_hook_context->abort_messages.empty()) g_hook_context->abort_messages += "; ";
  g_hook_context->abort_messages += message;
}

// One PLplot stream for one figure: created fresh, always ended (plend1), also when drawing
// throws.
class Stream {
 public:
  Stream() {
    plmkstrm(&stream_);
    if (stream_ < 0) throw PlplotExit{"no free PLplot stream"};
  }
  Stream(const Stream&) = delete;
  Stream& operator=(const Stream&) = delete;
  ~Stream() {
    if (ended_) return;
    try {
      plsstrm(stream_);
      plend1();
    } catch (...) {  // a plexit inside plend1: nothing more to do
    }
  }

  void open(const std::string& file_name, int width_px, int height_px) {
    plsstrm(stream_);
    plsError(&error_code_, error_message_.data());  // plabort writes here, not to stderr
    plsdev(kDevice);
    plsfnam(file_name.c_str());
    plspage(0.0, 0.0, width_px, height_px, 0, 0);
    plscmap0n(kFirstColourIndex + static_cast<int>(kPalette.size()));
    plscol0(kBackgroundIndex, 255, 255, 255);
    plscol0(kFrameIndex, 0, 0, 0);
    plscol0(kGridIndex, kGridRgb.r, kGridRgb.g, kGridRgb.b);
    for (std::size_t i = 0; i < kPalette.size(); ++i) {
      plscol0(kFirstColourIndex + static_cast<int>(i), kPalette[i].r, kPalette[i].g, kPalette[i].b);
    }
    plinit();
  }
  // Ends the stream now, which writes the PNG.
  void finish() {
    ended_ = true;
    plsstrm(stream_);
    plend1();
  }
  bool failed() const { return error_code_ != 0; }
  std::string message() const { return std::string(error_message_.data()); }

 private:
  PLINT stream_ = -1;
  bool ended_ = false;
  PLINT error_code_ = 0;
  std::array<char, 4096> error_message_{};
};

// --- data -------------------------------------------------------------------------------------
bool drawable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }
double to_world(double v, bool log) { return log ? std::log10(v) : v; }

// PLplot's text escape character is '#': a literal one is written "##".
std::string escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    out += c;
    if (c == '#') out += '#';
  }
  return out;
}

const char* glyph(Symbol symbol) {
  switch (symbol) {
    case Symbol::dot:
      return "•";
    case Symbol::circle:
      return "○";
    case Symbol::filled_circle:
      return "●";
    case Symbol::plus:
      return "+";
    case Symbol::cross:
      return "×";
    case Symbol::triangle:
      return "▲";
    case Symbol::square:
      return "■";
    case Symbol::diamond:
      return "◆";
  }
  return "•";
}

bool has_line(SeriesStyle s) {
  return s == SeriesStyle::line || s == SeriesStyle::dashed || s == SeriesStyle::line_and_points;
}
bool has_points(SeriesStyle s) {
  return s == SeriesStyle::points || s == SeriesStyle::line_and_points;
}

struct WorldRange {
  double lo = 0.0, hi = 1.0;
};

struct Extent {
  double lo = INFINITY, hi = -INFINITY;
  void add(double v) {
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi); }
};

WorldRange padded(const Extent& e, bool log) {
  if (log) {
    // A margin in decades; whole decades if the range would hold no decade tick to label.
    const double margin = kPadFraction * std::max(e.hi - e.lo, 0.2);
    const WorldRange r{e.lo - margin, e.hi + margin};
    if (std::floor(r.hi) >= r.lo) return r;
    return {std::floor(e.lo), std::floor(e.lo) + 1.0};
  }
  const double span = e.hi - e.lo;
  if (span > 0.0) return {e.lo - kPadFraction * span, e.hi + kPadFraction * span};
  const double pad = e.lo != 0.0 ? 0.1 * std::abs(e.lo) : 1.0;
  return {e.lo - pad, e.hi + pad};
}

WorldRange axis_range(const Panel& panel, bool x_axis) {
  const bool log = x_axis ? panel.log_x : panel.log_y;
  const std::optional<Range>& given = x_axis ? panel.x_range : panel.y_range;
  if (given) return {to_world(given->min, log), to_world(given->max, log)};
  Extent e;
  for (const Series& s : panel.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!drawable(s.x[i], panel.log_x) || !drawable(s.y[i], panel.log_y)) continue;
      if (x_axis) {
        e.add(to_world(s.x[i], log));
        continue;
      }
      e.add(to_world(s.y[i], log));
      if (i < s.y_error.size() && std::isfinite(s.y_error[i]) && s.y_error[i] > 0.0) {
        const double up = s.y[i] + s.y_error[i];
        const double down = s.y[i] - s.y_error[i];
        if (drawable(up, log)) e.add(to_world(up, log));
        if (drawable(down, log)) e.add(to_world(down, log));
      }
    }
  }
  if (e.empty()) return {0.0, 1.0};
  return padded(e, log);
}

// --- validation -------------------------------------------------------------------------------
void check_range(const std::optional<Range>& range, bool log, const std::string& field) {
  if (!range) return;
  if (!std::isfinite(range->min) || !std::isfinite(range->max) || !(range->min < range->max)) {
    throw InputError("must be finite with min < max", field);
  }
  if (log && !(range->min > 0.0)) {
    throw InputError("must be positive on a logarithmic axis", field);
  }
}

void validate(const Figure& figure, int width_px, int height_px) {
  if (width_px < kMinPageSizePx || width_px > kMaxPageSizePx || height_px < kMinPageSizePx ||
      height_px > kMaxPageSizePx) {
    throw InputError("page size must be within [" + std::to_string(kMinPageSizePx) + ", " +
                         std::to_string(kMaxPageSizePx) + "] pixels",
                     "write_png: " + std::to_string(width_px) + "x" + std::to_string(height_px));
  }
  if (figure.panels.empty()) throw InputError("a figure needs at least one panel", "Figure.panels");
  for (std::size_t p = 0; p < figure.panels.size(); ++p) {
    const Panel& panel = figure.panels[p];
    const std::string where = "Figure.panels[" + std::to_string(p) + "]";
    if (!(panel.relative_height > 0.0) || !std::isfinite(panel.relative_height)) {
      throw InputError("must be positive and finite", where + ".relative_height");
    }
    check_range(panel.x_range, panel.log_x, where + ".x_range");
    check_range(panel.y_range, panel.log_y, where + ".y_range");
    for (std::size_t k = 0; k < panel.series.size(); ++k) {
      const Series& s = panel.series[k];
      const std::string sw = where + ".series[" + std::to_string(k) + "]";
      if (s.x.size() != s.y.size()) {
        throw InputError(
            "x has " + std::to_string(s.x.size()) + " values, y " + std::to_string(s.y.size()),
            sw + ".y");
      }
      if (!s.y_error.empty() && s.y_error.size() != s.y.size()) {
        throw InputError("must be empty or the size of y", sw + ".y_error");
      }
      if (!(s.line_width > 0.0) || !std::isfinite(s.line_width)) {
        throw InputError("must be positive and finite", sw + ".line_width");
      }
      if (!(s.symbol_scale > 0.0) || !std::isfinite(s.symbol_scale)) {
        throw InputError("must be positive and finite", sw + ".symbol_scale");
      }
    }
  }
}

// --- drawing ----------------------------------------------------------------------------------
struct Viewport {
  double x0, x1, y0, y1;  // normalised page coordinates
};

struct Page {
  double text_x = 0.0;  // one text height as a fraction of the page width
  double text_y = 0.0;  // ... of the page height
};

bool inside(double v, const WorldRange& r) {
  const double tol = 1e-9 * std::max(1.0, std::abs(r.hi - r.lo));
  return v >= std::min(r.lo, r.hi) - tol && v <= std::max(r.lo, r.hi) + tol;
}

void draw_series(const Series& s, const Panel& panel, const WorldRange& xr, const WorldRange& yr,
                 double text_mm) {
  const int n = static_cast<int>(s.x.size());
  plcol0(colour_index(s.colour));
  plwidth(s.line_width);
  if (has_line(s.style)) {
    pllsty(s.style == SeriesStyle::dashed ? kDashedStyle : kSolidStyle);
    std::vector<PLFLT> xs, ys;
    const auto flush = [&] {
      if (xs.size() >= 2) {
        plline(static_cast<PLINT>(xs.size()), xs.data(), ys.data());
      } else if (xs.size() == 1 && inside(xs[0], xr) && inside(ys[0], yr)) {
        plstring(1, xs.data(), ys.data(), glyph(Symbol::dot));  // an isolated point
      }
      xs.clear();
      ys.clear();
    };
    for (int i = 0; i < n; ++i) {
      if (!drawable(s.x[i], panel.log_x) || !drawable(s.y[i], panel.log_y)) {
        flush();
        continue;
      }
      xs.push_back(to_world(s.x[i], panel.log_x));
      ys.push_back(to_world(s.y[i], panel.log_y));
    }
    flush();
    pllsty(kSolidStyle);
  }
  if (!s.y_error.empty()) {
    std::vector<PLFLT> xs, lo, hi;
    for (int i = 0; i < n; ++i) {
      const double e = s.y_error[i];
      if (!drawable(s.x[i], panel.log_x) || !drawable(s.y[i], panel.log_y) || !std::isfinite(e) ||
          e <= 0.0) {
        continue;
      }
      const double down = s.y[i] - e;
      xs.push_back(to_world(s.x[i], panel.log_x));
      lo.push_back(drawable(down, panel.log_y) ? to_world(down, panel.log_y)
                                               : std::min(yr.lo, yr.hi));
      hi.push_back(to_world(s.y[i] + e, panel.log_y));
    }
    if (!xs.empty()) {
      plwidth(std::max(1.0, 0.6 * s.line_width));
      plerry(static_cast<PLINT>(xs.size()), xs.data(), lo.data(), hi.data());
      plwidth(s.line_width);
    }
  }
  if (has_points(s.style)) {
    std::vector<PLFLT> xs, ys;
    for (int i = 0; i < n; ++i) {
      if (!drawable(s.x[i], panel.log_x) || !drawable(s.y[i], panel.log_y)) continue;
      const double wx = to_world(s.x[i], panel.log_x);
      const double wy = to_world(s.y[i], panel.log_y);
      if (!inside(wx, xr) || !inside(wy, yr)) continue;  // text is not clipped: filter here
      xs.push_back(wx);
      ys.push_back(wy);
    }
    if (!xs.empty()) {
      plschr(text_mm, s.symbol_scale);
      plstring(static_cast<PLINT>(xs.size()), xs.data(), ys.data(), glyph(s.symbol));
      plschr(text_mm, 1.0);
    }
  }
}

// Geometry of the viewport being drawn, in mm.
struct PanelGeometry {
  double text_mm = 0.0;  // text height
  double width_mm = 0.0;
  double height_mm = 0.0;
};

// Rough width of a UTF-8 string in mm at a text height (PLplot 5.15 exports no string-length
// query): DejaVu Sans averages about 0.7 text heights per glyph (measured on titles).
constexpr double kGlyphWidthPerHeight = 0.72;
double text_width_mm(const std::string& text, double height_mm) {
  std::size_t glyphs = 0;
  for (unsigned char c : text) {
    if ((c & 0xC0) != 0x80) ++glyphs;  // count code points, not bytes
  }
  return kGlyphWidthPerHeight * height_mm * static_cast<double>(glyphs);
}

// A text scale at most `scale` whose text fits into `available_mm`.
double fitting_scale(const std::string& text, double text_mm, double scale, double available_mm) {
  const double width = text_width_mm(text, text_mm * scale);
  return width > available_mm && width > 0.0 ? scale * available_mm / width : scale;
}

void draw_markers(const Panel& panel, const WorldRange& xr, const WorldRange& yr,
                  const PanelGeometry& g) {
  // Labels are columns of text beside their line, from the top down (or the bottom up); a label
  // that would overlap a placed one goes to the other side of its line, else beyond the labels
  // already placed there.
  struct Column {
    double centre_mm, low_mm, high_mm;  // across and along the line, from the viewport corner
  };
  std::vector<Column> placed;
  const double label_mm = g.text_mm * kMarkerLabelScale;
  const double x_per_mm = (xr.hi - xr.lo) / g.width_mm;
  const double y_per_mm = (yr.hi - yr.lo) / g.height_mm;
  const bool at_top = panel.marker_labels == MarkerLabels::top;
  const double margin_mm = 0.03 * g.height_mm;
  const auto overlaps = [&](const Column& a, const Column& b) {
    return std::abs(a.centre_mm - b.centre_mm) < 1.15 * label_mm && a.low_mm < b.high_mm &&
           b.low_mm < a.high_mm;
  };
  const auto free = [&](const Column& c) {
    return std::none_of(placed.begin(), placed.end(),
                        [&](const Column& p) { return overlaps(c, p); });
  };
  for (const Marker& m : panel.markers) {
    if (!drawable(m.x, panel.log_x)) continue;
    const double wx = to_world(m.x, panel.log_x);
    if (!inside(wx, xr)) continue;
    plcol0(colour_index(m.colour));
    plwidth(1.5);
    pllsty(m.dashed ? kDashedStyle : kSolidStyle);
    pljoin(wx, yr.lo, wx, yr.hi);
    pllsty(kSolidStyle);
    if (m.label.empty()) continue;
    const double x_mm = (wx - xr.lo) / x_per_mm;
    const double length_mm = text_width_mm(m.label, label_mm);
    const auto column_at = [&](double centre, double start) {
      return at_top ? Column{centre, start - length_mm, start}
                    : Column{centre, start, start + length_mm};
    };
    const double start = at_top ? g.height_mm - margin_mm : margin_mm;
    Column column = column_at(x_mm - kMarkerLabelOffset * label_mm, start);
    if (!free(column)) {
      const Column right = column_at(x_mm + kMarkerLabelOffset * label_mm, start);
      if (free(right)) {
        column = right;
      } else {
        double next = start;  // beyond every label in the way on the left
        for (const Column& p : placed) {
          if (std::abs(p.centre_mm - column.centre_mm) < 1.15 * label_mm) {
            next =
                at_top ? std::min(next, p.low_mm - label_mm) : std::max(next, p.high_mm + label_mm);
          }
        }
        column = column_at(column.centre_mm, next);
      }
    }
    placed.push_back(column);
    plschr(g.text_mm, kMarkerLabelScale);
    // Text written upwards: justification 1 ends it at the reference point, 0 starts it there.
    plptex(xr.lo + column.centre_mm * x_per_mm,
           yr.lo + (at_top ? column.high_mm : column.low_mm) * y_per_mm, 0.0, 1.0,
           at_top ? 1.0 : 0.0, escape(m.label).c_str());
    plschr(g.text_mm, 1.0);
  }
}

PLINT legend_position(LegendPosition p) {
  switch (p) {
    case LegendPosition::top_right:
      return PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
    case LegendPosition::top_left:
      return PL_POSITION_TOP | PL_POSITION_LEFT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
    case LegendPosition::bottom_right:
      return PL_POSITION_BOTTOM | PL_POSITION_RIGHT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
    case LegendPosition::bottom_left:
      return PL_POSITION_BOTTOM | PL_POSITION_LEFT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
  }
  return PL_POSITION_TOP | PL_POSITION_RIGHT | PL_POSITION_INSIDE | PL_POSITION_VIEWPORT;
}

void draw_legend(const Panel& panel) {
  std::vector<const Series*> entries;
  for (const Series& s : panel.series) {
    if (!s.label.empty()) entries.push_back(&s);
  }
  if (!panel.legend || entries.empty()) return;
  const std::size_t n = entries.size();
  std::vector<PLINT> opt(n), text_colours(n), line_colours(n), line_styles(n), symbol_colours(n),
      symbol_numbers(n, 1), box_colours(n, 0), box_patterns(n, 0);
  std::vector<PLFLT> line_widths(n), symbol_scales(n), box_scales(n, 0.0), box_widths(n, 0.0);
  std::vector<std::string> texts(n);
  std::vector<const char*> text_ptrs(n), symbol_ptrs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Series& s = *entries[i];
    opt[i] =
        (has_line(s.style) ? PL_LEGEND_LINE : 0) | (has_points(s.style) ? PL_LEGEND_SYMBOL : 0);
    text_colours[i] = kFrameIndex;
    line_colours[i] = colour_index(s.colour);
    line_styles[i] = s.style == SeriesStyle::dashed ? kDashedStyle : kSolidStyle;
    line_widths[i] = s.line_width;
    symbol_colours[i] = colour_index(s.colour);
    symbol_scales[i] = s.symbol_scale;
    texts[i] = escape(s.label);
    text_ptrs[i] = texts[i].c_str();
    symbol_ptrs[i] = glyph(s.symbol);
  }
  PLFLT width = 0.0, height = 0.0;
  plcol0(kFrameIndex);
  plwidth(1.0);
  pllegend(&width, &height, PL_LEGEND_BACKGROUND | PL_LEGEND_BOUNDING_BOX,
           legend_position(panel.legend_position), 0.01, 0.02, 0.06, kBackgroundIndex, kFrameIndex,
           kSolidStyle, 0, 0, static_cast<PLINT>(n), opt.data(), 0.8, kLegendTextScale, 1.9, 0.0,
           text_colours.data(), text_ptrs.data(), box_colours.data(), box_patterns.data(),
           box_scales.data(), box_widths.data(), line_colours.data(), line_styles.data(),
           line_widths.data(), symbol_colours.data(), symbol_scales.data(), symbol_numbers.data(),
           symbol_ptrs.data());
}

void draw_labels(const Panel& panel, const PanelGeometry& g) {
  plcol0(kFrameIndex);
  if (!panel.title.empty()) {
    const double scale = fitting_scale(panel.title, g.text_mm, 1.0, g.width_mm);
    plschr(g.text_mm, scale);
    plmtex("t", kTitleDisplacement / scale, 0.5, 0.5, escape(panel.title).c_str());
    plschr(g.text_mm, 1.0);
  }
  if (!panel.x_label.empty()) {
    plmtex("b", kXLabelDisplacement, 0.5, 0.5, escape(panel.x_label).c_str());
  }
  if (!panel.y_label.empty()) {
    plmtex("l", kYLabelDisplacement, 0.5, 0.5, escape(panel.y_label).c_str());
  }
}

// Decades between labelled ticks of a log axis (PLplot ticks every decade) so that the labels do
// not overlap: each needs `label_mm` along the axis.
int log_label_step(const WorldRange& r, double axis_mm, double label_mm) {
  const double decades = std::abs(r.hi - r.lo);
  const double per_decade_mm = axis_mm / std::max(decades, 1e-9);
  return per_decade_mm >= label_mm ? 1 : static_cast<int>(std::ceil(label_mm / per_decade_mm));
}

// Major tick interval of a linear axis: the smallest 1-2-5 step that leaves at least `label_mm`
// between labels (PLplot's own choice looks at the range only, not at the panel's size).
double linear_tick(const WorldRange& r, double axis_mm, double label_mm) {
  const double span = std::abs(r.hi - r.lo);
  const int max_ticks = std::clamp(static_cast<int>(axis_mm / label_mm), 2, kMaxLinearTicks);
  if (!(span > 0.0)) return 0.0;
  const double raw = span / max_ticks;
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * decade >= raw) return m * decade;
  }
  return 10.0 * decade;
}

// PLplot's custom tick labels (plslabelfunc, option "o"): on a log axis `value` is the decade's
// exponent; only every step-th decade is labelled, as PLplot's own "10^n".
struct LogLabelSteps {
  int x = 1, y = 1;
};
void log_label(PLINT axis, PLFLT value, char* label, PLINT length, PLPointer data) {
  const auto* steps = static_cast<const LogLabelSteps*>(data);
  const int step = axis == PL_X_AXIS ? steps->x : steps->y;
  const int exponent = static_cast<int>(std::lround(value));
  if (exponent % step != 0) {
    label[0] = '\0';
    return;
  }
  std::snprintf(label, static_cast<std::size_t>(length), "10#u%d#d", exponent);
}

void draw_panel(const Panel& panel, const Viewport& vp, double text_mm, double page_width_mm,
                double page_height_mm) {
  plvpor(vp.x0, vp.x1, vp.y0, vp.y1);
  const PanelGeometry g{text_mm, (vp.x1 - vp.x0) * page_width_mm, (vp.y1 - vp.y0) * page_height_mm};
  if (!panel.has_data()) {
    plwind(0.0, 1.0, 0.0, 1.0);
    plcol0(kFrameIndex);
    plwidth(1.0);
    plbox("bc", 0.0, 0, "bc", 0.0, 0);
    plptex(0.5, 0.5, 1.0, 0.0, 0.5, escape(panel.no_data_text).c_str());
    draw_labels(panel, g);
    return;
  }
  const WorldRange xr = axis_range(panel, true);
  const WorldRange yr = axis_range(panel, false);
  plwind(xr.lo, xr.hi, yr.lo, yr.hi);
  const std::string xlog = panel.log_x ? "l" : "";
  const std::string ylog = panel.log_y ? "l" : "";
  LogLabelSteps steps;
  if (panel.log_x) steps.x = log_label_step(xr, g.width_mm, kLogLabelWidth * text_mm);
  if (panel.log_y) steps.y = log_label_step(yr, g.height_mm, kLogLabelHeight * text_mm);
  const double xtick = panel.log_x ? 0.0 : linear_tick(xr, g.width_mm, kLinearLabelWidth * text_mm);
  const double ytick =
      panel.log_y ? 0.0 : linear_tick(yr, g.height_mm, kLinearLabelHeight * text_mm);
  // Minor ticks (and, on log axes, minor grid lines) only where each decade has room for them.
  const bool x_minor = !panel.log_x || steps.x == 1;
  const bool y_minor = !panel.log_y || steps.y == 1;
  const std::string x_grid = std::string("g") + (panel.log_x && x_minor ? "h" : "") + xlog;
  const std::string y_grid = std::string("g") + (panel.log_y && y_minor ? "h" : "") + ylog;
  plcol0(kGridIndex);
  plwidth(1.0);
  plbox(x_grid.c_str(), xtick, 0, y_grid.c_str(), ytick, 0);
  for (const Series& s : panel.series) draw_series(s, panel, xr, yr, text_mm);
  draw_markers(panel, xr, yr, g);
  plcol0(kFrameIndex);
  plwidth(1.0);
  pllsty(kSolidStyle);
  const std::string x_box =
      std::string("bcnt") + (x_minor ? "s" : "") + xlog + (steps.x > 1 ? "o" : "");
  const std::string y_box =
      std::string("bcntv") + (y_minor ? "s" : "") + ylog + (steps.y > 1 ? "o" : "");
  plslabelfunc(&log_label, &steps);
  plbox(x_box.c_str(), xtick, 0, y_box.c_str(), ytick, 0);
  plslabelfunc(nullptr, nullptr);
  draw_labels(panel, g);
  draw_legend(panel);
}

void draw_figure(const Figure& figure) {
  pladv(0);
  plvpor(0.0, 1.0, 0.0, 1.0);
  PLFLT sx0 = 0, sx1 = 0, sy0 = 0, sy1 = 0;
  plgspa(&sx0, &sx1, &sy0, &sy1);  // the page in mm
  const double width_mm = sx1 - sx0;
  const double height_mm = sy1 - sy0;
  const double text_mm = kTextHeightFraction * std::min(height_mm, 0.75 * width_mm);
  plschr(text_mm, 1.0);
  // Plain decimal tick labels up to this many digits before PLplot switches to a separate
  // "(x10^n)" exponent label, which would collide with the axis label of a short panel.
  plsxax(kMaxTickDigits, 0);
  plsyax(kMaxTickDigits, 0);
  const Page page{text_mm / width_mm, text_mm / height_mm};

  double top = 1.0;
  if (!figure.title.empty()) {
    const double band = kTitleBand * page.text_y;
    plvpor(0.0, 1.0, 1.0 - band, 1.0);
    plwind(0.0, 1.0, 0.0, 1.0);
    plcol0(kFrameIndex);
    plschr(text_mm, fitting_scale(figure.title, text_mm, kPageTitleScale, 0.98 * width_mm));
    plptex(0.5, 0.45, 1.0, 0.0, 0.5, escape(figure.title).c_str());
    plschr(text_mm, 1.0);
    top -= band;
  }
  double total = 0.0;
  for (const Panel& p : figure.panels) total += p.relative_height;
  double slot_top = top;
  for (const Panel& panel : figure.panels) {
    const double slot = top * panel.relative_height / total;
    const double bottom_margin =
        (panel.x_label.empty() ? kPanelBottomBare : kPanelBottomWithLabel) * page.text_y;
    const double top_margin = (panel.title.empty() ? 0.8 : kPanelTop) * page.text_y;
    Viewport vp{kPanelLeft * page.text_x, 1.0 - kPanelRight * page.text_x,
                slot_top - slot + bottom_margin, slot_top - top_margin};
    if (vp.y1 - vp.y0 < 0.01) vp.y0 = vp.y1 - 0.01;  // a very crowded page: keep a sliver
    draw_panel(panel, vp, text_mm, width_mm, height_mm);
    slot_top -= slot;
  }
}

// Whether PLplot has the cairo PNG device (plplot-driver-cairo). Without it plinit would ask for
// a device on stdin. Call under plplot_mutex().
bool png_device_available() {
  static const bool available = [] {
    constexpr int kMaxDevices = 256;
    std::array<const char*, kMaxDevices> menus{}, names{};
    const char** menu_ptr = menus.data();
    const char** name_ptr = names.data();
    int n = kMaxDevices;
    plgDevs(&menu_ptr, &name_ptr, &n);
    for (int i = 0; i < n && i < kMaxDevices; ++i) {
      if (names[i] != nullptr && std::strcmp(names[i], kDevice) == 0) return true;
    }
    return false;
  }();
  return available;
}

std::filesystem::path temporary_path(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name = "." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + "_" +
                     std::to_string(counter++);
  // PLplot treats '%' in a file name as a family pattern: keep it out of the name it sees.
  std::replace(name.begin(), name.end(), '%', '_');
  return path.parent_path() / name;
}

void remove_quietly(const std::filesystem::path& p) {
  std::error_code ec;
  std::filesystem::remove(p, ec);
}

}  // namespace

Rgb rgb(Colour colour) noexcept { return kPalette[static_cast<std::size_t>(colour)]; }

bool Panel::has_data() const {
  for (const Series& s : series) {
    const std::size_t n = std::min(s.x.size(), s.y.size());
    for (std::size_t i = 0; i < n; ++i) {
      if (drawable(s.x[i], log_x) && drawable(s.y[i], log_y)) return true;
    }
  }
  return false;
}

void write_png(const Figure& figure, const std::filesystem::path& path, int width_px,
               int height_px) {
  validate(figure, width_px, height_px);
  const std::string where = path.string();
  if (path.filename().empty()) {
    throw IoError("not a file name", where, "give the PNG's file name, not a directory");
  }
  const std::filesystem::path directory =
      path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path();
  std::error_code ec;
  if (!std::filesystem::is_directory(directory, ec)) {
    throw IoError("cannot write the plot: directory " + directory.string() + " does not exist",
                  where, "create the directory first");
  }
  if (std::filesystem::is_directory(path, ec)) {
    throw IoError("cannot write the plot: the path is a directory", where);
  }
  const std::filesystem::path temp = temporary_path(path);
  // Check that the directory takes a new file before PLplot tries (it would print and exit).
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0) {
    throw IoError("cannot write the plot: " + std::string(std::strerror(errno)), where,
                  "check that " + directory.string() + " is writable");
  }
  ::close(fd);

  std::string failure;
  {
    const std::lock_guard<std::mutex> lock(plplot_mutex());
    if (!png_device_available()) {
      remove_quietly(temp);
      throw IoError("PLplot has no pngcairo device", where, "install Debian's plplot-driver-cairo");
    }
    HookContext context;
    g_hook_context = &context;
    plsexit(&on_plplot_exit);
    plsabort(&on_plplot_abort);
    try {
      Stream stream;
      stream.open(temp.string(), width_px, height_px);
      draw_figure(figure);
      stream.finish();
      if (stream.failed()) failure = stream.message();
    } catch (const PlplotExit& e) {
      failure = e.message;
    } catch (...) {
      g_hook_context = nullptr;
      remove_quietly(temp);
      throw;
    }
    if (failure.empty() && !context.abort_messages.empty()) failure = context.abort_messages;
    g_hook_context = nullptr;
  }
  if (!failure.empty()) {
    remove_quietly(temp);
    while (!failure.empty() && (failure.back() == '\n' || failure.front() == '\n')) {
      if (failure.back() == '\n') failure.pop_back();
      if (!failure.empty() && failure.front() == '\n') failure.erase(failure.begin());
    }
    throw IoError("PLplot failed: " + failure, where);
  }
  const auto size = std::filesystem::file_size(temp, ec);
  if (ec || size == 0) {
    remove_quietly(temp);
    throw IoError("PLplot wrote no image", where, "check free space in " + directory.string());
  }
  std::filesystem::rename(temp, path, ec);
  if (ec) {
    remove_quietly(temp);
    throw IoError("cannot write the plot: " + ec.message(), where);
  }
}

}  // namespace drivecal::report
