#include "drivecal/report/axis_report.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <system_error>
#include <utility>

#include "drivecal/compensator/bandwidth.hpp"
#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/core/error.hpp"
#include "drivecal/report/figure.hpp"
#include "plot_support.hpp"

namespace drivecal::report {
namespace {

using detail::fmt;
using detail::make_series;

constexpr int kModelGridPoints = 1500;         // dense log grid for fitted and reference FRFs
constexpr int kCompensationGridPoints = 1500;  // up to Nyquist
constexpr double kPhaseWrapJump_deg = 180.0;   // a jump larger than this is a ±180° wrap
constexpr double kBandTolerance = 0.10;        // the contract's ±10 % bandwidth criterion
constexpr double kMicroradiansPerRadian = 1e6;

// One plot: a figure to write, or the reason it was skipped.
struct Plot {
  std::string name;
  std::optional<Figure> figure;
  std::string reason;
};

// Time axes of segment plots: the rests between strokes (or ramps) are cut out.
constexpr const char* kClosedTimeLabel = "t, with the rests between segments cut out (s)";

// Faint lines where a new segment starts.
std::vector<Marker> stroke_markers(const std::vector<double>& t, const std::vector<bool>& starts) {
  std::vector<Marker> markers;
  for (std::size_t i = 1; i < t.size() && i < starts.size(); ++i) {
    if (starts[i]) markers.push_back({0.5 * (t[i] + t[i - 1]), "", Colour::light_grey, false});
  }
  return markers;
}

Plot skip(std::string name, std::string reason) { return {std::move(name), {}, std::move(reason)}; }

std::string mode_label(const modal::Mode& m) {
  return fmt(m.frequency_hz) + " Hz, ζ " + fmt(100.0 * m.damping_ratio, 2) + " %";
}

// --- FRF ------------------------------------------------------------------------------------
Plot frf_plot(const AxisReportInput& in) {
  if (in.frf == nullptr) return skip("frf", "no FRF result given (no impulse run identified)");
  const frf::FrfData& d = in.frf->frf;
  if (d.frequency_hz.empty()) return skip("frf", "the FRF has no lines");
  if (d.h1.size() != d.frequency_hz.size()) {
    return skip("frf", "the FRF's h1 and frequency_hz differ in length");
  }
  const double f_lo = d.frequency_hz.front();
  const double f_hi = d.frequency_hz.back();
  // The measured band exactly (a decade range would leave up to half the width empty).
  const Range x_range = f_hi > f_lo ? Range{f_lo, f_hi} : detail::decade_range(f_lo, f_hi);

  Panel mag;
  mag.title = "magnitude";
  mag.y_label = "|G|";
  mag.log_x = mag.log_y = true;
  mag.x_range = x_range;
  mag.relative_height = 1.6;
  mag.legend_position = LegendPosition::bottom_left;
  mag.marker_labels = MarkerLabels::bottom;  // resonance peaks are at the top
  Panel phase;
  phase.title = "phase";
  phase.y_label = "phase (°)";
  phase.log_x = true;
  phase.x_range = x_range;
  phase.y_range = Range{-180.0, 180.0};
  phase.legend = false;
  phase.relative_height = 1.1;
  Panel coherence;
  coherence.title = "coherence";
  coherence.x_label = "frequency (Hz)";
  coherence.y_label = "γ²";
  coherence.log_x = true;
  coherence.x_range = x_range;
  coherence.y_range = Range{0.0, 1.05};
  coherence.legend = false;
  coherence.relative_height = 0.9;

  const auto add = [&](const std::vector<double>& f, const std::vector<std::complex<double>>& g,
                       std::string label, Colour colour, SeriesStyle style, double width) {
    Series m = make_series(f, detail::magnitude(g), std::move(label), colour, style, width);
    m.symbol = Symbol::dot;
    m.symbol_scale = 0.45;
    Series p = m;
    detail::break_at_jumps(f, detail::phase_deg(g), kPhaseWrapJump_deg, p.x, p.y);
    mag.series.push_back(std::move(m));
    phase.series.push_back(std::move(p));
  };
  add(d.frequency_hz, d.h1, "H1 (measured)", Colour::blue, SeriesStyle::line_and_points, 1.2);
  if (d.h2.size() == d.frequency_hz.size()) {
    add(d.frequency_hz, d.h2, "H2 (measured)", Colour::orange, SeriesStyle::dashed, 1.2);
  }
  const std::vector<double> grid =
      f_hi > f_lo ? detail::log_grid(f_lo, f_hi, kModelGridPoints) : std::vector<double>{f_lo};
  std::string fit_text = "no modal fit";
  if (in.modal != nullptr) {
    std::vector<std::complex<double>> g(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) g[i] = in.modal->model.evaluate(grid[i]);
    add(grid, g, "modal fit", Colour::red, SeriesStyle::line, 1.8);
    for (const modal::Mode& m : in.modal->model.modes) {
      mag.markers.push_back({m.frequency_hz, mode_label(m), Colour::grey, true});
      phase.markers.push_back({m.frequency_hz, "", Colour::grey, true});
      coherence.markers.push_back({m.frequency_hz, "", Colour::grey, true});
    }
    const modal::ModalFitSummary& s = in.modal->summary;
    fit_text = std::to_string(in.modal->model.modes.size()) + " modes, RMS error " +
               fmt(100.0 * s.rms_relative_error, 2) + " %";
  }
  if (in.reference_frf) {  // last and dashed: the measurement and the fit show through
    std::vector<std::complex<double>> g(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) g[i] = in.reference_frf(grid[i]);
    add(grid, g, in.reference_label, Colour::black, SeriesStyle::dashed, 1.2);
  }
  if (d.coherence.size() == d.frequency_hz.size()) {
    coherence.series.push_back(
        make_series(d.frequency_hz, d.coherence, "γ²", Colour::blue, SeriesStyle::line, 1.5));
  }
  Figure figure;
  figure.title = in.axis + ": disturbance FRF G = T_m/T_c (" + std::to_string(d.averages) +
                 " hits averaged; fit: " + fit_text + ")";
  figure.panels = {std::move(mag), std::move(phase), std::move(coherence)};
  return {"frf", std::move(figure), {}};
}

// --- stabilisation diagram ----------------------------------------------------------------------
Plot stabilisation_plot(const AxisReportInput& in) {
  if (in.modal == nullptr) return skip("stabilisation", "no modal fit given");
  const modal::StabilisationDiagram& diagram = in.modal->diagram;
  std::optional<Range> x_range;
  if (diagram.band_max_hz > diagram.band_min_hz) {
    x_range = Range{diagram.band_min_hz, diagram.band_max_hz};
  }
  std::vector<Marker> modes;
  for (const modal::Mode& m : in.modal->model.modes) {
    modes.push_back({m.frequency_hz, fmt(m.frequency_hz) + " Hz", Colour::red, true});
  }

  Figure figure;
  if (in.frf != nullptr && !in.frf->frf.frequency_hz.empty()) {
    Panel top;
    top.title = "measured |H1| (peaks should line up with columns of stable poles)";
    top.y_label = "|H1|";
    top.log_y = true;
    top.x_range = x_range;
    top.legend = false;
    top.relative_height = 1.0;
    const frf::FrfData& d = in.frf->frf;
    std::vector<double> f, h;
    for (std::size_t i = 0; i < d.frequency_hz.size() && i < d.h1.size(); ++i) {
      if (x_range && (d.frequency_hz[i] < x_range->min || d.frequency_hz[i] > x_range->max)) {
        continue;
      }
      f.push_back(d.frequency_hz[i]);
      h.push_back(std::abs(d.h1[i]));
    }
    top.series.push_back(make_series(f, h, "|H1|", Colour::grey, SeriesStyle::line, 1.5));
    for (Marker m : modes) {
      m.label.clear();
      top.markers.push_back(m);
    }
    figure.panels.push_back(std::move(top));
  }

  Panel poles;
  poles.title = "poles per model order";
  poles.x_label = "frequency (Hz)";
  poles.y_label = "model order";
  poles.x_range = x_range;
  poles.relative_height = 2.6;
  poles.legend_position = LegendPosition::bottom_right;
  int max_order = 0;
  for (int order : diagram.orders) max_order = std::max(max_order, order);
  if (max_order > 0) poles.y_range = Range{0.0, max_order + 0.08 * max_order + 1.0};
  struct Class {
    const char* label;
    Colour colour;
    Symbol symbol;
    double scale;
  };
  const Class classes[] = {
      {"unstable", Colour::light_grey, Symbol::cross, 0.55},
      {"frequency stable", Colour::blue, Symbol::triangle, 0.5},
      {"stable", Colour::green, Symbol::filled_circle, 0.55},
  };
  std::vector<Series> by_class(3);
  Series real;
  real.label = "real pole";
  real.style = SeriesStyle::points;
  real.colour = Colour::purple;
  real.symbol = Symbol::square;
  real.symbol_scale = 0.45;
  for (int k = 0; k < 3; ++k) {
    by_class[k].label = classes[k].label;
    by_class[k].style = SeriesStyle::points;
    by_class[k].colour = classes[k].colour;
    by_class[k].symbol = classes[k].symbol;
    by_class[k].symbol_scale = classes[k].scale;
  }
  for (const modal::StabilisationPole& p : diagram.poles) {
    Series& s = p.real ? real : by_class[static_cast<int>(p.stability)];
    s.x.push_back(p.frequency_hz);
    s.y.push_back(p.order);
  }
  for (Series& s : by_class) {
    if (!s.x.empty()) poles.series.push_back(std::move(s));
  }
  if (!real.x.empty()) poles.series.push_back(std::move(real));
  poles.markers = modes;
  poles.no_data_text = "no poles in the band";
  figure.panels.push_back(std::move(poles));

  figure.title = in.axis + ": stabilisation diagram (" + std::to_string(diagram.poles.size()) +
                 " poles, " + std::to_string(diagram.count(modal::PoleStability::stable)) +
                 " stable; " + std::to_string(in.modal->model.modes.size()) + " modes chosen)";
  return {"stabilisation", std::move(figure), {}};
}

// --- static friction map --------------------------------------------------------------------
std::string direction_label(const identify::DirectionFrictionFit& d, const char* name) {
  if (!d.identified) return std::string(name) + ": not identified (" + d.reason + ")";
  return std::string(name) + ": T_C " + fmt(d.coulomb_Nm.value) + ", T_S " +
         fmt(d.static_Nm.value) + " N·m, v_s " + fmt(d.stribeck_velocity_rad_s.value) +
         " rad/s, σ₂ " + fmt(d.viscous_Nms_per_rad.value) + " N·m·s/rad";
}

Plot stribeck_plot(const AxisReportInput& in) {
  if (in.sweep == nullptr) return skip("stribeck", "no sweep identification given");
  const identify::StaticFrictionFit& fit = in.sweep->friction;
  if (fit.positive.points.empty() && fit.negative.points.empty()) {
    return skip("stribeck", "no plateaus in either direction (v > 0: " + fit.positive.reason +
                                "; v < 0: " + fit.negative.reason + ")");
  }
  Panel map;
  map.title = "plateau means ± 1σ and the fitted map |T_ss(v)|";
  if (fit.load.present()) {
    // (S2): the points and the map are of T − T_L (docs/friction-identification.md).
    map.title =
        "plateau means − T_L (" + fmt(fit.load.load_torque_Nm.value) + " N·m, " +
        (fit.load.source == identify::LoadTorqueEstimate::Source::given ? "given" : "estimated") +
        ") ± 1σ and the fitted map |T_ss(v)|";
  }
  map.y_label = "|T| (N·m)";
  map.log_x = true;
  map.legend_position = LegendPosition::bottom_right;
  map.relative_height = 2.0;
  Panel residuals;
  residuals.title = "plateau residuals |T| − |T_ss|";
  residuals.x_label = "|v| (rad/s)";
  residuals.y_label = "residual (N·m)";
  residuals.log_x = true;
  residuals.legend = false;

  double v_lo = INFINITY, v_hi = 0.0, t_hi = 0.0;
  const auto add = [&](const identify::DirectionFrictionFit& d, const char* name, Colour colour) {
    Series points;
    points.label = direction_label(d, name);
    points.style = SeriesStyle::points;
    points.colour = colour;
    points.symbol = d.direction < 0 ? Symbol::square : Symbol::filled_circle;
    points.symbol_scale = 0.5;
    Series res = points;
    res.label.clear();
    for (const identify::FrictionPoint& p : d.points) {
      const double v = std::abs(p.velocity_rad_per_s);
      points.x.push_back(v);
      points.y.push_back(std::abs(p.torque_Nm));
      points.y_error.push_back(p.torque_std_Nm);
      // In magnitudes: a negative-direction residual T − T_ss < 0 means |T| > |T_ss|.
      res.x.push_back(v);
      res.y.push_back((p.velocity_rad_per_s < 0.0 ? -1.0 : 1.0) * p.residual_Nm);
      res.y_error.push_back(p.torque_std_Nm);
      if (v > 0.0) {
        v_lo = std::min(v_lo, v);
        v_hi = std::max(v_hi, v);
      }
      t_hi = std::max(t_hi, std::abs(p.torque_Nm) + std::max(0.0, p.torque_std_Nm));
    }
    if (points.x.empty()) return;
    map.series.push_back(std::move(points));
    residuals.series.push_back(std::move(res));
    if (d.identified && !d.curve.empty()) {
      Series curve;
      curve.colour = colour;
      curve.line_width = 2.0;
      for (const identify::CurvePoint& c : d.curve) {
        curve.x.push_back(std::abs(c.velocity_rad_per_s));
        curve.y.push_back(std::abs(c.torque_Nm));
        t_hi = std::max(t_hi, std::abs(c.torque_Nm));
      }
      map.series.push_back(std::move(curve));
    }
  };
  add(fit.positive, "v > 0", Colour::blue);
  add(fit.negative, "v < 0", Colour::red);
  if (v_hi > 0.0) {
    const Range x = detail::log_range(v_lo, v_hi);
    map.x_range = residuals.x_range = x;
    residuals.series.push_back(
        detail::horizontal_line(0.0, x.min, x.max, "", Colour::black, SeriesStyle::line));
  }
  if (t_hi > 0.0) map.y_range = Range{0.0, 1.08 * t_hi};
  Figure figure;
  figure.title =
      in.axis + ": static friction map T_ss(v) = (T_C + (T_S − T_C)·exp(−(v/v_s)²))·sgn v + σ₂·v";
  figure.panels = {std::move(map), std::move(residuals)};
  return {"stribeck", std::move(figure), {}};
}

// --- pre-sliding ------------------------------------------------------------------------------
Plot presliding_plot(const AxisReportInput& in) {
  if (in.sweep == nullptr) return skip("presliding", "no sweep identification given");
  const identify::PreslidingFit& p = in.sweep->presliding;
  if (p.series.empty()) {
    return skip("presliding",
                p.identified ? "the fit kept no series" : "not identified: " + p.reason);
  }
  std::vector<double> t, angle_urad, measured, fitted, residual;
  for (const identify::PreslidingSample& s : p.series) {
    t.push_back(s.t_s);
    angle_urad.push_back(kMicroradiansPerRadian * s.angle_rad);
    measured.push_back(s.measured_Nm);
    fitted.push_back(s.fitted_Nm);
    residual.push_back(s.measured_Nm - s.fitted_Nm);
  }
  const std::vector<bool> starts = detail::gap_starts(t);
  const std::vector<double> tc = detail::close_gaps(t, starts);
  const std::vector<double> tb = detail::with_breaks(tc, starts);
  const std::vector<double> ab = detail::with_breaks(angle_urad, starts);
  const std::vector<double> mb = detail::with_breaks(measured, starts);
  const std::vector<double> fb = detail::with_breaks(fitted, starts);

  Panel time;
  time.title = "friction torque per stroke (between turning points)";
  time.x_label = kClosedTimeLabel;
  time.y_label = "T (N·m)";
  time.legend_position = LegendPosition::top_left;
  time.relative_height = 1.4;
  time.series.push_back(
      make_series(tb, mb, "measured T_m − J_e·dΩ/dt", Colour::blue, SeriesStyle::line, 1.2));
  time.series.push_back(make_series(tb, fb, "LuGre simulation", Colour::red));
  Panel res;
  res.title = "residual (measured − simulated), RMS " + fmt(p.rms_residual_Nm) + " N·m";
  res.x_label = kClosedTimeLabel;
  res.y_label = "residual (N·m)";
  res.legend = false;
  res.relative_height = 0.9;
  res.series.push_back(make_series(tb, detail::with_breaks(residual, starts), "", Colour::grey,
                                   SeriesStyle::line, 1.2));
  if (!t.empty()) {
    res.series.push_back(
        detail::horizontal_line(0.0, tc.front(), tc.back(), "", Colour::black, SeriesStyle::line));
  }
  time.markers = res.markers = stroke_markers(tc, starts);
  Panel loop;
  loop.title = "friction over the angle (initial slope: σ0)";
  loop.x_label = "motor angle from the stroke start (µrad)";
  loop.y_label = "T (N·m)";
  loop.legend_position = LegendPosition::bottom_right;
  loop.relative_height = 1.4;
  Series m = make_series(angle_urad, measured, "measured", Colour::blue, SeriesStyle::points);
  m.symbol = Symbol::dot;
  m.symbol_scale = 0.4;
  loop.series.push_back(std::move(m));
  loop.series.push_back(make_series(ab, fb, "LuGre simulation", Colour::red));

  Figure figure;
  figure.title = in.axis + ": pre-sliding fit σ0 = " + fmt(p.sigma0_Nm_per_rad) +
                 " N·m/rad, σ1 = " + fmt(p.sigma1_Nms_per_rad) + " N·m·s/rad (" +
                 std::to_string(p.strokes) + " strokes)" +
                 (p.identified ? "" : " — not identified: " + p.reason);
  figure.panels = {std::move(time), std::move(res), std::move(loop)};
  return {"presliding", std::move(figure), {}};
}

// --- inertia ----------------------------------------------------------------------------------
Plot inertia_plot(const AxisReportInput& in) {
  if (in.sweep == nullptr) return skip("inertia", "no sweep identification given");
  const identify::InertiaFit& j = in.sweep->inertia;
  if (j.series.empty()) {
    return skip("inertia",
                j.identified ? "the fit kept no residual series" : "not identified: " + j.reason);
  }
  std::vector<double> t, acc, torque, fitted, residual;
  for (const identify::InertiaSample& s : j.series) {
    t.push_back(s.t_s);
    acc.push_back(s.acceleration_rad_per_s2);
    torque.push_back(s.torque_minus_friction_Nm);
    fitted.push_back(s.fitted_Nm);
    residual.push_back(s.torque_minus_friction_Nm - s.fitted_Nm);
  }
  const std::vector<bool> starts = detail::gap_starts(t);
  const std::vector<double> tc = detail::close_gaps(t, starts);
  const std::vector<double> tb = detail::with_breaks(tc, starts);

  Panel time;
  time.title = "ramps: torque minus the friction map, and J_e·dΩ/dt";
  time.x_label = kClosedTimeLabel;
  time.y_label = "T (N·m)";
  time.legend_position = LegendPosition::top_left;
  time.relative_height = 1.3;
  time.series.push_back(make_series(tb, detail::with_breaks(torque, starts), "T_m − T_ss(Ω)",
                                    Colour::blue, SeriesStyle::line, 1.2));
  time.series.push_back(
      make_series(tb, detail::with_breaks(fitted, starts), "J_e·dΩ/dt", Colour::red));
  Panel res;
  res.title = "residual, RMS " + fmt(j.rms_residual_Nm) + " N·m";
  res.x_label = kClosedTimeLabel;
  res.y_label = "residual (N·m)";
  res.legend = false;
  res.relative_height = 0.9;
  res.series.push_back(make_series(tb, detail::with_breaks(residual, starts), "", Colour::grey,
                                   SeriesStyle::line, 1.2));
  res.series.push_back(
      detail::horizontal_line(0.0, tc.front(), tc.back(), "", Colour::black, SeriesStyle::line));
  time.markers = res.markers = stroke_markers(tc, starts);
  Panel scatter;
  scatter.title = "T_m − T_ss over dΩ/dt (slope: J_e)";
  scatter.x_label = "dΩ/dt (rad/s²)";
  scatter.y_label = "T (N·m)";
  scatter.legend_position = LegendPosition::top_left;
  scatter.relative_height = 1.3;
  Series points = make_series(acc, torque, "samples", Colour::blue, SeriesStyle::points);
  points.symbol = Symbol::dot;
  points.symbol_scale = 0.4;
  scatter.series.push_back(std::move(points));
  std::vector<std::size_t> order(acc.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return acc[a] < acc[b]; });
  std::vector<double> line_x, line_y;
  for (std::size_t i : order) {
    if (!std::isfinite(acc[i]) || !std::isfinite(fitted[i])) continue;
    line_x.push_back(acc[i]);
    line_y.push_back(fitted[i]);
  }
  scatter.series.push_back(make_series(line_x, line_y, "J_e·dΩ/dt", Colour::red));

  Figure figure;
  figure.title = in.axis + ": inertia J_e = " + fmt(j.inertia_kgm2) + " kg·m² (" +
                 std::to_string(j.ramps) + " ramps, " + std::to_string(j.samples) + " samples)" +
                 (j.identified ? "" : " — not identified: " + j.reason);
  figure.panels = {std::move(time), std::move(res), std::move(scatter)};
  return {"inertia", std::move(figure), {}};
}

// --- compensation -----------------------------------------------------------------------------
Plot compensation_plot(const AxisReportInput& in) {
  if (in.compensator == nullptr) return skip("compensation", "no compensator result given");
  if (in.modal == nullptr) {
    return skip("compensation",
                "the fitted model G_fit (modal fit) is needed beside the compensator");
  }
  const compensator::CompensatorResult& r = *in.compensator;
  if (r.compensator.states() == 0 || !(r.compensator.sample_time_s > 0.0)) {
    return skip("compensation", "the compensator result holds no compensator");
  }
  const modal::ModalModel& model = in.modal->model;
  const compensator::TransferEvaluator c(r.compensator);
  const double nyquist_hz = 0.5 / r.compensator.sample_time_s;
  double f_lo = 1.0;
  if (in.frf != nullptr && !in.frf->frf.frequency_hz.empty()) {
    f_lo = std::min(f_lo, in.frf->frf.frequency_hz.front());
  }
  if (r.uncompensated_bandwidth_hz > 0.0) f_lo = std::min(f_lo, 0.5 * r.uncompensated_bandwidth_hz);
  f_lo = std::max(f_lo, 1e-6 * nyquist_hz);  // at most six decades below Nyquist
  const std::vector<double> grid = detail::log_grid(f_lo, nyquist_hz, kCompensationGridPoints);

  Panel response;
  response.title = "|C(z)·G(jω)|, z = e^(jωT): within ±10 % of 1 up to the bandwidth";
  response.x_label = "frequency (Hz)";
  response.y_label = "magnitude";
  response.log_x = true;
  response.x_range = Range{grid.front(), grid.back()};
  response.y_range = Range{0.0, 2.0};
  response.legend_position = LegendPosition::top_right;  // above the roll-off, left of Nyquist
  response.marker_labels = MarkerLabels::bottom;
  response.relative_height = 2.2;
  std::vector<double> g_fit(grid.size()), cg_fit(grid.size());
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const std::complex<double> g = model.evaluate(grid[i]);
    g_fit[i] = std::abs(g);
    cg_fit[i] = std::abs(c.frequency_response(grid[i]) * g);
  }
  response.series.push_back(detail::horizontal_line(1.0 + kBandTolerance, grid.front(), grid.back(),
                                                    "±10 % band", Colour::grey));
  response.series.push_back(
      detail::horizontal_line(1.0 - kBandTolerance, grid.front(), grid.back(), "", Colour::grey));
  response.series.push_back(make_series(grid, g_fit, "uncompensated |G_fit|", Colour::orange));
  response.markers.push_back({r.uncompensated_bandwidth_hz,
                              "uncompensated " + fmt(r.uncompensated_bandwidth_hz) + " Hz",
                              Colour::orange, true});
  response.markers.push_back(
      {r.bandwidth_hz, "compensated " + fmt(r.bandwidth_hz) + " Hz", Colour::blue, true});
  std::string reference_text;
  if (in.reference_frf) {  // under the fit's line, wider, so that both show where they agree
    std::vector<double> cg_ref(grid.size());
    for (std::size_t i = 0; i < grid.size(); ++i) {
      cg_ref[i] = std::abs(c.frequency_response(grid[i]) * in.reference_frf(grid[i]));
    }
    const double bw = compensator::compensated_bandwidth_hz(r.compensator, in.reference_frf);
    response.series.push_back(make_series(grid, cg_ref, "|C·G| on the " + in.reference_label,
                                          Colour::green, SeriesStyle::line, 4.0));
    response.markers.push_back(
        {bw, "on the " + in.reference_label + " " + fmt(bw) + " Hz", Colour::green, true});
    reference_text = ", on the " + in.reference_label + " " + fmt(bw) + " Hz";
  }
  response.series.push_back(
      make_series(grid, cg_fit, "compensated |C·G_fit|", Colour::blue, SeriesStyle::line, 2.0));
  if (in.frf != nullptr && !in.frf->frf.frequency_hz.empty()) {  // measured points on top
    const frf::FrfData& d = in.frf->frf;
    std::vector<double> f, m;
    for (std::size_t i = 0; i < d.frequency_hz.size() && i < d.h1.size(); ++i) {
      f.push_back(d.frequency_hz[i]);
      m.push_back(std::abs(c.frequency_response(d.frequency_hz[i]) * d.h1[i]));
    }
    Series measured =
        make_series(f, m, "|C·H1| (measured FRF)", Colour::purple, SeriesStyle::points);
    measured.symbol = Symbol::dot;
    measured.symbol_scale = 0.45;
    response.series.push_back(std::move(measured));
  }

  Panel trace;
  trace.title = "tuning: bandwidth over the process-noise level (● feasible, × infeasible)";
  trace.x_label = "log10(q/r)";
  trace.y_label = "bandwidth (Hz)";
  trace.legend = false;  // the title explains the symbols
  trace.no_data_text = "no tuning trace";
  Panel noise;
  noise.title = "noise gain (estimate's noise RMS / measurement noise RMS), chosen " +
                fmt(r.noise_rms_gain, 2);
  noise.x_label = "log10(q/r)";
  noise.y_label = "noise gain";
  noise.log_y = true;
  noise.legend = false;
  noise.no_data_text = "no tuning trace";
  Series feasible = make_series({}, {}, "feasible", Colour::blue, SeriesStyle::points);
  Series infeasible =
      make_series({}, {}, "infeasible (noise limit or DARE)", Colour::red, SeriesStyle::points);
  infeasible.symbol = Symbol::cross;
  feasible.symbol_scale = infeasible.symbol_scale = 0.5;
  Series feasible_noise = feasible, infeasible_noise = infeasible;
  for (const compensator::TuningPoint& p : r.trace) {
    Series& b = p.feasible ? feasible : infeasible;
    Series& n = p.feasible ? feasible_noise : infeasible_noise;
    b.x.push_back(p.log10_noise_ratio);
    b.y.push_back(p.bandwidth_hz);
    n.x.push_back(p.log10_noise_ratio);
    n.y.push_back(p.noise_rms_gain);
  }
  trace.series = {feasible, infeasible};
  noise.series = {feasible_noise, infeasible_noise};
  if (r.process_noise_Nm2 > 0.0 && r.measurement_noise_Nm2 > 0.0) {
    const double chosen = std::log10(r.process_noise_Nm2 / r.measurement_noise_Nm2);
    trace.markers.push_back({chosen, "chosen " + fmt(chosen), Colour::green, true});
    noise.markers.push_back({chosen, "", Colour::green, true});
  }
  if (!r.trace.empty()) {
    double lo = INFINITY, hi = -INFINITY;
    for (const compensator::TuningPoint& p : r.trace) {
      lo = std::min(lo, p.log10_noise_ratio);
      hi = std::max(hi, p.log10_noise_ratio);
    }
    if (hi > lo) {
      const double pad = 0.03 * (hi - lo);
      trace.x_range = noise.x_range = Range{lo - pad, hi + pad};
    }
  }

  Figure figure;
  figure.title = in.axis + ": compensation, bandwidth " + fmt(r.bandwidth_hz) +
                 " Hz on the fit (uncompensated " + fmt(r.uncompensated_bandwidth_hz) + " Hz" +
                 reference_text + ")";
  figure.panels = {std::move(response), std::move(trace), std::move(noise)};
  return {"compensation", std::move(figure), {}};
}

void check_axis_name(const std::string& axis) {
  const bool ok = !axis.empty() && std::all_of(axis.begin(), axis.end(), [](char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
           ch == '_' || ch == '-';
  });
  if (!ok) {
    throw InputError(
        "must be non-empty, letters, digits, '_' or '-' (it names the files): \"" + axis + "\"",
        "AxisReportInput.axis");
  }
}

}  // namespace

AxisReport write_axis_report(const std::filesystem::path& directory, const AxisReportInput& input) {
  check_axis_name(input.axis);
  if (input.width_px < kMinPageSizePx || input.width_px > kMaxPageSizePx ||
      input.height_px < kMinPageSizePx || input.height_px > kMaxPageSizePx) {
    throw InputError("page size must be within [" + std::to_string(kMinPageSizePx) + ", " +
                         std::to_string(kMaxPageSizePx) + "] pixels",
                     "AxisReportInput.width_px/height_px");
  }
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec && !std::filesystem::is_directory(directory)) {
    throw IoError("cannot create the report directory: " + ec.message(), directory.string());
  }
  Plot plots[] = {frf_plot(input),        stabilisation_plot(input), stribeck_plot(input),
                  presliding_plot(input), inertia_plot(input),       compensation_plot(input)};
  AxisReport report;
  for (Plot& plot : plots) {
    if (!plot.figure) {
      report.skipped.push_back(plot.name + ": " + plot.reason);
      continue;
    }
    const std::filesystem::path path = directory / (input.axis + "_" + plot.name + ".png");
    write_png(*plot.figure, path, input.width_px, input.height_px);
    report.files.push_back({path, plot.figure->title});
  }
  return report;
}

}  // namespace drivecal::report
