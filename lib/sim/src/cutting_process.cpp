#include "drivecal/sim/cutting_process.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>

#include "drivecal/core/error.hpp"
#include "drivecal/physics/drive.hpp"
#include "drivecal/workpiece/height_field.hpp"
#include "zoh.hpp"

namespace drivecal::sim {
namespace {

constexpr double kRadPerSecondPerRpm = physics::kTwoPi / 60.0;
// A table moving faster than this into the material with the spindle stopped is a crash.
constexpr double kCrashVelocity_m_per_s = 1e-4;
// ... and at least this deep in the material.
constexpr double kCrashDepth_m = 0.1e-3;
// Below this table speed the feed direction of the last motion is kept.
constexpr double kDirectionVelocity_m_per_s = 1e-6;
// Zero-order lobes: chatter frequencies scanned around the modes.
constexpr int kChatterFrequencies = 6000;
// Random stream of the dynamometer noise.
constexpr std::uint64_t kDynamometerStream = 72;

Eigen::Vector3d tip_bounds_min(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  Eigen::Vector3d lo = a.cwiseMin(b);
  lo.x() -= r;
  lo.y() -= r;
  return lo;
}
Eigen::Vector3d tip_bounds_max(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
  Eigen::Vector3d hi = a.cwiseMax(b);
  hi.x() += r;
  hi.y() += r;
  return hi;
}

}  // namespace

double zero_order_critical_depth_m(const ToolTipModeDefinition& x, const ToolTipModeDefinition& y,
                                   int flutes, double Ktc_N_per_m2, double Kr, double entry_rad,
                                   double exit_rad) {
  using C = std::complex<double>;
  // Directional coefficients averaged over the immersion (Altintas eq. 3.36).
  const auto at = [&](double p, int which) {
    switch (which) {
      case 0:
        return std::cos(2 * p) - 2 * Kr * p + Kr * std::sin(2 * p);
      case 1:
        return -std::sin(2 * p) - 2 * p + Kr * std::cos(2 * p);
      case 2:
        return -std::sin(2 * p) + 2 * p + Kr * std::cos(2 * p);
      default:
        return -std::cos(2 * p) - 2 * Kr * p - Kr * std::sin(2 * p);
    }
  };
  const double axx = 0.5 * (at(exit_rad, 0) - at(entry_rad, 0));
  const double axy = 0.5 * (at(exit_rad, 1) - at(entry_rad, 1));
  const double ayx = 0.5 * (at(exit_rad, 2) - at(entry_rad, 2));
  const double ayy = 0.5 * (at(exit_rad, 3) - at(entry_rad, 3));
  const auto frf = [](const ToolTipModeDefinition& m, double f) {
    const double r = f / m.natural_frequency_hz;
    return 1.0 / (m.stiffness_N_per_m * C(1.0 - r * r, 2.0 * m.damping_ratio * r));
  };
  const double f_lo = 0.3 * std::min(x.natural_frequency_hz, y.natural_frequency_hz);
  const double f_hi = 3.0 * std::max(x.natural_frequency_hz, y.natural_frequency_hz);
  double best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kChatterFrequencies; ++i) {
    const double f = f_lo + (f_hi - f_lo) * i / kChatterFrequencies;
    const C pxx = frf(x, f);
    const C pyy = frf(y, f);
    // det[I + Λ [α][Φ]] = 0:  a0 Λ² + a1 Λ + 1 = 0 (eq. 3.40)
    const C a0 = pxx * pyy * (axx * ayy - axy * ayx);
    const C a1 = axx * pxx + ayy * pyy;
    const C root = std::sqrt(a1 * a1 - 4.0 * a0);
    for (const C lambda : {-(a1 + root) / (2.0 * a0), -(a1 - root) / (2.0 * a0)}) {
      if (!(lambda.real() < 0.0)) continue;
      const double kappa = lambda.imag() / lambda.real();
      // a_lim = −2π Λ_R (1 + κ²) / (N K_tc)  (eq. 3.43)
      const double a = -physics::kTwoPi * lambda.real() * (1.0 + kappa * kappa) /
                       (static_cast<double>(flutes) * Ktc_N_per_m2);
      best = std::min(best, a);
    }
  }
  return best;
}

CuttingProcess::CuttingProcess(const MachineDefinition& definition, const CuttingJob& job)
    : definition_(definition.cutting),
      job_(job),
      step_s_(definition.step_s()),
      noise_(definition.seed, kDynamometerStream) {
  job_.validate("cutting job");
  const CoefficientFactors f = resolved_coefficient_factors(definition);
  const cutting::CuttingCoefficients& n = job_.material.coefficients;
  true_.Ktc_N_per_m2 = f.Ktc * n.Ktc_N_per_m2;
  true_.Krc_N_per_m2 = f.Krc * n.Krc_N_per_m2;
  true_.Kac_N_per_m2 = f.Kac * n.Kac_N_per_m2;
  true_.Kte_N_per_m = f.Kte * n.Kte_N_per_m;
  true_.Kre_N_per_m = f.Kre * n.Kre_N_per_m;
  true_.Kae_N_per_m = f.Kae * n.Kae_N_per_m;
  const double runout_m = definition_.runout_um * 1e-6;
  const double runout_angle = resolved_runout_angle_rad(definition);
  int min_flutes = static_cast<int>(cutting::kMaxFlutes);
  tools_.reserve(job_.tools.tools.size());
  for (const cutting::Tool& t : job_.tools.tools) {
    if (t.flutes < 1 || t.flutes > static_cast<int>(cutting::kMaxFlutes)) {
      throw InputError("tool " + std::to_string(t.id) + " has " + std::to_string(t.flutes) +
                           " flutes; the machine holds tools with 1 … " +
                           std::to_string(cutting::kMaxFlutes),
                       "cutting job: field 'tools'");
    }
    cutting::Tool true_tool = t;
    true_tool.runout_m = runout_m;
    true_tool.runout_angle_rad = runout_angle;
    tools_.push_back(ToolState{true_tool, cutting::MillingForceModel(true_tool, true_), {}, 0.0});
    min_flutes = std::min(min_flutes, t.flutes);
  }
  workpiece::Stock stock;
  stock.min_m = job_.stock.min_m;
  stock.max_m = job_.stock.max_m;
  field_ = std::make_unique<workpiece::HeightField>(stock, job_.resolution_m);
  fired_.assign(job_.events.size(), 0);
  ended_.assign(job_.events.size(), 0);
  // Delay line: the longest tooth period, at the lowest cutting speed and fewest flutes.
  const double longest_period_s =
      physics::kTwoPi / (definition_.min_spindle_rpm * kRadPerSecondPerRpm * min_flutes);
  history_.assign(static_cast<std::size_t>(std::ceil(longest_period_s / step_s_)) + 4,
                  Eigen::Vector2d::Zero());
  rigid_ = definition_.tool_tip.rigid;
  set_mode(definition_.tool_tip.x, definition_.tool_tip.y);
  const auto& d = definition_.dynamometer;
  dyn_alpha_ =
      d.bandwidth_hz > 0.0 ? 1.0 - std::exp(-physics::kTwoPi * d.bandwidth_hz * step_s_) : 1.0;
  dyn_lsb_N_ =
      definition.switches.quantisation ? 2.0 * d.full_scale_N / std::ldexp(1.0, d.bits) : 0.0;
  if (!definition.switches.sensor_noise) definition_.dynamometer.noise_std_N = 0.0;
  signals_.active = true;
}

CuttingProcess::~CuttingProcess() = default;

double CuttingProcess::cutting_time_s(int tool_id) const noexcept {
  for (const ToolState& t : tools_) {
    if (t.tool.id == tool_id) return t.cutting_time_s;
  }
  return 0.0;
}

void CuttingProcess::add_event(const CuttingEvent& event) {
  event.validate("event");
  job_.events.push_back(event);
  fired_.push_back(0);
  ended_.push_back(0);
}

void CuttingProcess::set_mode(const ToolTipModeDefinition& x,
                              const ToolTipModeDefinition& y) noexcept {
  const auto discretise = [&](const ToolTipModeDefinition& m, Mode& out) {
    const double w = physics::kTwoPi * m.natural_frequency_hz;
    const double k = m.stiffness_N_per_m;
    const double mass = k / (w * w);
    const double c = 2.0 * m.damping_ratio * k / w;
    Eigen::Matrix2d A;
    A << 0.0, 1.0, -k / mass, -c / mass;
    Eigen::Matrix<double, 2, 1> B(0.0, 1.0 / mass);
    Eigen::Matrix<double, 2, 1> Bd;
    detail::zoh<2, 1>(A, B, step_s_, out.Ad, Bd);
    out.Bd = Bd;
  };
  discretise(x, mode_x_);
  discretise(y, mode_y_);
}

void CuttingProcess::fail(const char* what) noexcept {
  if (signals_.failed) return;
  std::snprintf(error_.data(), error_.size(), "%s", what);
  signals_.failed = true;
}

Eigen::Vector2d CuttingProcess::delayed_path(double delay_s) const noexcept {
  // history_[head] holds the path at the start of the previous step (one step back).
  const std::size_t n = history_.size();
  const double back = std::clamp(delay_s / step_s_ - 1.0, 0.0, static_cast<double>(n - 2));
  const auto whole = static_cast<std::size_t>(back);
  const double frac = back - static_cast<double>(whole);
  const Eigen::Vector2d& a = history_[(history_head_ + n - whole) % n];
  const Eigen::Vector2d& b = history_[(history_head_ + n - whole - 1) % n];
  return (1.0 - frac) * a + frac * b;
}

void CuttingProcess::fire_events(const CuttingInputs& in) noexcept {
  for (std::size_t i = 0; i < job_.events.size(); ++i) {
    const CuttingEvent& e = job_.events[i];
    if (!fired_[i]) {
      const bool now = (e.block && in.block_number == *e.block) || (e.t_s && in.t_s >= *e.t_s) ||
                       (!e.block && !e.t_s);
      if (!now) continue;
      fired_[i] = 1;
      ++signals_.events_fired;
      ToolState* t = tool_index_ >= 0 ? &tools_[static_cast<std::size_t>(tool_index_)] : nullptr;
      switch (e.type) {
        case CuttingEventType::kToothBreakage:
          if (t) t->edges.broken[static_cast<std::size_t>(e.tooth % t->tool.flutes)] = true;
          break;
        case CuttingEventType::kTipLoss:
          if (t) t->edges.tip_lost = true;
          break;
        case CuttingEventType::kChatter: {
          ++chatter_events_;
          const double factor =
              e.stiffness_factor.value_or(definition_.chatter_event.stiffness_factor);
          const double zeta = e.damping_ratio.value_or(definition_.chatter_event.damping_ratio);
          auto loosen = [&](ToolTipModeDefinition m) {
            m.stiffness_N_per_m *= factor;
            m.natural_frequency_hz *= std::sqrt(factor);  // mass kept
            m.damping_ratio = zeta;
            return m;
          };
          set_mode(loosen(definition_.tool_tip.x), loosen(definition_.tool_tip.y));
          break;
        }
      }
    } else if (e.type == CuttingEventType::kChatter && !ended_[i]) {
      const bool end =
          (e.end_block && in.block_number == *e.end_block) || (e.end_t_s && in.t_s >= *e.end_t_s);
      if (!end) continue;
      ended_[i] = 1;
      if (--chatter_events_ == 0) set_mode(definition_.tool_tip.x, definition_.tool_tip.y);
    }
  }
  signals_.chatter = chatter_events_ > 0;
}

void CuttingProcess::update_engagement(const CuttingInputs& in, ToolState& t) noexcept {
  since_update_s_ = 0.0;
  ++updates_;
  const Eigen::Vector2d v = in.path_velocity_m_per_s.head<2>();
  if (v.norm() > kDirectionVelocity_m_per_s) feed_direction_ = v.normalized();
  const double r = t.tool.radius_m();
  const Eigen::Vector3d lo = tip_bounds_min(swept_to_m_, in.tip_m, r);
  const Eigen::Vector3d hi = tip_bounds_max(swept_to_m_, in.tip_m, r);
  const StockBox& s = job_.stock;
  const bool near = lo.x() < s.max_m.x() && hi.x() > s.min_m.x() && lo.y() < s.max_m.y() &&
                    hi.y() > s.min_m.y() && lo.z() < s.max_m.z();
  if (!near) {
    engagement_.slice_count = 0;
    engagement_.axial_depth_m = 0.0;
    engagement_.radial_depth_m = 0.0;
    swept_to_m_ = in.tip_m;
    return;
  }
  try {
    workpiece::EngagementOptions options;
    options.axial_slices = definition_.engagement.axial_slices;
    field_->engagement(t.tool, in.tip_m, feed_direction_, options, engagement_);
    field_->sweep(t.tool, swept_to_m_, in.tip_m);
  } catch (const std::exception& e) {
    fail(e.what());
    engagement_.slice_count = 0;
    engagement_.axial_depth_m = 0.0;
  } catch (...) {
    fail("the z-map update failed");
  }
  swept_to_m_ = in.tip_m;
}

void CuttingProcess::step(const CuttingInputs& in) noexcept {
  // Path of the tool tip relative to the workpiece (XY) at the start of the step.
  const Eigen::Vector2d path_now = in.tip_m.head<2>() + Eigen::Vector2d(mode_x_.x(0), mode_y_.x(0));
  if (!history_started_) {
    std::fill(history_.begin(), history_.end(), path_now);
    history_started_ = true;
  }
  Eigen::Vector3d force_on_tool = Eigen::Vector3d::Zero();
  double torque = 0.0;
  signals_.cutting_teeth = 0;
  signals_.max_chip_thickness_m = 0.0;
  signals_.feed_per_tooth_m = 0.0;
  if (!signals_.failed) {
    fire_events(in);
    if (in.tool != tool_number_) {  // tool change: nothing engaged until the next query
      tool_number_ = in.tool;
      tool_index_ = -1;
      for (std::size_t i = 0; i < tools_.size(); ++i) {
        if (tools_[i].tool.id == in.tool) tool_index_ = static_cast<int>(i);
      }
      engagement_.slice_count = 0;
      engagement_.axial_depth_m = 0.0;
      swept_to_m_ = in.tip_m;
      since_update_s_ = std::numeric_limits<double>::infinity();
    }
    ToolState* t = tool_index_ >= 0 ? &tools_[static_cast<std::size_t>(tool_index_)] : nullptr;
    if (t && !t->edges.tip_lost) {
      since_update_s_ += step_s_;
      const double moved = (in.tip_m - swept_to_m_).norm();
      if (moved >= definition_.engagement.move_fraction * job_.resolution_m ||
          since_update_s_ >= definition_.engagement.max_period_s) {
        update_engagement(in, *t);
      }
    } else {
      engagement_.slice_count = 0;
      engagement_.axial_depth_m = 0.0;
    }
    const double w = in.spindle_speed_rad_per_s;
    if (t && !t->edges.tip_lost && engagement_.engaged() && !signals_.failed) {
      if (w < definition_.min_spindle_rpm * kRadPerSecondPerRpm) {
        // A crash only if the fresh engagement is real material (not a touch at the surface).
        if (since_update_s_ == 0.0 && engagement_.axial_depth_m > kCrashDepth_m &&
            in.tip_velocity_m_per_s.norm() > kCrashVelocity_m_per_s) {
          fail("the tool moved into the workpiece while the spindle was not turning");
        }
      } else {
        // Regenerative chip (T2): h_j = m_j (P(t) − P(t − T)) · u_j with P the tool tip relative
        // to the workpiece in XY, table motion and tool-tip deflection q included. At a constant
        // feed without vibration P(t) − P(t − T) = v·T, the feed per tooth.
        const double tooth_period_s = physics::kTwoPi / (w * t->tool.flutes);
        const Eigen::Vector2d feed = path_now - delayed_path(tooth_period_s);
        const double minutes = t->cutting_time_s / 60.0;
        t->edges.edge_factor = 1.0 + definition_.wear.edge_factor_per_min * minutes;
        t->edges.cutting_factor = 1.0 + definition_.wear.cutting_factor_per_min * minutes;
        const cutting::ForceSample sample =
            t->model.at(engagement_, -in.spindle_angle_rad, feed, w, t->edges);
        force_on_tool = sample.force_N;
        torque = sample.torque_Nm;
        signals_.cutting_teeth = sample.cutting_teeth;
        signals_.max_chip_thickness_m = sample.max_chip_thickness_m;
        signals_.feed_per_tooth_m = feed.norm();
        if (sample.cutting_teeth > 0) t->cutting_time_s += step_s_;
      }
    }
    if (t) {
      signals_.edge_factor = t->edges.edge_factor;
      signals_.cutting_factor = t->edges.cutting_factor;
    }
    signals_.engaged = engagement_.engaged();
    signals_.tool = in.tool;
  } else {
    signals_.engaged = false;
  }
  // Tool-tip mode under the force on the tool, held over the step; its delay line.
  if (!rigid_) {
    mode_x_.x = mode_x_.Ad * mode_x_.x + mode_x_.Bd * force_on_tool.x();
    mode_y_.x = mode_y_.Ad * mode_y_.x + mode_y_.Bd * force_on_tool.y();
    if (!std::isfinite(mode_x_.x(0)) || !std::isfinite(mode_y_.x(0))) {
      mode_x_.x.setZero();
      mode_y_.x.setZero();
      fail("the tool-tip vibration diverged");
    }
  }
  history_head_ = (history_head_ + 1) % history_.size();
  history_[history_head_] = path_now;
  signals_.tool_tip_deflection_m = {mode_x_.x(0), mode_y_.x(0)};
  const Eigen::Vector3d on_workpiece = -force_on_tool;
  signals_.force_on_workpiece_N = {on_workpiece.x(), on_workpiece.y(), on_workpiece.z()};
  signals_.torque_Nm = torque;
  measure(on_workpiece);
}

void CuttingProcess::measure(const Eigen::Vector3d& f) noexcept {
  const auto& d = definition_.dynamometer;
  for (int i = 0; i < 3; ++i) {
    dyn_filtered_N_[i] += dyn_alpha_ * (f(i) - dyn_filtered_N_[i]);
    double v = dyn_filtered_N_[i];
    if (d.noise_std_N > 0.0) v += d.noise_std_N * noise_.normal();
    v = std::clamp(v, -d.full_scale_N, d.full_scale_N);
    if (dyn_lsb_N_ > 0.0) v = std::round(v / dyn_lsb_N_) * dyn_lsb_N_;
    signals_.dynamometer_N[static_cast<std::size_t>(i)] = v;
  }
}

}  // namespace drivecal::sim
