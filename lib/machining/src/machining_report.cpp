#include "drivecal/machining/machining_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <system_error>

#include "drivecal/core/error.hpp"
#include "drivecal/report/figure.hpp"

namespace drivecal::machining {
namespace {

using report::Colour;
using report::Figure;
using report::Marker;
using report::Panel;
using report::Series;

// Plots get at most about this many points per series: longer series are reduced to the
// minimum and maximum of each bucket, so peaks stay visible.
constexpr std::size_t kMaxPlotPoints = 6000;
// Blocks boundaries are labelled with their N number up to this many markers per panel.
constexpr std::size_t kMaxLabelledMarkers = 24;
constexpr double kDeg_per_rad = 180.0 / std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The removal-rate plot's moving average (0.1 s at 5 ms).
constexpr std::size_t kMrrWindowStates = 20;

// Min/max decimation of (x, y): per bucket the two extreme values in their order.
Series decimated(const std::vector<double>& x, const std::vector<double>& y, std::string label,
                 Colour colour, report::SeriesStyle style = report::SeriesStyle::line) {
  Series s;
  s.label = std::move(label);
  s.colour = colour;
  s.style = style;
  s.line_width = 1.5;
  const std::size_t n = std::min(x.size(), y.size());
  if (n <= kMaxPlotPoints) {
    s.x.assign(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(n));
    s.y.assign(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
    return s;
  }
  const std::size_t bucket = (2 * n + kMaxPlotPoints - 1) / kMaxPlotPoints;
  for (std::size_t b = 0; b < n; b += bucket) {
    const std::size_t e = std::min(n, b + bucket);
    std::size_t lo = b, hi = b;
    for (std::size_t i = b; i < e; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    for (std::size_t i : {std::min(lo, hi), std::max(lo, hi)}) {
      s.x.push_back(x[i]);
      s.y.push_back(y[i]);
    }
  }
  return s;
}

// Vertical markers at the start of each block that removes material (x from `xs` at the
// block's first state), labelled N<number> when there are few.
std::vector<Marker> block_markers(const process::ProcessData& data, const std::vector<double>& xs,
                                  bool path_length) {
  std::vector<Marker> markers;
  const auto& st = data.states;
  for (const auto& b : data.blocks) {
    if (b.state_count == 0 || b.first_state >= st.size()) continue;
    bool cuts = false;
    for (std::size_t i = b.first_state; i < b.first_state + b.state_count && !cuts; ++i) {
      cuts = st.engaged[i] != 0;
    }
    if (!cuts) continue;
    Marker m;
    m.x = path_length ? b.s_total_start_m * 1e3 : xs[b.first_state];
    m.label = "N" + std::to_string(b.block_number);
    m.colour = Colour::grey;
    markers.push_back(m);
  }
  if (markers.size() > kMaxLabelledMarkers) {
    for (auto& m : markers) m.label.clear();
  }
  return markers;
}

std::vector<double> column(const process::StateTable& st,
                           double (*f)(const process::StateTable&, std::size_t)) {
  std::vector<double> v(st.size());
  for (std::size_t i = 0; i < st.size(); ++i) v[i] = f(st, i);
  return v;
}

// Centred moving average over `window` samples (the removal of one state is quantised to whole
// raster cells).
std::vector<double> moving_average(const std::vector<double>& v, std::size_t window) {
  std::vector<double> out(v.size(), 0.0);
  double sum = 0.0;
  const std::size_t half = window / 2;
  std::size_t lo = 0, hi = 0;  // [lo, hi) summed
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::size_t want_lo = i >= half ? i - half : 0;
    const std::size_t want_hi = std::min(v.size(), i + half + 1);
    while (hi < want_hi) sum += v[hi++];
    while (lo < want_lo) sum -= v[lo++];
    out[i] = sum / static_cast<double>(hi - lo);
  }
  return out;
}

Panel panel(std::string title, std::string y_label, std::string x_label) {
  Panel p;
  p.title = std::move(title);
  p.y_label = std::move(y_label);
  p.x_label = std::move(x_label);
  p.legend_position = report::LegendPosition::top_right;
  return p;
}

void write_forces(const std::filesystem::path& path, const SimulationResult& r,
                  const std::vector<double>& t, const std::string& title) {
  const auto& st = r.data.states;
  const auto markers = block_markers(r.data, t, false);
  const std::string xl = "nominal time at 100 % override (s)";
  Figure f;
  f.title = title;
  Panel forces = panel("Cutting forces on the workpiece, mean per revolution", "F (N)", xl);
  forces.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.mean_force_N[i].x(); }),
                "Fx", Colour::blue));
  forces.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.mean_force_N[i].y(); }),
                "Fy", Colour::orange));
  forces.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.mean_force_N[i].z(); }),
                "Fz", Colour::green));
  forces.markers = markers;
  Panel resultant = panel("Resultant |Fxy| per revolution", "|Fxy| (N)", xl);
  resultant.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.peak_resultant_N[i]; }),
                "peak", Colour::red));
  resultant.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.mean_resultant_N[i]; }),
                "mean", Colour::blue));
  resultant.markers = markers;
  Panel torque = panel("Spindle torque per revolution", "T (N·m)", xl);
  torque.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.peak_torque_Nm[i]; }),
                "peak", Colour::red));
  torque.series.push_back(
      decimated(t, column(st, [](const auto& s, std::size_t i) { return s.mean_torque_Nm[i]; }),
                "mean", Colour::blue));
  torque.markers = markers;
  Panel power = panel("Spindle power, mean per revolution", "P (kW)", xl);
  power.series.push_back(decimated(
      t, column(st, [](const auto& s, std::size_t i) { return s.mean_power_W[i] * 1e-3; }), "",
      Colour::purple));
  power.markers = markers;
  power.relative_height = 0.7;
  f.panels = {forces, resultant, torque, power};
  report::write_png(f, path, 1400, 1400);
}

void write_engagement(const std::filesystem::path& path, const SimulationResult& r,
                      const std::vector<double>& t, const std::string& title) {
  const auto& st = r.data.states;
  const auto markers = block_markers(r.data, t, false);
  const std::string xl = "nominal time at 100 % override (s)";
  Figure f;
  f.title = title;
  Panel depth = panel("Cutter–workpiece engagement", "depth (mm)", xl);
  depth.series.push_back(decimated(
      t, column(st, [](const auto& s, std::size_t i) { return s.radial_depth_m[i] * 1e3; }),
      "radial a_e", Colour::blue));
  depth.series.push_back(decimated(
      t, column(st, [](const auto& s, std::size_t i) { return s.axial_depth_m[i] * 1e3; }),
      "axial a_p", Colour::orange));
  depth.markers = markers;
  Panel angles = panel("Entry and exit angles of the widest slice (feed frame)", "angle (°)", xl);
  angles.series.push_back(decimated(t,
                                    column(st,
                                           [](const auto& s, std::size_t i) {
                                             return s.engaged[i]
                                                        ? s.entry_angle_rad[i] * kDeg_per_rad
                                                        : kNaN;
                                           }),
                                    "entry φst", Colour::green, report::SeriesStyle::points));
  angles.series.push_back(decimated(t,
                                    column(st,
                                           [](const auto& s, std::size_t i) {
                                             return s.engaged[i]
                                                        ? s.exit_angle_rad[i] * kDeg_per_rad
                                                        : kNaN;
                                           }),
                                    "exit φex", Colour::red, report::SeriesStyle::points));
  for (auto& s : angles.series) s.symbol_scale = 0.3;
  angles.markers = markers;
  Panel feed = panel("Feed per tooth while engaged", "f_t (mm)", xl);
  feed.series.push_back(decimated(
      t,
      column(st, [](const auto& s,
                    std::size_t i) { return s.engaged[i] ? s.feed_per_tooth_m[i] * 1e3 : kNaN; }),
      "", Colour::brown));
  feed.markers = markers;
  feed.relative_height = 0.7;
  Panel mrr = panel("Material removal rate (moving average over 20 states)", "MRR (cm³/min)", xl);
  mrr.series.push_back(decimated(
      t,
      moving_average(
          column(st, [](const auto& s, std::size_t i) { return s.mrr_m3_per_s[i] * 6e7; }),
          kMrrWindowStates),
      "", Colour::cyan));
  mrr.markers = markers;
  mrr.relative_height = 0.7;
  f.panels = {depth, angles, feed, mrr};
  report::write_png(f, path, 1400, 1400);
}

void write_forces_path(const std::filesystem::path& path, const SimulationResult& r,
                       const std::string& title) {
  const auto& st = r.data.states;
  const std::vector<double> s_mm =
      column(st, [](const auto& s, std::size_t i) { return s.s_total_m[i] * 1e3; });
  const auto markers = block_markers(r.data, s_mm, true);
  const std::string xl = "path length along the program (mm)";
  Figure f;
  f.title = title;
  Panel resultant = panel("Resultant |Fxy| on the workpiece per revolution", "|Fxy| (N)", xl);
  resultant.series.push_back(decimated(
      s_mm, column(st, [](const auto& s, std::size_t i) { return s.peak_resultant_N[i]; }), "peak",
      Colour::red));
  resultant.series.push_back(decimated(
      s_mm, column(st, [](const auto& s, std::size_t i) { return s.mean_resultant_N[i]; }), "mean",
      Colour::blue));
  resultant.markers = markers;
  Panel torque = panel("Spindle torque, mean per revolution", "T (N·m)", xl);
  torque.series.push_back(
      decimated(s_mm, column(st, [](const auto& s, std::size_t i) { return s.mean_torque_Nm[i]; }),
                "", Colour::blue));
  torque.markers = markers;
  f.panels = {resultant, torque};
  report::write_png(f, path, 1400, 900);
}

// "Nice" tick step for a span (1, 2, 5 × 10^k), about `ticks` ticks.
double nice_step(double span, int ticks) {
  const double raw = span / std::max(1, ticks);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

std::string number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", std::abs(v) < 1e-9 ? 0.0 : v);
  return text;
}

void rename_into_place(const std::filesystem::path& tmp, const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot rename the written image into place", path.string());
  }
}

// The z-map as an image: depth below the stock top in colour (viridis), X right, Y up, mm axes,
// a colour bar, and the tool-centre path of the states (white where engaged, grey in air).
void write_workpiece(const std::filesystem::path& path, const SimulationResult& r,
                     const std::string& title) {
  const auto& field = r.final_workpiece;
  const cv::Mat1f& h = field.heights_m();
  const auto& stock = field.stock();
  if (h.empty()) throw IoError("the z-map is empty", path.string());
  const double top = stock.max_m.z();
  cv::Mat1f depth_mm = (top - h) * 1e3f;
  double max_depth = 0.0;
  cv::minMaxLoc(depth_mm, nullptr, &max_depth);
  if (max_depth <= 0.0) max_depth = 1.0;
  cv::Mat1b grey;
  depth_mm.convertTo(grey, CV_8U, 255.0 / max_depth);
  cv::Mat colour;
  cv::applyColorMap(grey, colour, cv::COLORMAP_VIRIDIS);
  cv::flip(colour, colour, 0);  // row 0 = Y min at the bottom

  const double extent_x_mm = (stock.max_m.x() - stock.min_m.x()) * 1e3;
  const double extent_y_mm = (stock.max_m.y() - stock.min_m.y()) * 1e3;
  const double px_per_mm = std::min(1000.0 / extent_x_mm, 800.0 / extent_y_mm);
  const int w = std::max(1, static_cast<int>(std::lround(extent_x_mm * px_per_mm)));
  const int hgt = std::max(1, static_cast<int>(std::lround(extent_y_mm * px_per_mm)));
  cv::Mat image;
  cv::resize(colour, image, cv::Size(w, hgt), 0, 0, cv::INTER_NEAREST);

  const int left = 90, right = 170, top_m = 70, bottom = 80;
  cv::Mat canvas(hgt + top_m + bottom, w + left + right, CV_8UC3, cv::Scalar(255, 255, 255));
  image.copyTo(canvas(cv::Rect(left, top_m, w, hgt)));
  const auto to_px = [&](double x_m, double y_m) {
    return cv::Point(
        left + static_cast<int>(std::lround((x_m - stock.min_m.x()) * 1e3 * px_per_mm)),
        top_m + hgt - static_cast<int>(std::lround((y_m - stock.min_m.y()) * 1e3 * px_per_mm)));
  };
  // Tool path: consecutive states, engaged in white, in air light grey.
  const auto& st = r.data.states;
  for (std::size_t i = 1; i < st.size(); ++i) {
    auto a = to_px(st.position_m[i - 1].x(), st.position_m[i - 1].y());
    auto b = to_px(st.position_m[i].x(), st.position_m[i].y());
    if (a == b || !cv::clipLine(cv::Rect(left, top_m, w, hgt), a, b)) continue;
    const bool cut = st.engaged[i] != 0;
    cv::line(canvas, a, b, cut ? cv::Scalar(255, 255, 255) : cv::Scalar(170, 170, 170), 1,
             cv::LINE_AA);
  }
  // Frame and ticks.
  const cv::Scalar black(0, 0, 0);
  cv::rectangle(canvas, cv::Rect(left, top_m, w, hgt), black, 1);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double step_x = nice_step(extent_x_mm, 8), step_y = nice_step(extent_y_mm, 6);
  const double x0 = stock.min_m.x() * 1e3, y0 = stock.min_m.y() * 1e3;
  for (double x = std::ceil(x0 / step_x) * step_x; x <= x0 + extent_x_mm + 1e-9; x += step_x) {
    const int px = left + static_cast<int>(std::lround((x - x0) * px_per_mm));
    cv::line(canvas, {px, top_m + hgt}, {px, top_m + hgt + 6}, black, 1);
    cv::putText(canvas, number(x), {px - 12, top_m + hgt + 24}, font, 0.5, black, 1, cv::LINE_AA);
  }
  for (double y = std::ceil(y0 / step_y) * step_y; y <= y0 + extent_y_mm + 1e-9; y += step_y) {
    const int py = top_m + hgt - static_cast<int>(std::lround((y - y0) * px_per_mm));
    cv::line(canvas, {left - 6, py}, {left, py}, black, 1);
    cv::putText(canvas, number(y), {left - 50, py + 5}, font, 0.5, black, 1, cv::LINE_AA);
  }
  cv::putText(canvas, "X (mm)", {left + w / 2 - 30, top_m + hgt + 55}, font, 0.6, black, 1,
              cv::LINE_AA);
  cv::putText(canvas, "Y (mm)", {10, top_m - 15}, font, 0.6, black, 1, cv::LINE_AA);
  cv::putText(canvas, title + ": depth cut below the stock top, tool path (white: cutting)",
              {left, 30}, font, 0.6, black, 1, cv::LINE_AA);
  // Colour bar.
  const int bar_x = left + w + 40, bar_w = 25;
  for (int py = 0; py < hgt; ++py) {
    const double value = 255.0 * (1.0 - static_cast<double>(py) / std::max(1, hgt - 1));
    cv::Mat1b v(1, 1, static_cast<unsigned char>(std::lround(value)));
    cv::Mat c;
    cv::applyColorMap(v, c, cv::COLORMAP_VIRIDIS);
    cv::line(canvas, {bar_x, top_m + py}, {bar_x + bar_w, top_m + py}, c.at<cv::Vec3b>(0, 0), 1);
  }
  cv::rectangle(canvas, cv::Rect(bar_x, top_m, bar_w, hgt), black, 1);
  const double step_d = nice_step(max_depth, 5);
  for (double d = 0.0; d <= max_depth + 1e-9; d += step_d) {
    const int py =
        top_m + hgt - 1 - static_cast<int>(std::lround(d / max_depth * std::max(1, hgt - 1)));
    cv::line(canvas, {bar_x + bar_w, py}, {bar_x + bar_w + 5, py}, black, 1);
    cv::putText(canvas, number(d), {bar_x + bar_w + 8, py + 5}, font, 0.5, black, 1, cv::LINE_AA);
  }
  cv::putText(canvas, "depth (mm)", {bar_x - 10, top_m - 15}, font, 0.5, black, 1, cv::LINE_AA);

  const std::filesystem::path tmp = path.parent_path() / (path.stem().string() + ".tmp.png");
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), canvas);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot write the image", path.string(), "check that the directory is writable");
  }
  rename_into_place(tmp, path);
}

std::string summary_table(const SimulationResult& r) {
  const auto& s = r.summary;
  const auto& h = r.data.header;
  std::ostringstream md;
  char line[200];
  md << "| quantity | value |\n| --- | --- |\n";
  md << "| program | " << h.program_name << " |\n";
  md << "| tool | T" << h.tool.id << " " << h.tool.name << " |\n";
  md << "| material | " << h.material.name << " |\n";
  std::snprintf(line, sizeof line, "| stock | X%g..%g Y%g..%g Z%g..%g mm, raster %g mm |\n",
                h.stock.min_m.x() * 1e3, h.stock.max_m.x() * 1e3, h.stock.min_m.y() * 1e3,
                h.stock.max_m.y() * 1e3, h.stock.min_m.z() * 1e3, h.stock.max_m.z() * 1e3,
                h.raster_resolution_m * 1e3);
  md << line;
  std::snprintf(line, sizeof line, "| blocks | %zu (%zu moves, %zu cutting) |\n", s.blocks,
                s.motion_blocks, s.cutting_blocks);
  md << line;
  std::snprintf(line, sizeof line, "| machining time (100 %%) | %.2f s, %zu states |\n",
                s.machining_time_s, s.states);
  md << line;
  std::snprintf(line, sizeof line, "| cutting time | %.2f s |\n", s.cutting_time_s);
  md << line;
  std::snprintf(line, sizeof line, "| max \\|Fxy\\| | %.1f N peak, %.1f N mean |\n",
                s.max_resultant_N, s.max_mean_resultant_N);
  md << line;
  std::snprintf(line, sizeof line, "| max torque | %.2f N·m |\n", s.max_torque_Nm);
  md << line;
  std::snprintf(line, sizeof line, "| max power | %.3f kW |\n", s.max_power_W * 1e-3);
  md << line;
  std::snprintf(line, sizeof line, "| removed volume | %.2f cm³ |\n", s.removed_volume_m3 * 1e6);
  md << line;
  return md.str();
}

}  // namespace

MachiningReport write_machining_report(const std::filesystem::path& directory,
                                       const SimulationResult& result, const std::string& title) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw IoError("cannot create the report directory", directory.string(), ec.message());
  }
  const auto& st = result.data.states;
  const std::vector<double> t(st.t_nominal_s.begin(), st.t_nominal_s.end());
  MachiningReport out;
  const auto add = [&](const std::string& name, const std::string& what) {
    out.files.push_back({directory / name, what});
    return directory / name;
  };
  write_workpiece(add("workpiece.png", "Workpiece after the program (z-map depth, tool path)"),
                  result, title);
  write_forces(add("forces.png", "Forces on the workpiece, torque and power over time"), result, t,
               title);
  write_engagement(add("engagement.png", "Engagement, feed per tooth and removal rate over time"),
                   result, t, title);
  write_forces_path(add("forces_path.png", "Force and torque over the path length"), result, title);

  std::ostringstream md;
  md << "# " << title << "\n\n" << summary_table(result) << "\n";
  md << "Forces are those on the workpiece (what a table dynamometer measures), per spindle "
        "revolution; time is nominal at 100 % override (docs/virtual-machining.md).\n\n";
  for (const auto& f : out.files) {
    md << "## " << f.title << "\n\n![" << f.title << "](" << f.path.filename().string() << ")\n\n";
  }
  out.index = directory / "index.md";
  const std::filesystem::path tmp = directory / "index.md.tmp";
  {
    std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
    file << md.str();
    file.close();
    if (!file) {
      std::filesystem::remove(tmp, ec);
      throw IoError("cannot write the report index", out.index.string());
    }
  }
  rename_into_place(tmp, out.index);
  return out;
}

}  // namespace drivecal::machining
