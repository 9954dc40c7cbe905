// The z-map raster: construction, tool sweep and volumes (docs/workpiece.md). The engagement
// query is in engagement.cpp.

#include "drivecal/workpiece/height_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "drivecal/core/error.hpp"
#include "sweep_kernels.hpp"

namespace drivecal::workpiece {

namespace {

// Tips down to this far below the stock bottom still count as "at the bottom" (cutting through).
constexpr double kBottomTolerance_m = 1e-6;
// Moves whose Z change is below this are level moves (exact bull-nose envelope).
constexpr double kLevelTolerance_m = 1e-9;
// Long moves are swept in chunks of at most this XY length (cells, or 2 tool radii if longer) so
// that each region of interest stays compact; the union of the chunks is the exact envelope.
constexpr double kChunkCells = 64.0;
// Bull-nose ramps: the corner is a staircase of flat cylinders whose steps are at most this long
// along the corner arc (cells): height and radius errors below half a cell.
constexpr double kStaircaseStepCells = 0.5;

std::string mm3(const Eigen::Vector3d& p_m) {
  char text[96];
  std::snprintf(text, sizeof text, "(%.3f, %.3f, %.3f) mm", p_m.x() * 1e3, p_m.y() * 1e3,
                p_m.z() * 1e3);
  return text;
}

bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }

void check_tool_geometry(const cutting::Tool& tool) {
  const double r = tool.radius_m();
  if (!(std::isfinite(r) && r > 0.0)) {
    throw InputError("tool diameter must be positive", "tool " + std::to_string(tool.id),
                     "check diameter_mm in the tool table");
  }
  if (tool.shape == cutting::ToolShape::kBullNoseEndMill &&
      !(tool.corner_radius_m > 0.0 && tool.corner_radius_m < r)) {
    throw InputError("bull-nose corner radius must be in (0, D/2)",
                     "tool " + std::to_string(tool.id), "check corner_radius_mm");
  }
}

// Distance (same units as the inputs) from segment a-b to the axis-aligned box [lo, hi].
double segment_box_distance(Eigen::Vector2d a, Eigen::Vector2d b, const Eigen::Vector2d& lo,
                            const Eigen::Vector2d& hi) {
  const auto inside = [&](const Eigen::Vector2d& p) {
    return p.x() >= lo.x() && p.x() <= hi.x() && p.y() >= lo.y() && p.y() <= hi.y();
  };
  if (inside(a) || inside(b)) return 0.0;
  // Liang-Barsky clip: does the segment cross the box?
  double t0 = 0.0;
  double t1 = 1.0;
  const Eigen::Vector2d d = b - a;
  bool crosses = true;
  for (int k = 0; k < 2 && crosses; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (a[k] < lo[k] || a[k] > hi[k]) crosses = false;
      continue;
    }
    double ta = (lo[k] - a[k]) / d[k];
    double tb = (hi[k] - a[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) crosses = false;
  }
  if (crosses) return 0.0;
  const auto point_box = [&](const Eigen::Vector2d& p) {
    const Eigen::Vector2d q = p.cwiseMax(lo).cwiseMin(hi);
    return (p - q).norm();
  };
  const auto point_segment = [&](const Eigen::Vector2d& p) {
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (a + t * d - p).norm();
  };
  double best = std::min(point_box(a), point_box(b));
  const Eigen::Vector2d corners[4] = {lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}};
  for (const auto& c : corners) best = std::min(best, point_segment(c));
  return best;
}

}  // namespace

// One chunk of a move, in cell units relative to the raster (cell (r, c) centre at (c, r)).
struct HeightField::Segment {
  Eigen::Vector2d a_cells;
  Eigen::Vector2d b_cells;
  double za_m = 0.0;
  double zb_m = 0.0;
};

void Stock::validate(const std::string& where) const {
  if (!min_m.allFinite() || !max_m.allFinite()) {
    throw InputError("stock corners must be finite", where, "give X0,Y0,Z0,X1,Y1,Z1 in mm");
  }
  static const char* const kAxes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    if (!(max_m[k] > min_m[k])) {
      throw InputError(std::string("stock is empty or inverted along ") + kAxes[k] + " (min " +
                           std::to_string(min_m[k] * 1e3) + " mm, max " +
                           std::to_string(max_m[k] * 1e3) + " mm)",
                       where, "the second corner must be above the first on every axis");
    }
  }
}

double Stock::volume_m3() const noexcept {
  const Eigen::Vector3d e = (max_m - min_m).cwiseMax(0.0);
  return e.x() * e.y() * e.z();
}

void EngagementOptions::validate(const std::string& where) const {
  if (axial_slices < 1 || axial_slices > static_cast<int>(cutting::Engagement::kMaxSlices)) {
    throw InputError("axial_slices must be in [1, " +
                         std::to_string(cutting::Engagement::kMaxSlices) + "], got " +
                         std::to_string(axial_slices),
                     where + ".axial_slices");
  }
  if (!(std::isfinite(angular_resolution_rad) && angular_resolution_rad >= 0.0 &&
        angular_resolution_rad < std::numbers::pi)) {
    throw InputError("angular_resolution_rad must be in [0, pi)", where + ".angular_resolution_rad",
                     "0 derives it from the raster");
  }
}

HeightField::HeightField(const Stock& stock, double resolution_m)
    : stock_(stock), resolution_m_(resolution_m) {
  stock_.validate("height field stock");
  if (!(std::isfinite(resolution_m) && resolution_m > 0.0)) {
    throw InputError("resolution must be positive", "height field resolution",
                     "default " + std::to_string(kDefaultResolution_m * 1e3) + " mm");
  }
  const Eigen::Vector3d extent = stock_.max_m - stock_.min_m;
  const double cols_d = std::max(1.0, std::round(extent.x() / resolution_m));
  const double rows_d = std::max(1.0, std::round(extent.y() / resolution_m));
  if (cols_d * rows_d > static_cast<double>(kMaxCells)) {
    throw InputError("raster of " + std::to_string(static_cast<long long>(cols_d)) + " x " +
                         std::to_string(static_cast<long long>(rows_d)) + " cells is too large",
                     "height field resolution", "use a coarser resolution or a smaller stock");
  }
  heights_m_.create(static_cast<int>(rows_d), static_cast<int>(cols_d));
  heights_m_.setTo(static_cast<float>(stock_.max_m.z()));
  bin_material_.assign(detail::kMaxAngleBins * cutting::Engagement::kMaxSlices, 0.0F);
  bin_ring_.assign(detail::kMaxAngleBins, 0.0F);
  bin_cut_.assign(detail::kMaxAngleBins * cutting::Engagement::kMaxSlices, 0.0F);
  bin_state_.assign(detail::kMaxAngleBins, 0);
}

HeightField::HeightField(const HeightField& other)
    : stock_(other.stock_),
      resolution_m_(other.resolution_m_),
      heights_m_(other.heights_m_.clone()),
      bin_material_(other.bin_material_),
      bin_ring_(other.bin_ring_),
      bin_cut_(other.bin_cut_),
      bin_state_(other.bin_state_) {}

HeightField& HeightField::operator=(const HeightField& other) {
  if (this != &other) {
    HeightField copy(other);
    *this = std::move(copy);
  }
  return *this;
}

double HeightField::resolution_m() const noexcept { return resolution_m_; }
const Stock& HeightField::stock() const noexcept { return stock_; }
const cv::Mat1f& HeightField::heights_m() const noexcept { return heights_m_; }
int HeightField::rows() const noexcept { return heights_m_.rows; }
int HeightField::cols() const noexcept { return heights_m_.cols; }

Eigen::Vector2d HeightField::cell_centre_m(int row, int col) const noexcept {
  return {stock_.min_m.x() + (col + 0.5) * resolution_m_,
          stock_.min_m.y() + (row + 0.5) * resolution_m_};
}

double HeightField::height_at_m(const Eigen::Vector2d& xy_m) const noexcept {
  const double c = std::floor((xy_m.x() - stock_.min_m.x()) / resolution_m_);
  const double r = std::floor((xy_m.y() - stock_.min_m.y()) / resolution_m_);
  if (!(c >= 0.0 && r >= 0.0 && c < heights_m_.cols && r < heights_m_.rows)) {
    return stock_.min_m.z();
  }
  return heights_m_(static_cast<int>(r), static_cast<int>(c));
}

double HeightField::initial_volume_m3() const noexcept {
  // With the top height as stored (float), so that removed_volume_m3() starts at exactly 0.
  const double top_m = static_cast<float>(stock_.max_m.z());
  return static_cast<double>(heights_m_.total()) * resolution_m_ * resolution_m_ *
         (top_m - stock_.min_m.z());
}

double HeightField::material_volume_m3() const noexcept {
  const double sum_m = cv::sum(heights_m_)[0];
  return (sum_m - static_cast<double>(heights_m_.total()) * stock_.min_m.z()) * resolution_m_ *
         resolution_m_;
}

double HeightField::removed_volume_m3() const noexcept {
  return initial_volume_m3() - material_volume_m3();
}

void HeightField::ensure_scratch(int rows, int cols) const {
  if (grid_x_.rows >= rows && grid_x_.cols >= cols) return;
  const int r = std::max(rows, grid_x_.rows);
  const int c = std::max(cols, grid_x_.cols);
  // Local cell-coordinate grids: grid_x_(i, j) = j, grid_y_(i, j) = i.
  cv::Mat1f row(1, c);
  for (int j = 0; j < c; ++j) row(0, j) = static_cast<float>(j);
  cv::Mat1f column(r, 1);
  for (int i = 0; i < r; ++i) column(i, 0) = static_cast<float>(i);
  cv::repeat(row, r, 1, grid_x_);
  cv::repeat(column, 1, c, grid_y_);
  far_.create(r, c);
  far_.setTo(detail::kFar_m);
  for (auto& m : scratch_f_) m.create(r, c, CV_32F);
  for (auto& m : scratch_mask_) m.create(r, c, CV_8U);
}

void HeightField::check_bottom(const cutting::Tool& tool, const Eigen::Vector3d& from_tip_m,
                               const Eigen::Vector3d& to_tip_m) const {
  const double bottom_m = stock_.min_m.z() - kBottomTolerance_m;
  const double za = from_tip_m.z();
  const double zb = to_tip_m.z();
  if (std::min(za, zb) >= bottom_m) return;
  // The part of the move where the tip is below the bottom: t in [t0, t1].
  double t0 = 0.0;
  double t1 = 1.0;
  if (std::abs(zb - za) > 0.0) {
    const double t_cross = (bottom_m - za) / (zb - za);
    if (za < bottom_m) {
      t1 = std::clamp(t_cross, 0.0, 1.0);
    } else {
      t0 = std::clamp(t_cross, 0.0, 1.0);
    }
  }
  const Eigen::Vector3d p0 = from_tip_m + t0 * (to_tip_m - from_tip_m);
  const Eigen::Vector3d p1 = from_tip_m + t1 * (to_tip_m - from_tip_m);
  // Footprint radius where the tool's lower surface is below the bottom at the deepest point.
  const double depth_m = bottom_m - std::min(za, zb);
  const double r = tool.radius_m();
  double footprint_m = r;
  if (tool.shape == cutting::ToolShape::kBullNoseEndMill && depth_m < tool.corner_radius_m) {
    const double rc = tool.corner_radius_m;
    footprint_m = r - rc + std::sqrt(std::max(0.0, rc * rc - (rc - depth_m) * (rc - depth_m)));
  }
  // Cell centres of the raster span [min + res/2, min + (n - 1/2) res].
  const Eigen::Vector2d lo = cell_centre_m(0, 0);
  const Eigen::Vector2d hi = cell_centre_m(heights_m_.rows - 1, heights_m_.cols - 1);
  if (segment_box_distance(p0.head<2>(), p1.head<2>(), lo, hi) <= footprint_m) {
    const Eigen::Vector3d deepest = za < zb ? from_tip_m : to_tip_m;
    throw InputError(
        "tool cuts below the stock bottom at z = " + std::to_string(stock_.min_m.z() * 1e3) +
            " mm (tip reaches " + mm3(deepest) + ")",
        "move from " + mm3(from_tip_m) + " to " + mm3(to_tip_m),
        "the stock bottom is the fixture: keep the tip at or above it");
  }
}

void HeightField::sweep(const cutting::Tool& tool, const Eigen::Vector3d& from_tip_m,
                        const Eigen::Vector3d& to_tip_m) {
  if (!finite3(from_tip_m) || !finite3(to_tip_m)) {
    throw InputError("tool position is not finite",
                     "move from " + mm3(from_tip_m) + " to " + mm3(to_tip_m));
  }
  check_tool_geometry(tool);
  const double z_low = std::min(from_tip_m.z(), to_tip_m.z());
  if (z_low >= stock_.max_m.z()) return;  // above the stock: nothing to remove
  check_bottom(tool, from_tip_m, to_tip_m);

  const auto to_cells = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector2d((p.x() - stock_.min_m.x()) / resolution_m_ - 0.5,
                           (p.y() - stock_.min_m.y()) / resolution_m_ - 0.5);
  };
  const Eigen::Vector2d a = to_cells(from_tip_m);
  const Eigen::Vector2d b = to_cells(to_tip_m);
  const double radius_cells = tool.radius_m() / resolution_m_;
  const double chunk_cells = std::max(kChunkCells, 2.0 * radius_cells);
  const int chunks = std::max(1, static_cast<int>(std::ceil((b - a).norm() / chunk_cells)));
  for (int i = 0; i < chunks; ++i) {
    const double t0 = static_cast<double>(i) / chunks;
    const double t1 = static_cast<double>(i + 1) / chunks;
    Segment s;
    s.a_cells = a + t0 * (b - a);
    s.b_cells = a + t1 * (b - a);
    s.za_m = from_tip_m.z() + t0 * (to_tip_m.z() - from_tip_m.z());
    s.zb_m = from_tip_m.z() + t1 * (to_tip_m.z() - from_tip_m.z());
    sweep_segment(tool, s);
  }
}

void HeightField::sweep_segment(const cutting::Tool& tool, const Segment& segment) {
  const double radius_cells = tool.radius_m() / resolution_m_;
  const double margin = radius_cells + 1.0;
  const Eigen::Vector2d lo = segment.a_cells.cwiseMin(segment.b_cells);
  const Eigen::Vector2d hi = segment.a_cells.cwiseMax(segment.b_cells);
  const int c0_full = static_cast<int>(std::floor(lo.x() - margin));
  const int r0_full = static_cast<int>(std::floor(lo.y() - margin));
  const int c1_full = static_cast<int>(std::ceil(hi.x() + margin)) + 1;
  const int r1_full = static_cast<int>(std::ceil(hi.y() + margin)) + 1;
  const int c0 = std::max(0, c0_full);
  const int r0 = std::max(0, r0_full);
  const int c1 = std::min(heights_m_.cols, c1_full);
  const int r1 = std::min(heights_m_.rows, r1_full);
  if (c1 <= c0 || r1 <= r0) return;  // entirely outside the stock
  const cv::Rect roi(c0, r0, c1 - c0, r1 - r0);
  // Scratch sized for the unclipped region, so that it does not grow again as the tool moves
  // in from the stock edge.
  ensure_scratch(r1_full - r0_full, c1_full - c0_full);
  const cv::Rect local(0, 0, roi.width, roi.height);

  detail::KernelScratch k;
  k.gx = grid_x_(local);
  k.gy = grid_y_(local);
  k.far = far_(local);
  for (std::size_t i = 0; i < detail::KernelScratch::kFloats; ++i) k.f[i] = scratch_f_[i](local);
  for (std::size_t i = 0; i < detail::KernelScratch::kMasks; ++i) {
    k.m[i] = scratch_mask_[i](local);
  }

  detail::LinearMove move;
  move.a_cells = segment.a_cells - Eigen::Vector2d(c0, r0);
  move.b_cells = segment.b_cells - Eigen::Vector2d(c0, r0);
  move.za_m = segment.za_m;
  move.zb_m = segment.zb_m;

  cv::Mat env = scratch_f_[6](local);
  cv::Mat heights_roi = heights_m_(roi);
  const bool bull = tool.shape == cutting::ToolShape::kBullNoseEndMill;
  const bool level = std::abs(segment.zb_m - segment.za_m) <= kLevelTolerance_m;
  if (!bull && level) {
    // The common case, cheapest: heights = min(heights, z) over the capsule.
    cv::Mat inside = scratch_mask_[2](local);
    detail::capsule_mask(k, move, radius_cells, inside);
    const double z_m = std::max(std::min(segment.za_m, segment.zb_m), stock_.min_m.z());
    cv::threshold(heights_roi, env, z_m, 0.0, cv::THRESH_TRUNC);
    env.copyTo(heights_roi, inside);
    return;
  }
  if (!bull) {
    detail::flat_cylinder_envelope(k, move, radius_cells, 0.0, env);
  } else if (level) {
    detail::bull_nose_level_envelope(k, move, radius_cells, tool.corner_radius_m / resolution_m_,
                                     resolution_m_, env);
  } else {
    // Staircase of flat cylinders inscribed in the corner (docs/workpiece.md, "Sweep"): cylinder
    // k has radius R - r_c + r_c sin ψ_k and its bottom at r_c (1 - cos ψ_k) above the tip.
    const double rc_cells = tool.corner_radius_m / resolution_m_;
    const int steps = std::max(
        1, static_cast<int>(std::ceil(0.5 * std::numbers::pi * rc_cells / kStaircaseStepCells)));
    cv::Mat step_env = k.f[5];
    k.far.copyTo(env);
    for (int s = 0; s <= steps; ++s) {
      const double psi = 0.5 * std::numbers::pi * s / steps;
      const double r_s = radius_cells - rc_cells + rc_cells * std::sin(psi);
      const double h_m = tool.corner_radius_m * (1.0 - std::cos(psi));
      detail::flat_cylinder_envelope(k, move, r_s, h_m, step_env);
      cv::min(env, step_env, env);
    }
  }
  if (std::min(segment.za_m, segment.zb_m) < stock_.min_m.z() + kBottomTolerance_m) {
    // At the bottom (within tolerance): clamp to it, max(env, z_min) without a scalar buffer.
    const double bottom_m = stock_.min_m.z();
    env.convertTo(env, CV_32F, 1.0, -bottom_m);
    cv::threshold(env, env, 0.0, 0.0, cv::THRESH_TOZERO);
    env.convertTo(env, CV_32F, 1.0, bottom_m);
  }
  cv::min(heights_roi, env, heights_roi);
}

}  // namespace drivecal::workpiece
