#include "drivecal/runreport/run_report.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "drivecal/core/error.hpp"
#include "drivecal/report/figure.hpp"
#include "drivecal/runlog/block_summary.hpp"
#include "drivecal/runlog/standard_tables.hpp"
#include "run_series.hpp"

namespace drivecal::runreport {

void RunReportOptions::validate() const {
  if (width_px < report::kMinPageSizePx || width_px > report::kMaxPageSizePx) {
    throw InputError("width_px = " + std::to_string(width_px) + " is outside " +
                         std::to_string(report::kMinPageSizePx) + ".." +
                         std::to_string(report::kMaxPageSizePx),
                     "RunReportOptions::width_px");
  }
  if (height_px < report::kMinPageSizePx || height_px > report::kMaxPageSizePx) {
    throw InputError("height_px = " + std::to_string(height_px) + " is outside " +
                         std::to_string(report::kMinPageSizePx) + ".." +
                         std::to_string(report::kMaxPageSizePx),
                     "RunReportOptions::height_px");
  }
  if (max_points < 100) {
    throw InputError("max_points = " + std::to_string(max_points) + " is below 100",
                     "RunReportOptions::max_points");
  }
}

namespace {

using report::Colour;
using report::Figure;
using report::Marker;
using report::Panel;
using report::Series;
using report::SeriesStyle;
using runlog::RunLog;
using runlog::TableData;

constexpr double kPercent = 100.0;
// Virtual loads below this share of the run's largest virtual load are not used as the
// denominator of the load ratio (air, entry and exit: the ratio would explode).
constexpr double kRatioFloorShare = 0.05;

const std::vector<double>* column(const TableData& t, std::string_view name) {
  if (!t.has(name)) return nullptr;
  const std::vector<double>& v = t.values(name);
  return detail::any_finite(v) ? &v : nullptr;
}

Series line(const std::vector<double>& x, const std::vector<double>& y, const std::string& label,
            Colour colour, SeriesStyle style, std::size_t max_points, double width = 1.5) {
  Series s;
  auto [ex, ey] = detail::envelope(x, y, max_points);
  s.x = std::move(ex);
  s.y = std::move(ey);
  s.label = label;
  s.colour = colour;
  s.style = style;
  s.line_width = width;
  return s;
}

std::string number(double v, const char* format = "%.4g") {
  if (!std::isfinite(v)) return "–";
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

// The events of the log, for markers and the index.
struct EventRow {
  double t_s = 0.0;
  double block = std::numeric_limits<double>::quiet_NaN();
  double x_mm = std::numeric_limits<double>::quiet_NaN();
  double y_mm = std::numeric_limits<double>::quiet_NaN();
  double z_mm = std::numeric_limits<double>::quiet_NaN();
  double tool = std::numeric_limits<double>::quiet_NaN();
  double tooth = std::numeric_limits<double>::quiet_NaN();
  double value = std::numeric_limits<double>::quiet_NaN();
  std::string type;
  std::string message;
};

std::vector<EventRow> events_of(const RunLog& log) {
  std::vector<EventRow> out;
  if (!log.has_table(runlog::kEventsTable)) return out;
  const TableData& e = log.table(runlog::kEventsTable);
  auto get = [&](std::string_view name, std::size_t i) {
    return e.has(name) ? e.values(name)[i] : std::numeric_limits<double>::quiet_NaN();
  };
  for (std::size_t i = 0; i < e.rows; ++i) {
    EventRow r;
    r.t_s = get("time", i);
    r.block = get("block", i);
    r.x_mm = get("x", i);
    r.y_mm = get("y", i);
    r.z_mm = get("z", i);
    r.tool = get("tool", i);
    r.tooth = get("tooth", i);
    r.value = get("value", i);
    if (e.has_text("type")) r.type = e.texts("type")[i];
    if (e.has_text("message")) r.message = e.texts("message")[i];
    out.push_back(std::move(r));
  }
  return out;
}

// Event markers at x = map(t).
template <class Map>
std::vector<Marker> event_markers(const std::vector<EventRow>& events, Map&& map,
                                  std::size_t max_labels) {
  std::vector<Marker> markers;
  for (std::size_t i = 0; i < events.size(); ++i) {
    Marker m;
    m.x = map(events[i].t_s);
    if (!std::isfinite(m.x)) continue;
    m.label = i < max_labels ? events[i].type : std::string();
    m.colour = Colour::red;
    m.dashed = true;
    markers.push_back(std::move(m));
  }
  return markers;
}

struct Signals {
  const std::vector<double>* time = nullptr;
  std::vector<double> force_measured;  // estimated resultant in the feed plane
  std::vector<double> force_dynamometer;
  const std::vector<double>* force_virtual = nullptr;
  const std::vector<double>* torque = nullptr;
  const std::vector<double>* torque_virtual = nullptr;
  const std::vector<double>* torque_true = nullptr;
  std::vector<double> override_pct;
  std::vector<double> path_mm;  // empty if no positions
};

Signals signals_of(const TableData& s) {
  Signals out;
  out.time = &s.values("time");
  if (const auto* r = column(s, "resultant_xy")) {
    out.force_measured = *r;
  } else if (const auto* fx = column(s, "force_x"); fx && column(s, "force_y")) {
    out.force_measured = detail::hypot(*fx, s.values("force_y"));
  }
  if (const auto* dx = column(s, "dyn_force_x"); dx && column(s, "dyn_force_y")) {
    out.force_dynamometer = detail::hypot(*dx, s.values("dyn_force_y"));
  }
  out.force_virtual = column(s, "virtual_resultant");
  out.torque = column(s, "spindle_torque");
  out.torque_virtual = column(s, "virtual_torque");
  out.torque_true = column(s, "true_spindle_torque");
  if (const auto* o = column(s, "override")) out.override_pct = detail::scaled(*o, kPercent);
  const auto* x = column(s, "x");
  const auto* y = column(s, "y");
  const auto* z = column(s, "z");
  if (x && y && z) out.path_mm = detail::path_length(*x, *y, *z);
  return out;
}

// The three load panels over `x` (path length or time).
std::vector<Panel> load_panels(const Signals& s, const std::vector<double>& x,
                               const std::string& x_label, const std::vector<Marker>& markers,
                               const RunReportOptions& o) {
  Panel force;
  force.title = "Tool-tip resultant force in the feed plane";
  force.x_label = x_label;
  force.y_label = "|F_xy| (N)";
  force.relative_height = 1.3;
  if (!s.force_dynamometer.empty()) {
    force.series.push_back(line(x, s.force_dynamometer, "dynamometer (validation)", Colour::grey,
                                SeriesStyle::line, o.max_points, 1.0));
  }
  if (!s.force_measured.empty()) {
    force.series.push_back(line(x, s.force_measured, "measured (sensorless estimate)", Colour::blue,
                                SeriesStyle::line, o.max_points));
  }
  if (s.force_virtual) {
    force.series.push_back(line(x, *s.force_virtual, "virtual model", Colour::orange,
                                SeriesStyle::line, o.max_points, 2.0));
  }
  force.markers = markers;
  force.no_data_text = "no force signals in the log";

  Panel torque;
  torque.title = "Spindle cutting torque";
  torque.x_label = x_label;
  torque.y_label = "T_s (N·m)";
  if (s.torque_true) {
    torque.series.push_back(line(x, *s.torque_true, "true torque (validation)", Colour::grey,
                                 SeriesStyle::line, o.max_points, 1.0));
  }
  if (s.torque) {
    torque.series.push_back(line(x, *s.torque, "measured (from spindle current)", Colour::blue,
                                 SeriesStyle::line, o.max_points));
  }
  if (s.torque_virtual) {
    torque.series.push_back(line(x, *s.torque_virtual, "virtual model", Colour::orange,
                                 SeriesStyle::line, o.max_points, 2.0));
  }
  torque.markers = markers;
  torque.marker_labels = report::MarkerLabels::bottom;
  torque.no_data_text = "no spindle torque in the log";

  Panel override_panel;
  override_panel.title = "Feed override in effect";
  override_panel.x_label = x_label;
  override_panel.y_label = "override (%)";
  override_panel.relative_height = 0.7;
  if (!s.override_pct.empty()) {
    override_panel.series.push_back(
        line(x, s.override_pct, "override", Colour::green, SeriesStyle::line, o.max_points, 2.0));
  }
  override_panel.legend = false;
  override_panel.markers = markers;
  for (Marker& m : override_panel.markers) m.label.clear();
  override_panel.no_data_text = "no override in the log";
  return {force, torque, override_panel};
}

bool figure_has_data(const Figure& f) {
  for (const Panel& p : f.panels) {
    if (p.has_data()) return true;
  }
  return false;
}

class Writer {
 public:
  Writer(const std::filesystem::path& directory, const RunReportOptions& o, RunReport& r)
      : directory_(directory), options_(o), report_(r) {}

  void write(const std::string& name, const Figure& figure, const std::string& skip_reason) {
    if (!figure_has_data(figure)) {
      report_.skipped.push_back(name + ": " + skip_reason);
      return;
    }
    const std::filesystem::path path = directory_ / (name + ".png");
    report::write_png(figure, path, options_.width_px, options_.height_px);
    report_.images.push_back({path, figure.title});
  }

 private:
  std::filesystem::path directory_;
  const RunReportOptions& options_;
  RunReport& report_;
};

std::string file_name_of(const std::string& source) {
  return std::filesystem::path(source).filename().string();
}

}  // namespace

RunReport write_run_report(const RunLog& log, const std::filesystem::path& directory,
                           const RunReportOptions& options) {
  options.validate();
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec || !std::filesystem::is_directory(directory)) {
    throw IoError("cannot create the report directory (" + ec.message() + ")", directory.string());
  }
  RunReport r;
  r.directory = directory;
  Writer writer(directory, options, r);
  const std::string run_name = file_name_of(log.source);
  const std::vector<EventRow> events = events_of(log);

  const TableData& signals_table = log.table(runlog::kSignalsTable);
  const Signals s = signals_of(signals_table);
  const std::vector<double>& t = *s.time;

  // 1. Along the path.
  if (!s.path_mm.empty() && s.path_mm.back() > 0.0) {
    Figure f;
    f.title = run_name + ": measured and virtual load along the tool path";
    f.panels =
        load_panels(s, s.path_mm, "path length s (mm)",
                    event_markers(
                        events, [&](double te) { return detail::interpolate(t, s.path_mm, te); },
                        options.max_event_labels),
                    options);
    writer.write("load_along_path", f, "no load signals in the log");
  } else {
    r.skipped.push_back("load_along_path: no tool positions (x, y, z) in /signals");
  }

  // 2. Over time.
  {
    Figure f;
    f.title = run_name + ": measured and virtual load over time";
    f.panels = load_panels(s, t, "time t (s)",
                           event_markers(
                               events, [](double te) { return te; }, options.max_event_labels),
                           options);
    // The override panel from the controller's table where there is one (written and effective).
    if (log.has_table(runlog::kControlTable)) {
      const TableData& c = log.table(runlog::kControlTable);
      const auto* written = column(c, "override_written");
      const auto* effective = column(c, "override_effective");
      if (written || effective) {
        Panel& p = f.panels[2];
        p.series.clear();
        p.legend = true;
        const std::vector<double>& tc = c.values("time");
        if (effective) {
          p.series.push_back(line(tc, detail::scaled(*effective, kPercent), "effective",
                                  Colour::green, SeriesStyle::line, options.max_points, 2.5));
        }
        if (written) {
          p.series.push_back(line(tc, detail::scaled(*written, kPercent), "written by the monitor",
                                  Colour::purple, SeriesStyle::dashed, options.max_points, 1.5));
        }
      }
    }
    writer.write("load_over_time", f, "no load signals in the log");
  }

  // 3. Spindle torque and the measured/virtual ratio.
  {
    Figure f;
    f.title = run_name + ": spindle torque, measured against the virtual model";
    std::vector<Panel> panels =
        load_panels(s, t, "time t (s)",
                    event_markers(
                        events, [](double te) { return te; }, options.max_event_labels),
                    options);
    Panel torque = panels[1];
    torque.relative_height = 1.5;
    Panel ratio;
    ratio.title = "Load ratio measured / virtual (engaged, virtual ≥ 5 % of its maximum)";
    ratio.x_label = "time t (s)";
    ratio.y_label = "ratio (1)";
    ratio.legend = false;
    ratio.markers = torque.markers;
    for (Marker& m : ratio.markers) m.label.clear();
    ratio.no_data_text = "no measured and virtual torque to compare";
    if (s.torque && s.torque_virtual) {
      double peak = 0.0;
      for (double v : *s.torque_virtual) {
        if (std::isfinite(v)) peak = std::max(peak, v);
      }
      std::vector<double> q(t.size(), std::numeric_limits<double>::quiet_NaN());
      for (std::size_t i = 0; i < t.size(); ++i) {
        const double v = (*s.torque_virtual)[i];
        if (std::isfinite(v) && v >= kRatioFloorShare * peak && peak > 0.0) {
          q[i] = (*s.torque)[i] / v;
        }
      }
      ratio.series.push_back(
          line(t, q, "ratio", Colour::blue, SeriesStyle::line, options.max_points, 1.0));
    }
    f.panels = {torque, ratio};
    writer.write("spindle_torque", f, "no spindle torque in the log");
  }

  // 4. The controller.
  if (log.has_table(runlog::kControlTable) && log.table(runlog::kControlTable).rows > 0) {
    const TableData& c = log.table(runlog::kControlTable);
    const std::vector<double>& tc = c.values("time");
    Figure f;
    f.title = run_name + ": adaptive feed control";
    const auto markers = event_markers(
        events, [](double te) { return te; }, options.max_event_labels);
    Panel force;
    force.title = "Controlled load: resultant force (per control period)";
    force.x_label = "time t (s)";
    force.y_label = "F (N)";
    force.markers = markers;
    force.no_data_text = "no force-controlled period";
    const std::pair<const char*, std::pair<const char*, Colour>> force_series[] = {
        {"virtual_force", {"virtual model", Colour::orange}},
        {"measured_force", {"measured peak", Colour::blue}},
        {"reference_force", {"reference", Colour::black}}};
    for (const auto& [name, style] : force_series) {
      if (const auto* v = column(c, name)) {
        force.series.push_back(line(
            tc, *v, style.first, style.second,
            std::string_view(name) == "reference_force" ? SeriesStyle::dashed : SeriesStyle::line,
            options.max_points));
      }
    }
    Panel torque;
    torque.title = "Controlled load: spindle torque (per control period)";
    torque.x_label = "time t (s)";
    torque.y_label = "T_s (N·m)";
    torque.markers = markers;
    for (Marker& m : torque.markers) m.label.clear();
    torque.no_data_text = "no torque in the control log";
    const std::pair<const char*, std::pair<const char*, Colour>> torque_series[] = {
        {"virtual_torque", {"virtual model", Colour::orange}},
        {"measured_torque", {"measured", Colour::blue}},
        {"reference_torque", {"reference", Colour::black}}};
    for (const auto& [name, style] : torque_series) {
      if (const auto* v = column(c, name)) {
        torque.series.push_back(line(
            tc, *v, style.first, style.second,
            std::string_view(name) == "reference_torque" ? SeriesStyle::dashed : SeriesStyle::line,
            options.max_points));
      }
    }
    Panel ov;
    ov.title = "Feed override";
    ov.x_label = "time t (s)";
    ov.y_label = "override (%)";
    ov.markers = torque.markers;
    if (const auto* v = column(c, "override_effective")) {
      ov.series.push_back(line(tc, detail::scaled(*v, kPercent), "effective", Colour::green,
                               SeriesStyle::line, options.max_points, 2.5));
    }
    if (const auto* v = column(c, "override_written")) {
      ov.series.push_back(line(tc, detail::scaled(*v, kPercent), "written by the monitor",
                               Colour::purple, SeriesStyle::dashed, options.max_points));
    }
    // A controller holds one quantity per tool: leave out the panel of the other if it is empty.
    if (force.has_data()) f.panels.push_back(force);
    if (torque.has_data()) f.panels.push_back(torque);
    if (f.panels.empty()) f.panels.push_back(force);
    f.panels.push_back(ov);
    writer.write("control", f, "no controller values in /control");
  } else {
    r.skipped.push_back("control: /control is empty (the monitor did not control the feed)");
  }

  r.index = directory / "index.md";
  const std::string markdown = run_report_markdown(log, r);
  const std::filesystem::path temporary =
      directory / ("index.md.tmp-" + std::to_string(::getpid()));
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    out << markdown;
    out.flush();
    if (!out) throw IoError("cannot write the file", temporary.string());
  }
  std::filesystem::rename(temporary, r.index, ec);
  if (ec) {
    std::filesystem::remove(temporary, ec);
    throw IoError("cannot rename the written index into place", r.index.string());
  }
  return r;
}

std::string run_report_markdown(const RunLog& log, const RunReport& report) {
  std::ostringstream md;
  const runlog::RunHeader& h = log.header;
  md << "# Run report: " << file_name_of(log.source) << "\n\n";
  md << "| | |\n|---|---|\n";
  md << "| written by | " << h.tool_version << " |\n";
  md << "| started (UTC) | " << h.start_time_utc << " |\n";
  md << "| ended (UTC) | "
     << (log.finished ? log.end_time_utc : std::string("not finished (writer killed or crashed)"))
     << " |\n";
  md << "| complete | " << (log.complete ? "yes" : "no") << " — " << log.stop_reason << " |\n";
  if (!h.machine.empty()) md << "| machine | " << h.machine << " |\n";
  if (!h.profile_path.empty() || !h.profile_sha256.empty()) {
    md << "| profile | " << h.profile_path
       << (h.profile_sha256.empty() ? "" : " (sha256 `" + h.profile_sha256 + "`)") << " |\n";
  }
  if (!h.process_path.empty() || !h.process_sha256.empty()) {
    md << "| process | " << h.process_path
       << (h.process_sha256.empty() ? "" : " (sha256 `" + h.process_sha256 + "`)") << " |\n";
  }
  for (const auto& [key, value] : h.attributes) md << "| " << key << " | " << value << " |\n";
  for (const TableData& t : log.tables) {
    md << "| /" << t.name << " | " << t.rows << " rows";
    if (t.rate_hz > 0.0) md << " at " << number(t.rate_hz) << " Hz";
    if (t.has("time") && t.rows > 0) {
      md << ", t = " << number(t.values("time").front()) << " … " << number(t.values("time").back())
         << " s";
    }
    if (t.dropped_rows > 0) md << ", **" << t.dropped_rows << " rows dropped**";
    md << " |\n";
  }
  md << "\n";
  if (!log.warnings.empty()) {
    md << "Warnings of the reader:\n\n";
    for (const std::string& w : log.warnings) md << "- " << w << "\n";
    md << "\n";
  }

  md << "## Plots\n\n";
  for (const ReportImage& image : report.images) {
    const std::string file = image.path.filename().string();
    md << "### " << image.title << "\n\n![" << image.title << "](" << file << ")\n\n";
  }
  if (!report.skipped.empty()) {
    md << "Not drawn:\n\n";
    for (const std::string& s : report.skipped) md << "- " << s << "\n";
    md << "\n";
  }

  const std::vector<EventRow> events = events_of(log);
  md << "## Events (" << events.size() << ")\n\n";
  if (events.empty()) {
    md << "None.\n\n";
  } else {
    md << "| t (s) | block | X (mm) | Y (mm) | Z (mm) | tool | tooth | type | value | message "
          "|\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const EventRow& e : events) {
      md << "| " << number(e.t_s, "%.4f") << " | " << number(e.block, "%.0f") << " | "
         << number(e.x_mm, "%.3f") << " | " << number(e.y_mm, "%.3f") << " | "
         << number(e.z_mm, "%.3f") << " | " << number(e.tool, "%.0f") << " | "
         << number(e.tooth, "%.0f") << " | " << e.type << " | " << number(e.value) << " | "
         << e.message << " |\n";
    }
    md << "\n";
  }

  std::vector<runlog::BlockSummary> blocks;
  std::string block_problem;
  try {
    blocks = runlog::block_summaries(log);
  } catch (const Error& e) {
    block_problem = e.what();
  }
  md << "## Blocks (" << blocks.size() << ")\n\n";
  if (!block_problem.empty()) {
    md << "The block summary cannot be shown: " << block_problem << "\n\n";
  } else if (blocks.empty()) {
    md << "None recorded.\n\n";
  } else {
    md << "| block | tool | t start (s) | t end (s) | load | peak | mean | virtual peak | "
          "virtual mean | reference | override min (%) | override max (%) | events |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const runlog::BlockSummary& b : blocks) {
      md << "| " << b.block << " | " << b.tool << " | " << number(b.t_start_s, "%.3f") << " | "
         << number(b.t_end_s, "%.3f") << " | "
         << (b.quantity == runlog::LoadQuantity::spindle_torque ? "torque (N·m)" : "force (N)")
         << " | " << number(b.peak_load) << " | " << number(b.mean_load) << " | "
         << number(b.peak_virtual_load) << " | " << number(b.mean_virtual_load) << " | "
         << number(b.reference) << " | " << number(kPercent * b.override_min, "%.1f") << " | "
         << number(kPercent * b.override_max, "%.1f") << " | " << b.events << " |\n";
    }
    md << "\n";
  }
  return md.str();
}

}  // namespace drivecal::runreport
