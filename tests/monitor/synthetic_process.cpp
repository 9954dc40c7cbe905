#include "synthetic_process.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace drivecal::monitor::testing {
namespace {

using process::MotionKind;

struct Geometry {
  std::int64_t number;
  MotionKind motion;
  Eigen::Vector3d start_mm, end_mm;
  double speed_mm_per_s;
  Eigen::Vector3d centre_mm{0, 0, 0};  // arcs
  double load_scale = 0.0;             // load where engaged (x options.load_N)
  double engage_from_x_mm = -1e9;      // engaged where x >= this (N30)
};

std::vector<Geometry> geometry() {
  using V = Eigen::Vector3d;
  return {
      {10, MotionKind::kNone, V(0, 0, 5), V(0, 0, 5), 0.0},
      {20, MotionKind::kRapid, V(0, 0, 5), V(-10, 0, -2), 100.0},
      {30, MotionKind::kLinear, V(-10, 0, -2), V(50, 0, -2), 10.0, V(0, 0, 0), 1.0, 0.0},
      {40, MotionKind::kArcCcw, V(50, 0, -2), V(60, 10, -2), 10.0, V(50, 10, -2), 1.0},
      {50, MotionKind::kLinear, V(60, 10, -2), V(60, 40, -2), 20.0, V(0, 0, 0), 2.0},
      {30, MotionKind::kLinear, V(60, 40, -2), V(20, 40, -2), 10.0},
      {60, MotionKind::kNone, V(20, 40, -2), V(20, 40, -2), 0.0},
  };
}

double length_mm(const Geometry& g) {
  if (g.motion == MotionKind::kArcCcw || g.motion == MotionKind::kArcCw) {
    return 0.5 * std::numbers::pi * (g.start_mm - g.centre_mm).norm();  // quarter arcs only
  }
  return (g.end_mm - g.start_mm).norm();
}

Eigen::Vector3d point_mm(const Geometry& g, double s_mm) {
  const double L = length_mm(g);
  if (!(L > 0.0)) return g.start_mm;
  const double u = std::clamp(s_mm / L, 0.0, 1.0);
  if (g.motion == MotionKind::kArcCcw) {
    const Eigen::Vector3d r0 = g.start_mm - g.centre_mm;
    const double a0 = std::atan2(r0.y(), r0.x());
    const double a = a0 + u * 0.5 * std::numbers::pi;
    const double radius = r0.norm();
    return g.centre_mm + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return g.start_mm + u * (g.end_mm - g.start_mm);
}

}  // namespace

process::ProcessData synthetic_process(const SyntheticProcessOptions& o) {
  process::ProcessData data;
  auto& h = data.header;
  h.creator_version = "test";
  h.created_utc = "2026-12-13T00:00:00Z";
  h.program_name = "synthetic.nc";
  h.program_text = "N10 T1 M6\n";
  h.program_sha256 = std::string(64, '0');
  h.tool.id = 1;
  h.tool.diameter_m = 0.01;
  h.tool.flutes = o.flutes;
  h.tool.flute_length_m = 0.02;
  h.material.name = "test";
  h.stock.min_m = Eigen::Vector3d(0, -0.01, -0.02);
  h.stock.max_m = Eigen::Vector3d(0.1, 0.05, 0.0);
  h.raster_resolution_m = 2.5e-4;
  h.state_period_s = o.state_period_s;

  const auto geo = geometry();
  double t0 = 0.0, s_total = 0.0;
  std::size_t state = 0;
  data.states.flutes = o.flutes;
  for (std::size_t k = 0; k < geo.size(); ++k) {
    const Geometry& g = geo[k];
    process::ProcessBlock b;
    b.block_index = k;
    b.block_number = g.number;
    b.source_line = static_cast<int>(k + 1);
    b.motion = g.motion;
    b.start_m = g.start_mm * 1e-3;
    b.end_m = g.end_mm * 1e-3;
    b.length_m = length_mm(g) * 1e-3;
    b.s_total_start_m = s_total;
    b.feed_m_per_s = g.speed_mm_per_s * 1e-3;
    b.spindle_speed_rad_per_s = o.spindle_speed_rad_per_s;
    b.t_start_nominal_s = t0;
    b.duration_nominal_s = g.speed_mm_per_s > 0.0 ? length_mm(g) / g.speed_mm_per_s : 0.0;
    b.first_state = state;
    const double t1 = t0 + b.duration_nominal_s;
    for (;; ++state) {
      const double t = static_cast<double>(state) * o.state_period_s;
      if (t >= t1 - 1e-12) break;
      const double s_mm = (t - t0) * g.speed_mm_per_s;
      process::ProcessState st;
      st.t_nominal_s = t;
      st.block_index = k;
      st.block_number = g.number;
      st.s_in_block_m = s_mm * 1e-3;
      st.s_total_m = s_total + st.s_in_block_m;
      const Eigen::Vector3d p = point_mm(g, s_mm);
      st.position_m = p * 1e-3;
      const Eigen::Vector3d ahead = point_mm(g, s_mm + 1e-3) - p;
      st.path_direction =
          ahead.norm() > 0 ? Eigen::Vector3d(ahead.normalized()) : Eigen::Vector3d::Zero();
      st.path_velocity_m_per_s = g.speed_mm_per_s * 1e-3;
      st.spindle_speed_rad_per_s = o.spindle_speed_rad_per_s;
      st.feed_per_tooth_m = st.path_velocity_m_per_s * 2.0 * std::numbers::pi /
                            (o.flutes * o.spindle_speed_rad_per_s);
      // Entry ramp over 5 mm before engage_from_x_mm for N30.
      double share = 0.0;
      if (g.load_scale > 0.0) {
        share = g.engage_from_x_mm > -1e8
                    ? std::clamp((p.x() - (g.engage_from_x_mm - 5.0)) / 5.0, 0.0, 1.0)
                    : 1.0;
      }
      st.engaged = share > 0.0;
      const double load = g.load_scale * share * o.load_N;
      const double torque = g.load_scale * share * o.torque_Nm;
      st.axial_depth_m = st.engaged ? 2e-3 : 0.0;
      st.radial_depth_m = st.engaged ? 1e-2 * share : 0.0;
      st.mean_resultant_N = load;
      st.peak_resultant_N = 1.5 * load;
      st.mean_torque_Nm = torque;
      st.peak_torque_Nm = 1.5 * torque;
      st.mean_force_N = Eigen::Vector3d(load, 0.2 * load, 0.0);
      st.peak_force_N = 1.5 * st.mean_force_N;
      st.mean_power_W = torque * o.spindle_speed_rad_per_s;
      for (int j = 0; j < o.flutes; ++j) {
        st.tooth_mean_torque_Nm[j] = torque;
        st.tooth_mean_resultant_N[j] = load;
      }
      st.resultant_gain_N_per_m = st.engaged ? g.load_scale * share * o.gain_N_per_m : 0.0;
      st.torque_gain_Nm_per_m = st.engaged ? g.load_scale * share * o.gain_N_per_m * 0.01 : 0.0;
      data.states.append(st);
    }
    b.state_count = state - b.first_state;
    data.blocks.push_back(b);
    t0 = t1;
    s_total += b.length_m;
  }
  return data;
}

NominalPoint nominal_point(const process::ProcessData& data, double t) {
  static const std::vector<Geometry> geo = geometry();  // allocation-free after the first call
  NominalPoint out;
  for (std::size_t k = 0; k < data.blocks.size(); ++k) {
    const auto& b = data.blocks[k];
    const bool last = k + 1 == data.blocks.size();
    if (t < b.t_start_nominal_s + b.duration_nominal_s || last) {
      if (b.duration_nominal_s <= 0.0 && !last) continue;
      out.block_index = k;
      out.block_number = b.block_number;
      const double s_mm =
          std::clamp(t - b.t_start_nominal_s, 0.0, b.duration_nominal_s) * geo[k].speed_mm_per_s;
      out.position_m = point_mm(geo[k], s_mm) * 1e-3;
      return out;
    }
  }
  return out;
}

}  // namespace drivecal::monitor::testing
