#include "drivecal/machining/virtual_machining.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <deque>
#include <limits>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "drivecal/core/error.hpp"
#include "drivecal/core/version.hpp"
#include "drivecal/cutting/milling_force.hpp"
#include "drivecal/nc/interpolator.hpp"
#include "drivecal/process/process_block.hpp"
#include "drivecal/provenance/provenance.hpp"

namespace drivecal::machining {
namespace {

constexpr double kM_per_mm = 1.0e-3;
constexpr double kRad_per_s_per_rpm = 2.0 * std::numbers::pi / 60.0;
// A state that removes more than this from the z-map cuts (0.001 mm³, far below what the
// lightest finishing pass removes in one 5 ms period at the default raster).
constexpr double kCuttingVolume_m3 = 1.0e-12;
// A rapid or a stopped spindle removing more than this in one state is a collision (0.1 mm³):
// the raster cells on a wall the tool has just cut may be met again by a tool standing at the
// same place, which removes (numerically) nothing.
constexpr double kCollisionVolume_m3 = 1.0e-10;
// The summary's largest removal rate is averaged over this long (20 states at 5 ms).
constexpr double kMrrWindow_s = 0.1;
// XY speeds below this give no feed direction (standstill, plunges): the last one is kept.
constexpr double kMinXYSpeed_m_per_s = 1.0e-9;

void require(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw InputError(field + " " + what, "machining options");
}

// Line `line` (1-based) of the program text.
std::string_view source_line(std::string_view text, int line) {
  std::size_t begin = 0;
  for (int i = 1; i < line && begin <= text.size(); ++i) {
    const auto next = text.find('\n', begin);
    if (next == std::string_view::npos) return {};
    begin = next + 1;
  }
  const auto end = text.find('\n', begin);
  return text.substr(begin, end == std::string_view::npos ? std::string_view::npos : end - begin);
}

// 1-based column of the T word on a line (outside comments), 0 if none.
int tool_word_column(std::string_view line) {
  int depth = 0;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (c == ';') break;
    if (c == '(') ++depth;
    if (c == ')' && depth > 0) --depth;
    if (depth == 0 && (c == 'T' || c == 't')) return static_cast<int>(i) + 1;
  }
  return 0;
}

std::string block_where(const nc::Program& program, const nc::Block& block) {
  return program.source_name + ":" + std::to_string(block.line);
}

std::string block_name(const nc::Block& block) {
  return "block N" + std::to_string(block.block_number) + " (line " + std::to_string(block.line) +
         ")";
}

bool is_motion(nc::Motion m) {
  return m == nc::Motion::kRapid || m == nc::Motion::kLinear || m == nc::Motion::kArcCw ||
         m == nc::Motion::kArcCcw;
}

process::ToolDescription describe(const cutting::Tool& tool) {
  process::ToolDescription d;
  d.id = tool.id;
  d.name = tool.name;
  // The tool table's type names (docs/tools-format.md), as lib/process stores them.
  d.shape = tool.shape == cutting::ToolShape::kBullNoseEndMill ? "bull-nose" : "flat";
  d.diameter_m = tool.diameter_m;
  d.corner_radius_m = tool.corner_radius_m;
  d.flutes = tool.flutes;
  d.helix_angle_rad = tool.helix_angle_rad;
  d.flute_length_m = tool.flute_length_m;
  d.runout_m = tool.runout_m;
  d.runout_angle_rad = tool.runout_angle_rad;
  cutting::ToolTable one;
  one.tools.push_back(tool);
  const nlohmann::json table = cutting::to_json(one);
  if (table.contains("tools") && table["tools"].is_array() && !table["tools"].empty()) {
    d.json = table["tools"][0].dump();
  }
  return d;
}

process::MaterialDescription describe(const cutting::Material& material) {
  process::MaterialDescription d;
  d.name = material.name;
  const auto& k = material.coefficients;
  d.Ktc_N_per_m2 = k.Ktc_N_per_m2;
  d.Krc_N_per_m2 = k.Krc_N_per_m2;
  d.Kac_N_per_m2 = k.Kac_N_per_m2;
  d.Kte_N_per_m = k.Kte_N_per_m;
  d.Kre_N_per_m = k.Kre_N_per_m;
  d.Kae_N_per_m = k.Kae_N_per_m;
  d.source = material.source;
  return d;
}

// Whether a tool of radius r moving from a to b can touch the stock box at all (material is
// never above the stock top nor outside its XY extent).
bool may_touch(const workpiece::Stock& stock, double r, const Eigen::Vector3d& a,
               const Eigen::Vector3d& b) {
  if (std::min(a.z(), b.z()) >= stock.max_m.z()) return false;
  const Eigen::Vector2d lo = (a.head<2>().cwiseMin(b.head<2>()).array() - r).matrix();
  const Eigen::Vector2d hi = (a.head<2>().cwiseMax(b.head<2>()).array() + r).matrix();
  return hi.x() > stock.min_m.x() && lo.x() < stock.max_m.x() && hi.y() > stock.min_m.y() &&
         lo.y() < stock.max_m.y();
}

// Sum of the z-map heights over the cells a tool of radius r moving from a to b can reach.
class SweptRegion {
 public:
  SweptRegion(const workpiece::HeightField& field, double r, const Eigen::Vector3d& a,
              const Eigen::Vector3d& b) {
    const auto& h = field.heights_m();
    const double res = field.resolution_m();
    const Eigen::Vector2d origin = field.stock().min_m.head<2>();
    const Eigen::Vector2d lo = (a.head<2>().cwiseMin(b.head<2>()).array() - r - res).matrix();
    const Eigen::Vector2d hi = (a.head<2>().cwiseMax(b.head<2>()).array() + r + res).matrix();
    const int c0 = std::clamp(static_cast<int>(std::floor((lo.x() - origin.x()) / res)), 0, h.cols);
    const int c1 = std::clamp(static_cast<int>(std::ceil((hi.x() - origin.x()) / res)), 0, h.cols);
    const int r0 = std::clamp(static_cast<int>(std::floor((lo.y() - origin.y()) / res)), 0, h.rows);
    const int r1 = std::clamp(static_cast<int>(std::ceil((hi.y() - origin.y()) / res)), 0, h.rows);
    rect_ = cv::Rect(c0, r0, c1 - c0, r1 - r0);
    cell_area_m2_ = res * res;
  }
  double sum(const workpiece::HeightField& field) const {
    if (rect_.area() <= 0) return 0.0;
    return cv::sum(field.heights_m()(rect_))[0];
  }
  double cell_area_m2() const { return cell_area_m2_; }

 private:
  cv::Rect rect_;
  double cell_area_m2_ = 0.0;
};

// Largest uncut chip thickness h = f_t · u(θ) over the engaged angles (the chip thickness of
// docs/cutting-model.md without runout): |f_t| where the feed direction lies inside an engaged
// interval, else the larger end.
double max_chip_thickness_m(const cutting::Engagement& e, const Eigen::Vector2d& f_t) {
  const double f = f_t.norm();
  if (f <= 0.0 || !e.engaged()) return 0.0;
  const double theta_f = std::atan2(f_t.y(), f_t.x());
  double best = 0.0;
  for (std::size_t s = 0; s < e.slice_count; ++s) {
    const auto& slice = e.slices[s];
    for (std::size_t i = 0; i < slice.interval_count; ++i) {
      const auto& iv = slice.intervals[i];
      double d = std::remainder(theta_f - iv.begin_rad, 2.0 * std::numbers::pi);
      if (d < 0.0) d += 2.0 * std::numbers::pi;
      if (d <= iv.end_rad - iv.begin_rad) return f;
      best = std::max(
          {best, f * std::cos(iv.begin_rad - theta_f), f * std::cos(iv.end_rad - theta_f)});
    }
  }
  return best;
}

}  // namespace

void MachiningOptions::validate() const {
  require(std::isfinite(resolution_m) && resolution_m >= 1.0e-5 && resolution_m <= 5.0e-3,
          "resolution_m", "must be within 0.01 mm .. 5 mm");
  require(axial_slices >= 1 && axial_slices <= static_cast<int>(cutting::Engagement::kMaxSlices),
          "axial_slices", "must be within 1 .. 64");
  require(samples_per_tooth >= 4 && samples_per_tooth <= 1024, "samples_per_tooth",
          "must be within 4 .. 1024");
  require(std::isfinite(state_period_s) && state_period_s >= 1.0e-4 && state_period_s <= 1.0,
          "state_period_s", "must be within 0.1 ms .. 1 s");
  require(!start_mm || start_mm->allFinite(), "start_mm", "must be finite");
  require(max_states >= 1, "max_states", "must be >= 1");
  limits.validate();
}

int program_tool(const nc::Program& program) {
  for (const auto& b : program.blocks) {
    if (b.tool) return *b.tool;
  }
  return 0;
}

std::string SimulationSummary::brief_report() const {
  std::ostringstream out;
  char line[160];
  std::snprintf(line, sizeof line, "blocks            %zu (%zu moves, %zu cutting)\n", blocks,
                motion_blocks, cutting_blocks);
  out << line;
  std::snprintf(line, sizeof line, "machining time    %.2f s at 100 %% override (%zu states)\n",
                machining_time_s, states);
  out << line;
  std::snprintf(line, sizeof line, "cutting time      %.2f s\n", cutting_time_s);
  out << line;
  std::snprintf(line, sizeof line, "path length       %.1f mm\n", path_length_m * 1e3);
  out << line;
  std::snprintf(line, sizeof line, "max force |Fxy|   %.1f N (peak), %.1f N (mean per rev)\n",
                max_resultant_N, max_mean_resultant_N);
  out << line;
  std::snprintf(line, sizeof line, "max force |Fz|    %.1f N (peak)\n", max_abs_fz_N);
  out << line;
  std::snprintf(line, sizeof line, "max torque        %.2f N·m (peak)\n", max_torque_Nm);
  out << line;
  std::snprintf(line, sizeof line, "max power         %.3f kW (mean per rev)\n",
                max_power_W * 1e-3);
  out << line;
  std::snprintf(line, sizeof line, "removed volume    %.2f cm³ (max MRR %.2f cm³/min)\n",
                removed_volume_m3 * 1e6, max_mrr_m3_per_s * 1e6 * 60.0);
  out << line;
  return out.str();
}

SimulationResult simulate(const nc::Program& program, std::string_view program_text,
                          const cutting::ToolTable& tools, int tool_id,
                          const cutting::Material& material, const workpiece::Stock& stock,
                          const MachiningOptions& options) {
  options.validate();
  stock.validate("stock");
  material.coefficients.validate("material " + material.name);
  const cutting::Tool& tool = tools.find(tool_id, "tool table");
  tool.validate("tool T" + std::to_string(tool_id));
  if (static_cast<std::size_t>(tool.flutes) > cutting::kMaxFlutes) {
    throw InputError("tool T" + std::to_string(tool_id) + " has " + std::to_string(tool.flutes) +
                         " flutes, more than the force model's " +
                         std::to_string(cutting::kMaxFlutes),
                     "tool table");
  }
  for (const auto& b : program.blocks) {
    if (b.tool && *b.tool != tool_id) {
      const int column = tool_word_column(source_line(program_text, b.line));
      throw InputError("the program calls tool T" + std::to_string(*b.tool) +
                           ", the simulation is for tool T" + std::to_string(tool_id),
                       block_where(program, b) + (column > 0 ? ":" + std::to_string(column) : ""),
                       "give --tool " + std::to_string(*b.tool) +
                           " (one simulation runs one tool; split multi-tool programs)");
    }
  }

  // Start: where the first positioning move goes (the program starts there), unless given.
  Eigen::Vector3d start_mm = Eigen::Vector3d::Zero();
  if (options.start_mm) {
    start_mm = *options.start_mm;
  } else {
    const auto first = std::find_if(program.blocks.begin(), program.blocks.end(),
                                    [](const nc::Block& b) { return is_motion(b.motion); });
    if (first == program.blocks.end()) {
      throw InputError("the program has no motion block", program.source_name,
                       "a part program needs G0/G1/G2/G3 moves");
    }
    start_mm = first->end_mm;
  }

  nc::Interpolator interpolator(program, options.limits, start_mm);
  const nc::Program& run = interpolator.program();  // first move re-based to start_mm
  const std::size_t n_blocks = run.blocks.size();

  // Blocks table: geometry and programmed values; times and state ranges filled below.
  std::vector<process::ProcessBlock> blocks(n_blocks);
  {
    double s_m = 0.0;
    bool spindle_on = false;
    for (std::size_t i = 0; i < n_blocks; ++i) {
      const nc::Block& b = run.blocks[i];
      auto& pb = blocks[i];
      pb.block_index = i;
      pb.block_number = b.block_number;
      pb.source_line = b.line;
      pb.motion = static_cast<process::MotionKind>(static_cast<int>(b.motion));
      pb.start_m = b.start_mm * kM_per_mm;
      pb.end_m = b.end_mm * kM_per_mm;
      pb.length_m = b.length_mm() * kM_per_mm;
      pb.s_total_start_m = s_m;
      s_m += pb.length_m;
      pb.feed_m_per_s = b.feed_mm_per_min * kM_per_mm / 60.0;
      if (b.spindle == nc::SpindleCommand::kCw || b.spindle == nc::SpindleCommand::kCcw) {
        spindle_on = true;
      }
      if (b.spindle == nc::SpindleCommand::kStop) spindle_on = false;
      pb.spindle_speed_rad_per_s = spindle_on ? run.spindle_rpm_at(i) * kRad_per_s_per_rpm : 0.0;
    }
  }

  workpiece::HeightField field(stock, options.resolution_m);
  const cutting::MillingForceModel model(tool, material.coefficients);
  workpiece::EngagementOptions engagement_options;
  engagement_options.axial_slices = options.axial_slices;
  engagement_options.validate("machining options");
  auto engagement = std::make_unique<cutting::Engagement>();

  process::ProcessData data;
  auto& header = data.header;
  header.creator = "drivecal virtual";
  header.creator_version = kVersion;
  header.created_utc = provenance::utc_now_iso8601();
  header.program_name = program.source_name;
  header.program_text = std::string(program_text);
  header.program_sha256 = provenance::sha256_hex(program_text, "program text");
  header.tool = describe(tool);
  header.material = describe(material);
  header.stock.min_m = stock.min_m;
  header.stock.max_m = stock.max_m;
  header.raster_resolution_m = options.resolution_m;
  header.state_period_s = options.state_period_s;
  header.samples_per_tooth = options.samples_per_tooth;
  {
    nlohmann::json o;
    o["model"] = "drivecal virtual machining (docs/virtual-machining.md)";
    o["resolution_mm"] = options.resolution_m * 1e3;
    o["axial_slices"] = options.axial_slices;
    o["samples_per_tooth"] = options.samples_per_tooth;
    o["state_period_s"] = options.state_period_s;
    o["start_mm"] = {start_mm.x(), start_mm.y(), start_mm.z()};
    o["feed_override"] = 1.0;
    o["rapid_override"] = 1.0;
    const auto& l = options.limits;
    o["interpolator"] = {{"max_acceleration_mm_per_s2", l.max_acceleration_mm_per_s2},
                         {"jerk_filter_time_s", l.jerk_filter_time_s},
                         {"rapid_mm_per_min", l.rapid_mm_per_min},
                         {"max_feed_mm_per_min", l.max_feed_mm_per_min},
                         {"corner_angle_deg", l.corner_angle_deg},
                         {"max_step_s", l.max_step_s}};
    header.options_json = o.dump();
  }
  int spindle_direction = 0;
  for (const auto& b : program.blocks) {
    if (b.spindle == nc::SpindleCommand::kCw) spindle_direction = 1;
    if (b.spindle == nc::SpindleCommand::kCcw) spindle_direction = -1;
    if (spindle_direction != 0) break;
  }
  header.spindle_direction = spindle_direction;

  auto& states = data.states;
  states.flutes = tool.flutes;
  {
    // Rough size: the program at its programmed feeds, plus margin.
    double t_estimate_s = 0.0;
    for (const auto& b : run.blocks) {
      const double f =
          b.motion == nc::Motion::kRapid ? options.limits.rapid_mm_per_min : b.feed_mm_per_min;
      if (b.length_mm() > 0.0 && f > 0.0) t_estimate_s += b.length_mm() / (f / 60.0);
      t_estimate_s += b.dwell_s;
    }
    const double rows = 1.2 * t_estimate_s / options.state_period_s + 16.0;
    states.reserve(
        static_cast<std::size_t>(std::min(rows, static_cast<double>(options.max_states))));
  }

  const int substeps = std::max(
      1, static_cast<int>(std::ceil(options.state_period_s / options.limits.max_step_s - 1e-9)));
  const double dt_s = options.state_period_s / substeps;
  const double reach_m = tool.radius_m() + tool.runout_m;
  const int flutes = tool.flutes;

  std::vector<double> block_start_s(n_blocks, std::numeric_limits<double>::quiet_NaN());
  const double settle_s = options.limits.jerk_filter_time_s + dt_s;
  std::deque<double> mrr_window;
  double mrr_window_sum = 0.0;
  const auto mrr_window_states =
      static_cast<std::size_t>(std::max(1.0, std::round(kMrrWindow_s / options.state_period_s)));
  // Nominal time the spindle state (direction, turning or not) last changed.
  double spindle_changed_s = -std::numeric_limits<double>::infinity();
  int spindle_state = 0;  // direction while turning, 0 stopped
  std::vector<bool> block_cuts(n_blocks, false);
  SimulationSummary summary;
  Eigen::Vector3d previous_m = start_mm * kM_per_mm;
  Eigen::Vector2d feed_direction(1.0, 0.0);

  // One state at nominal time t from the setpoint: engagement at the new position, then the
  // sweep from the previous one (workpiece/height_field.hpp), then the forces.
  auto add_state = [&](double t_s, const nc::Setpoint& sp) {
    const Eigen::Vector3d position_m = sp.position_mm * kM_per_mm;
    const Eigen::Vector3d velocity_m_per_s = sp.velocity_mm_per_s * kM_per_mm;
    const Eigen::Vector2d v_xy = velocity_m_per_s.head<2>();
    if (v_xy.norm() > kMinXYSpeed_m_per_s) {
      feed_direction = v_xy.normalized();
    } else {
      const Eigen::Vector2d step = (position_m - previous_m).head<2>();
      if (step.norm() > 1e-12) feed_direction = step.normalized();
    }
    const std::size_t bi = std::min(sp.block_index, n_blocks - 1);
    const nc::Block& block = run.blocks[bi];

    process::ProcessState s;
    s.t_nominal_s = t_s;
    s.block_index = bi;
    s.block_number = block.block_number;
    s.s_in_block_m = std::clamp(sp.path_length_in_block_mm * kM_per_mm, 0.0, blocks[bi].length_m);
    s.s_total_m = blocks[bi].s_total_start_m + s.s_in_block_m;
    s.position_m = position_m;
    const double speed = velocity_m_per_s.norm();
    s.path_velocity_m_per_s = speed;
    if (speed > kMinXYSpeed_m_per_s) s.path_direction = velocity_m_per_s / speed;
    const double rpm = sp.spindle_direction != 0 ? sp.spindle_rpm : 0.0;
    s.spindle_speed_rad_per_s = rpm * kRad_per_s_per_rpm;

    double removed_m3 = 0.0;
    engagement->slice_count = 0;
    engagement->axial_depth_m = 0.0;
    engagement->radial_depth_m = 0.0;
    engagement->entry_angle_rad = 0.0;
    engagement->exit_angle_rad = 0.0;
    if (may_touch(stock, reach_m, previous_m, position_m)) {
      if (may_touch(stock, reach_m, position_m, position_m)) {
        field.engagement(tool, position_m, feed_direction, engagement_options, *engagement);
      }
      const SweptRegion region(field, reach_m, previous_m, position_m);
      const double before = region.sum(field);
      try {
        field.sweep(tool, previous_m, position_m);
      } catch (const InputError& e) {
        throw InputError(e.what_part() + " (" + block_name(block) + ")",
                         block_where(program, block),
                         "the program cuts deeper than the stock: check --stock (Z0 is the "
                         "bottom) and the block's Z");
      }
      removed_m3 = std::max(0.0, (before - region.sum(field)) * region.cell_area_m2());
    }
    // The setpoint is the planner's path through the jerk filter (a moving average over
    // jerk_filter_time_s): in the first filter time of a block, or after a spindle change, the
    // tool still finishes the previous block's motion. Collisions are judged once the position
    // is entirely the current block's (with the current spindle state).
    const bool settled =
        t_s - block_start_s[bi] >= settle_s - 1e-12 && t_s - spindle_changed_s >= settle_s - 1e-12;
    if (settled && removed_m3 > kCollisionVolume_m3) {
      if (block.motion == nc::Motion::kRapid) {
        throw InputError("a rapid move (G0) cuts material (" + block_name(block) + ")",
                         block_where(program, block),
                         "position above the stock with G0 and cut with G1/G2/G3, or check "
                         "--stock");
      }
      if (sp.spindle_direction == 0 || sp.spindle_rpm <= 0.0) {
        throw InputError(
            "the tool cuts material with the spindle stopped (" + block_name(block) + ")",
            block_where(program, block), "program S and M3 before the first cut");
      }
      if (sp.spindle_direction < 0) {
        throw InputError("the tool cuts with the spindle turning counter-clockwise (M4) (" +
                             block_name(block) + "); the force model covers M3 only",
                         block_where(program, block), "use M3 with right-hand cutters");
      }
    }
    if (removed_m3 > kCuttingVolume_m3) {
      block_cuts[bi] = true;
      summary.cutting_time_s += options.state_period_s;
    }
    s.mrr_m3_per_s = removed_m3 / options.state_period_s;

    if (engagement->engaged()) {
      s.engaged = true;
      s.axial_depth_m = engagement->axial_depth_m;
      s.radial_depth_m = engagement->radial_depth_m;
      s.entry_angle_rad = engagement->entry_angle_rad;
      s.exit_angle_rad = engagement->exit_angle_rad;
      if (rpm > 0.0 && sp.spindle_direction > 0) {
        const double rev_per_s = rpm / 60.0;
        const Eigen::Vector2d f_t = v_xy / (flutes * rev_per_s);  // feed per tooth (m)
        s.feed_per_tooth_m = f_t.norm();
        s.max_chip_thickness_m = max_chip_thickness_m(*engagement, f_t);
        const cutting::RevolutionForces rev = model.revolution(
            *engagement, f_t, s.spindle_speed_rad_per_s, options.samples_per_tooth, 0.0);
        s.mean_force_N = -rev.mean_force_N;  // on the workpiece
        s.peak_force_N = -rev.peak_force_N;
        s.mean_resultant_N = rev.mean_resultant_N;
        s.peak_resultant_N = std::max(rev.peak_resultant_N, rev.mean_resultant_N);
        s.mean_torque_Nm = rev.mean_torque_Nm;
        s.peak_torque_Nm = std::max(rev.peak_torque_Nm, rev.mean_torque_Nm);
        s.mean_power_W = rev.mean_power_W;
        for (int j = 0; j < flutes; ++j) {
          s.tooth_mean_torque_Nm[j] = rev.tooth_mean_torque_Nm[j];
          s.tooth_mean_resultant_N[j] = rev.tooth_mean_resultant_N[j];
        }
        s.resultant_gain_N_per_m = std::max(0.0, rev.resultant_gain_N_per_m);
        s.torque_gain_Nm_per_m = rev.torque_gain_Nm_per_m;
      }
    } else if (rpm > 0.0) {
      s.feed_per_tooth_m = v_xy.norm() / (flutes * rpm / 60.0);
    }
    summary.max_resultant_N = std::max(summary.max_resultant_N, s.peak_resultant_N);
    summary.max_mean_resultant_N = std::max(summary.max_mean_resultant_N, s.mean_resultant_N);
    summary.max_abs_fz_N = std::max(summary.max_abs_fz_N, std::abs(s.peak_force_N.z()));
    summary.max_torque_Nm = std::max(summary.max_torque_Nm, s.peak_torque_Nm);
    summary.max_power_W = std::max(summary.max_power_W, s.mean_power_W);
    // Largest MRR as a moving average over kMrrWindow_s: one state's removal is quantised to
    // whole raster cells.
    mrr_window.push_back(s.mrr_m3_per_s);
    mrr_window_sum += s.mrr_m3_per_s;
    if (mrr_window.size() > mrr_window_states) {
      mrr_window_sum -= mrr_window.front();
      mrr_window.pop_front();
    }
    summary.max_mrr_m3_per_s =
        std::max(summary.max_mrr_m3_per_s, mrr_window_sum / static_cast<double>(mrr_window.size()));
    states.append(s);
    previous_m = position_m;
  };

  std::size_t current_block = interpolator.setpoint().block_index;
  for (std::size_t b = 0; b <= std::min(current_block, n_blocks - 1) && n_blocks > 0; ++b) {
    block_start_s[b] = 0.0;
  }
  if (n_blocks > 0) add_state(0.0, interpolator.setpoint());
  double t_s = 0.0;
  std::size_t k = 0;
  while (n_blocks > 0 && !interpolator.finished()) {
    for (int j = 0; j < substeps; ++j) {
      const nc::Setpoint& sp = interpolator.step(dt_s, 1.0, 1.0);
      const double t_sub_s = static_cast<double>(k) * options.state_period_s + (j + 1) * dt_s;
      while (current_block < sp.block_index && current_block + 1 < n_blocks) {
        block_start_s[++current_block] = t_sub_s;
      }
      const int state = sp.spindle_rpm > 0.0 ? sp.spindle_direction : 0;
      if (state != spindle_state) {
        spindle_state = state;
        spindle_changed_s = t_sub_s;
      }
      if (sp.finished) break;
    }
    ++k;
    t_s = static_cast<double>(k) * options.state_period_s;
    if (states.size() >= options.max_states) {
      throw InputError(
          "the program runs longer than " + std::to_string(options.max_states) + " states (" +
              std::to_string(static_cast<double>(options.max_states) * options.state_period_s) +
              " s at 100 %)",
          program.source_name, "raise max_states or the state period");
    }
    add_state(t_s, interpolator.setpoint());
  }

  // Block times; blocks after the program end (M30) start at the end and last 0.
  for (std::size_t b = 0; b < n_blocks; ++b) {
    if (std::isnan(block_start_s[b])) block_start_s[b] = t_s;
  }
  for (std::size_t b = 0; b < n_blocks; ++b) {
    blocks[b].t_start_nominal_s = block_start_s[b];
    const double end = b + 1 < n_blocks ? block_start_s[b + 1] : t_s;
    blocks[b].duration_nominal_s = std::max(0.0, end - block_start_s[b]);
  }
  // State ranges (the writer recomputes them; they make the in-memory data valid too).
  {
    std::size_t i = 0;
    for (std::size_t b = 0; b < n_blocks; ++b) {
      while (i < states.size() && states.block_index[i] < b) ++i;
      blocks[b].first_state = i;
      std::size_t count = 0;
      while (i + count < states.size() && states.block_index[i + count] == b) ++count;
      blocks[b].state_count = count;
    }
  }
  data.blocks = std::move(blocks);

  summary.removed_volume_m3 = field.removed_volume_m3();
  if (!(summary.removed_volume_m3 > 0.0)) {
    std::ostringstream hint;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (const auto& b : run.blocks) {
      if (b.motion == nc::Motion::kLinear || b.motion == nc::Motion::kArcCw ||
          b.motion == nc::Motion::kArcCcw) {
        lo = lo.cwiseMin(b.start_mm.cwiseMin(b.end_mm));
        hi = hi.cwiseMax(b.start_mm.cwiseMax(b.end_mm));
      }
    }
    hint << "the stock is X" << stock.min_m.x() * 1e3 << "..X" << stock.max_m.x() * 1e3 << " Y"
         << stock.min_m.y() * 1e3 << "..Y" << stock.max_m.y() * 1e3 << " Z" << stock.min_m.z() * 1e3
         << "..Z" << stock.max_m.z() * 1e3 << " mm";
    if (lo.allFinite()) {
      hint << ", the feed moves span X" << lo.x() << "..X" << hi.x() << " Y" << lo.y() << "..Y"
           << hi.y() << " Z" << lo.z() << "..Z" << hi.z() << " mm (tool tip)";
    }
    hint << ": check --stock against the program";
    throw InputError("the tool never meets the stock: nothing is cut", program.source_name,
                     hint.str());
  }
  summary.blocks = n_blocks;
  for (std::size_t b = 0; b < n_blocks; ++b) {
    if (is_motion(run.blocks[b].motion) && run.blocks[b].length_mm() > 0.0) ++summary.motion_blocks;
    if (block_cuts[b]) ++summary.cutting_blocks;
  }
  summary.states = states.size();
  summary.machining_time_s = t_s;
  summary.path_length_m = states.empty() ? 0.0 : states.s_total_m.back();

  data.validate(program.source_name);
  return SimulationResult{std::move(data), summary, std::move(field)};
}

}  // namespace drivecal::machining
