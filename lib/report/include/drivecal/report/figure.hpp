#pragma once
// A small plotting layer over PLplot (docs/report.md): a figure is a vertical stack of panels,
// each with its own axes (linear or logarithmic), series (lines, dashed lines, points, optional
// error bars), vertical markers and a legend. PLplot draws every axis, tick, grid, label and
// legend; this layer only lays the panels out and hands PLplot the data.
//
// Data rules: a point with a non-finite coordinate (or a non-positive one on a logarithmic axis)
// is not drawn and breaks a line, so NaN separates strokes of one series. A panel without any
// drawable point shows its no_data_text instead of axes with data.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace drivecal::report {

// The fixed palette (Tableau 10 and two greys). rgb() gives the exact colour a series is drawn
// in, so a reader (or a test) can find it in the image.
enum class Colour {
  black,
  blue,
  orange,
  green,
  red,
  purple,
  brown,
  pink,
  grey,
  olive,
  cyan,
  light_grey,
};

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
};
Rgb rgb(Colour colour) noexcept;

enum class SeriesStyle {
  line,             // solid line through the drawable points
  dashed,           // dashed line
  points,           // a symbol at each drawable point, no line
  line_and_points,  // both
};

// Symbols of the point styles (Unicode glyphs drawn by the cairo driver).
enum class Symbol { dot, circle, filled_circle, plus, cross, triangle, square, diamond };

struct Series {
  std::vector<double> x;
  std::vector<double> y;
  // Optional symmetric error bars, y ± y_error (one standard deviation); empty: none; else the
  // size of y. Non-finite or negative entries draw no bar.
  std::vector<double> y_error;
  std::string label;  // legend entry; empty: not in the legend
  SeriesStyle style = SeriesStyle::line;
  Colour colour = Colour::blue;
  Symbol symbol = Symbol::filled_circle;  // for the point styles
  double line_width = 2.0;                // PLplot pen width (about pixels for pngcairo)
  double symbol_scale = 0.6;              // glyph height relative to the text height
};

// A vertical line across the panel at x, with its label written along it (e.g. a bandwidth or a
// mode frequency). Markers outside the panel's x range are not drawn.
struct Marker {
  double x = 0.0;
  std::string label;  // empty: the line alone
  Colour colour = Colour::grey;
  bool dashed = true;
};

struct Range {
  double min = 0.0;
  double max = 1.0;
};

enum class LegendPosition { top_right, top_left, bottom_right, bottom_left };

// Where marker labels start: below the panel's top edge (reading upwards, ending there) or
// above its bottom edge.
enum class MarkerLabels { top, bottom };

struct Panel {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  // Absent: from the drawable data (padded by 5 % of the span; on a log axis in decades).
  std::optional<Range> x_range;
  std::optional<Range> y_range;
  std::vector<Series> series;
  std::vector<Marker> markers;
  MarkerLabels marker_labels = MarkerLabels::top;
  bool legend = true;  // a legend of the labelled series (if any)
  LegendPosition legend_position = LegendPosition::top_right;
  double relative_height = 1.0;  // share of the figure's height, > 0
  std::string no_data_text = "no data";

  // True if at least one point of a series can be drawn on the panel's axes.
  bool has_data() const;
};

struct Figure {
  std::string title;          // page title above the panels; empty: none
  std::vector<Panel> panels;  // top to bottom, at least one
};

// Limits of write_png's page size, pixels.
inline constexpr int kMinPageSizePx = 100;
inline constexpr int kMaxPageSizePx = 10000;

// Writes the figure as a PNG of width_px × height_px pixels (PLplot, device pngcairo). The file is
// written under a temporary name in the same directory and renamed when complete, so a reader
// never sees half a plot. Thread-safe (PLplot itself is not: calls are serialised); prints
// nothing.
// Throws InputError naming the field for an invalid figure (no panels, x/y sizes differ, bad
// range, relative_height ≤ 0) or page size, and IoError naming the path when the directory does
// not exist or is not writable, when PLplot reports an error, or when the written file is
// missing or empty.
void write_png(const Figure& figure, const std::filesystem::path& path, int width_px = 1200,
               int height_px = 900);

}  // namespace drivecal::report
