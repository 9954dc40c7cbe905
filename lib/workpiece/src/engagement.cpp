// The engagement query on the z-map (docs/workpiece.md, "Engagement"): per axial slice, an
// angular histogram of the ring of cells around the edge circle that still hold material above
// the slice, from whole-array OpenCV operations (addWeighted, magnitude, phase, compare,
// calcHist); the runs of occupied bins become the engaged intervals.

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "drivecal/core/error.hpp"
#include "drivecal/workpiece/height_field.hpp"
#include "sweep_kernels.hpp"

namespace drivecal::workpiece {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Ring of cells sampled around an edge circle of radius r (cells), feed-facing query: centres at
// distance [r + kRingInnerCells, r + kRingOuterCells] from the axis. It reaches a cell beyond r
// because the raster was swept to the previous position: in front of the tool the remaining
// material starts a feed step (often less than a cell) inside r, so the ring's outer part is what
// still holds material there (docs/workpiece.md, "Engagement").
constexpr double kRingInnerCells = -0.5;
constexpr double kRingOuterCells = 1.0;
// Plunge (no XY feed): the ring lies inside the edge circle, the hole wall at r is not cut.
constexpr double kPlungeRingWidthCells = 1.5;
// A bin is engaged when at least this fraction of its ring cells holds material above the slice:
// the majority rule puts the detected boundary at the ring's middle radius.
constexpr double kMaterialFraction = 0.5;
// Angular bin width: this much arc (cells) at the ring's middle radius.
constexpr double kBinArcCells = 1.0;
// Default angular resolution (gap closing): this much arc (cells) at the tool radius.
constexpr double kDefaultGapCells = 2.0;
// Slices whose edge radii differ by less than this (cells) share one ring.
constexpr double kRingMergeCells = 0.25;
// Less material than this above the tip is no engagement (float heights resolve ~10 nm).
constexpr double kMinEngagedDepth_m = 1e-6;
// Intervals at a tangent point of the edge circle whose radial depth is below this (cells) are
// dropped: a wall's position is only known to about half a cell.
constexpr double kMinTangentDepthCells = 0.5;
// Feed directions shorter than this in XY are plunges.
constexpr double kMinFeedXY = 1e-9;
// Cut test (docs/workpiece.md, "Engagement", "Cut test"): a run of engaged bins counts only when
// its bins hold at least one cell with material above the slice that the tool removes on its way
// on, i.e. within r of the segment from the axis to axis + kCutLookaheadCells·x_f (the capsule of
// the next cell of travel). A wall that an earlier pass left at the edge radius from this path
// (cell centres beyond r from every point of it) lies in the ring but never in that capsule. The
// look-ahead is the ring's reach beyond r: fresh material in front, a sub-cell feed step inside
// r, then always has cells in the capsule (at the sides each row of cells crossing the edge
// circle holds at least one), so the test keeps every run that the ring alone saw there.
constexpr double kCutLookaheadCells = 1.0;
// Cells must lie this far inside the capsule's radius (cells): the sweep decided with float
// distances in its own frame that they are beyond r, so allow for rounding (5 µm at 0.25 mm).
constexpr double kCutInsideCells = 0.02;
// A run's cut cells are looked for in its bins and this many bins on either side.
constexpr int kCutBinMargin = 1;

double wrap_2pi(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

// Largest and smallest cos φ over a union of intervals (φ of the feed frame, clockwise from y_f):
// the engaged width across the feed is r (max − min).
double cos_span(
    const std::array<cutting::AngleInterval, cutting::SliceEngagement::kMaxIntervals>& phi,
    std::size_t count) {
  double hi = -1.0;
  double lo = 1.0;
  for (std::size_t i = 0; i < count; ++i) {
    const double b = phi[i].begin_rad;
    const double e = phi[i].end_rad;
    const bool has_zero = std::floor(e / kTwoPi) > std::floor(b / kTwoPi) || b == 0.0;
    const bool has_pi =
        std::floor((e - std::numbers::pi) / kTwoPi) > std::floor((b - std::numbers::pi) / kTwoPi) ||
        std::fmod(b, kTwoPi) == std::numbers::pi;
    hi = std::max(hi, has_zero ? 1.0 : std::max(std::cos(b), std::cos(e)));
    lo = std::min(lo, has_pi ? -1.0 : std::min(std::cos(b), std::cos(e)));
  }
  return count == 0 ? 0.0 : hi - lo;
}

constexpr int kMaxRuns = static_cast<int>(cutting::SliceEngagement::kMaxIntervals);
// Runs of engaged bins as [b0, b1) bin indices; b1 may exceed the bin count when a run wraps
// through φ = 0 (circular case). One spare entry for merging.
using Runs = std::array<std::array<int, 2>, kMaxRuns + 1>;

// Merges the two neighbouring runs with the smallest gap.
void merge_closest(Runs& runs, int& count) {
  int best = 0;
  int best_gap = 1 << 30;
  for (int i = 0; i + 1 < count; ++i) {
    const int gap = runs[i + 1][0] - runs[i][1];
    if (gap < best_gap) {
      best_gap = gap;
      best = i;
    }
  }
  runs[best][1] = runs[best + 1][1];
  for (int i = best + 1; i + 1 < count; ++i) runs[i] = runs[i + 1];
  --count;
}

// Closes gaps of at most gap_bins between engaged bins (state 1), then collects the runs of
// engaged bins in order of φ, at most kMaxRuns (closest runs merged). Returns the run count.
int engaged_runs(signed char* state, int bins, int gap_bins, bool circular, Runs& runs) {
  int first = -1;
  int prev = -1;
  for (int a = 0; a < bins; ++a) {
    if (state[a] != 1) continue;
    if (prev >= 0 && a - prev - 1 <= gap_bins) {
      for (int g = prev + 1; g < a; ++g) state[g] = 1;
    }
    if (first < 0) first = a;
    prev = a;
  }
  if (first < 0) return 0;
  if (circular) {
    const int gap = first + bins - prev - 1;
    if (gap > 0 && gap <= gap_bins) {
      for (int g = prev + 1; g < first + bins; ++g) state[g % bins] = 1;
    }
  }
  int count = 0;
  int a = 0;
  while (a < bins) {
    if (state[a] != 1) {
      ++a;
      continue;
    }
    int b = a;
    while (b < bins && state[b] == 1) ++b;
    if (count == kMaxRuns + 1) merge_closest(runs, count);
    runs[count++] = {a, b};
    a = b;
  }
  if (circular && count > 1 && runs[0][0] == 0 && runs[count - 1][1] == bins) {
    // The last run continues through φ = 0 into the first.
    const std::array<int, 2> wrapped = {runs[count - 1][0], runs[0][1] + bins};
    for (int i = 0; i + 1 < count; ++i) runs[i] = runs[i + 1];
    --count;
    runs[count - 1] = wrapped;
  }
  while (count > kMaxRuns) merge_closest(runs, count);
  return count;
}

}  // namespace

void HeightField::engagement(const cutting::Tool& tool, const Eigen::Vector3d& tip_m,
                             const Eigen::Vector2d& feed_direction,
                             const EngagementOptions& options, cutting::Engagement& out) const {
  out.slice_count = 0;
  out.axial_depth_m = 0.0;
  out.radial_depth_m = 0.0;
  out.entry_angle_rad = 0.0;
  out.exit_angle_rad = 0.0;
  options.validate("engagement options");
  if (!tip_m.allFinite() || !feed_direction.allFinite()) {
    throw InputError("tool position or feed direction is not finite", "engagement query");
  }
  const double res = resolution_m_;
  const double radius_cells = tool.radius_m() / res;
  if (!(radius_cells > 0.0)) {
    throw InputError("tool diameter must be positive", "tool " + std::to_string(tool.id));
  }
  const double pz = tip_m.z();
  if (pz >= stock_.max_m.z()) return;  // the raster never holds material above the stock top

  // Feed frame: x_f along the feed, y_f = x_f rotated +90°; φ clockwise from y_f (Altintas).
  const double feed_norm = feed_direction.norm();
  const bool lateral = feed_norm > kMinFeedXY;
  const double fx = lateral ? feed_direction.x() / feed_norm : 1.0;
  const double fy = lateral ? feed_direction.y() / feed_norm : 0.0;
  const double theta_feed = std::atan2(fy, fx);
  const double ring_inner = lateral ? kRingInnerCells : -kPlungeRingWidthCells;
  const double ring_outer = lateral ? kRingOuterCells : 0.0;

  // Region of interest: the bounding box of the feed-facing half disk (the whole disk for a
  // plunge), one cell of margin.
  const double px = (tip_m.x() - stock_.min_m.x()) / res - 0.5;
  const double py = (tip_m.y() - stock_.min_m.y()) / res - 0.5;
  const double reach = radius_cells + ring_outer;
  const double x_hi = !lateral || fx >= 0.0 ? 1.0 : std::abs(fy);
  const double x_lo = !lateral || fx <= 0.0 ? -1.0 : -std::abs(fy);
  const double y_hi = !lateral || fy >= 0.0 ? 1.0 : std::abs(fx);
  const double y_lo = !lateral || fy <= 0.0 ? -1.0 : -std::abs(fx);
  const int c0_full = static_cast<int>(std::floor(px + reach * x_lo - 1.0));
  const int r0_full = static_cast<int>(std::floor(py + reach * y_lo - 1.0));
  const int c1_full = static_cast<int>(std::ceil(px + reach * x_hi + 1.0)) + 1;
  const int r1_full = static_cast<int>(std::ceil(py + reach * y_hi + 1.0)) + 1;
  const int c0 = std::max(0, c0_full);
  const int r0 = std::max(0, r0_full);
  const int c1 = std::min(heights_m_.cols, c1_full);
  const int r1 = std::min(heights_m_.rows, r1_full);
  if (c1 <= c0 || r1 <= r0) return;  // outside the stock
  const cv::Rect roi(c0, r0, c1 - c0, r1 - r0);
  // Scratch for the whole disk's box, unclipped: no growth at the stock edges or on turning.
  const int box = 2 * static_cast<int>(std::ceil(reach + 1.0)) + 2;
  ensure_scratch(std::max(box, r1_full - r0_full), std::max(box, c1_full - c0_full));
  const cv::Rect local(0, 0, roi.width, roi.height);
  const cv::Mat heights = heights_m_(roi);
  const cv::Mat gx = grid_x_(local);
  const cv::Mat gy = grid_y_(local);
  cv::Mat u = scratch_f_[0](local);    // along the feed
  cv::Mat v = scratch_f_[1](local);    // along y_f
  cv::Mat rho = scratch_f_[2](local);  // distance from the axis
  cv::Mat phi = scratch_f_[3](local);  // φ = atan2(u, v) in [0, 2π)
  cv::Mat clamped = scratch_f_[4](local);
  cv::Mat cut_d2 = scratch_f_[5](local);  // squared distance from the look-ahead capsule
  cv::Mat cut_tmp = scratch_f_[6](local);
  cv::Mat ring = scratch_mask_[0](local);
  cv::Mat front = scratch_mask_[1](local);
  cv::Mat outer = scratch_mask_[2](local);
  const double lx = px - c0;
  const double ly = py - r0;
  cv::addWeighted(gx, fx, gy, fy, -(fx * lx + fy * ly), u);
  cv::addWeighted(gx, -fy, gy, fx, fy * lx - fx * ly, v);
  cv::magnitude(u, v, rho);
  cv::phase(v, u, phi);

  // Depth of material within reach: the highest cell on the feed side within the ring.
  cv::compare(rho, radius_cells + ring_outer, ring, cv::CMP_LE);
  if (lateral) {
    cv::compare(u, 0.0, front, cv::CMP_GE);
    cv::bitwise_and(ring, front, ring);
  }
  double h_max_m = 0.0;
  cv::Point at_max(-1, -1);
  cv::minMaxLoc(heights, nullptr, &h_max_m, nullptr, &at_max, ring);
  if (at_max.x < 0) return;
  const double depth_m = std::min(tool.flute_length_m, h_max_m - pz);
  if (!(depth_m >= kMinEngagedDepth_m)) return;

  const int n = options.axial_slices;
  const double dz = depth_m / n;
  const double phi_range = lateral ? std::numbers::pi : kTwoPi;
  const double mid_ring = radius_cells + 0.5 * (ring_inner + ring_outer);
  const int bins = std::clamp(static_cast<int>(std::ceil(phi_range * mid_ring / kBinArcCells)), 8,
                              detail::kMaxAngleBins);
  const double bin_rad = phi_range / bins;
  const double gap_rad = options.angular_resolution_rad > 0.0 ? options.angular_resolution_rad
                                                              : kDefaultGapCells / radius_cells;
  const int gap_bins = static_cast<int>(std::floor(gap_rad / bin_rad + 1e-9));

  // Heights relative to low = pz − dz/2, clamped to [0, depth + dz/2]: height bin 0 holds the
  // ring cells with no material at slice 0's centre, bin j + 1 those whose material ends between
  // the centres of slices j and j + 1 (the top slice's bin takes everything above). One 2-D
  // histogram (φ, height) then gives both the ring cells per angular bin and, by suffix sums,
  // those with material above each slice.
  const double low_m = pz - 0.5 * dz;
  cv::threshold(heights, clamped, pz + depth_m, 0.0, cv::THRESH_TRUNC);  // min(·, top)
  clamped.convertTo(clamped, CV_32F, 1.0, -low_m);
  cv::threshold(clamped, clamped, 0.0, 0.0, cv::THRESH_TOZERO);  // max(·, 0)
  if (lateral) {
    // d² = (u − clamp(u, 0, λ))² + v²: distance from the segment axis … axis + λ·x_f.
    cv::threshold(u, cut_tmp, 0.0, 0.0, cv::THRESH_TOZERO);
    cv::threshold(cut_tmp, cut_tmp, kCutLookaheadCells, 0.0, cv::THRESH_TRUNC);
    cv::subtract(u, cut_tmp, cut_tmp);
    cv::multiply(cut_tmp, cut_tmp, cut_d2);
    cv::multiply(v, v, cut_tmp);
    cv::add(cut_d2, cut_tmp, cut_d2);
  }
  const float phi_ranges[2] = {0.0F, static_cast<float>(phi_range)};
  const float z_ranges[2] = {0.0F, static_cast<float>((n + 1) * dz)};
  const float* ranges_2d[2] = {phi_ranges, z_ranges};
  const int sizes_2d[2] = {bins, n + 1};
  const int channels_2d[2] = {0, 1};
  const cv::Mat images[2] = {phi, clamped};

  double best_width_m = -1.0;
  int top_engaged = -1;
  int k = 0;
  while (k < n) {
    // One ring for the slices [k, k_end) whose edge radius is (nearly) the same.
    const double r_group = tool.radius_at_m((k + 0.5) * dz) / res;
    int k_end = k + 1;
    while (k_end < n &&
           std::abs(tool.radius_at_m((k_end + 0.5) * dz) / res - r_group) < kRingMergeCells) {
      ++k_end;
    }
    cv::compare(rho, r_group + ring_inner, ring, cv::CMP_GE);
    cv::compare(rho, r_group + ring_outer, outer, cv::CMP_LE);
    cv::bitwise_and(ring, outer, ring);
    cv::calcHist(images, 2, channels_2d, ring, scratch_hist_, 2, sizes_2d, ranges_2d);
    if (lateral) {
      // The ring cells that the tool removes on its way on (the cut test).
      const double reach_cut = r_group - kCutInsideCells;
      cv::compare(cut_d2, reach_cut * reach_cut, outer, cv::CMP_LE);
      cv::bitwise_and(ring, outer, outer);
      cv::calcHist(images, 2, channels_2d, outer, scratch_cut_hist_, 2, sizes_2d, ranges_2d);
      for (int a = 0; a < bins; ++a) {
        const float* h = scratch_cut_hist_.ptr<float>(a);
        float acc = 0.0F;
        for (int j = n - 1; j >= k; --j) {
          acc += h[j + 1];
          bin_cut_[static_cast<std::size_t>(a) * n + j] = acc;
        }
      }
    }
    // Suffix sums over the height bins: ring cells of angular bin a with material above slice
    // j's centre, and all ring cells of the bin.
    for (int a = 0; a < bins; ++a) {
      const float* h = scratch_hist_.ptr<float>(a);
      float acc = 0.0F;
      for (int j = n - 1; j >= k; --j) {
        acc += h[j + 1];
        bin_material_[static_cast<std::size_t>(a) * n + j] = acc;
      }
      for (int j = k; j >= 0; --j) acc += h[j];
      bin_ring_[a] = acc;
    }
    for (int j = k; j < k_end; ++j) {
      cutting::SliceEngagement& slice = out.slices[j];
      slice.z_m = (j + 0.5) * dz;
      slice.dz_m = dz;
      slice.interval_count = 0;
      // Bin states: 1 engaged, 0 free, −1 no ring cell in the bin (unknown, treated as free).
      for (int a = 0; a < bins; ++a) {
        const float ring_cells = bin_ring_[a];
        const float material = bin_material_[static_cast<std::size_t>(a) * n + j];
        bin_state_[a] =
            ring_cells <= 0.0F ? -1 : (material >= kMaterialFraction * ring_cells ? 1 : 0);
      }
      Runs runs;
      int run_count = engaged_runs(bin_state_.data(), bins, gap_bins, !lateral, runs);
      // Slivers at the tangent points (φ = 0, π) narrower than the raster can resolve there: a
      // wall tangent to the edge circle (the tool passing along a cut wall) is no engagement.
      if (lateral) {
        const double r_cells = tool.radius_at_m(slice.z_m) / res;
        int kept = 0;
        for (int i = 0; i < run_count; ++i) {
          const double b = runs[i][0] * bin_rad;
          const double e = runs[i][1] * bin_rad;
          const bool sliver =
              (runs[i][0] == 0 && r_cells * (1.0 - std::cos(e)) < kMinTangentDepthCells) ||
              (runs[i][1] == bins && r_cells * (1.0 + std::cos(b)) < kMinTangentDepthCells);
          // Cut test: material that the tool removes in the run's bins (or next to them).
          float cut = 0.0F;
          const int a0 = std::max(0, runs[i][0] - kCutBinMargin);
          const int a1 = std::min(bins, runs[i][1] + kCutBinMargin);
          for (int a = a0; a < a1; ++a) cut += bin_cut_[static_cast<std::size_t>(a) * n + j];
          if (!sliver && cut > 0.0F) runs[kept++] = runs[i];
        }
        run_count = kept;
      }
      if (run_count == 0) continue;

      std::array<cutting::AngleInterval, cutting::SliceEngagement::kMaxIntervals> phi_iv{};
      for (int i = 0; i < run_count; ++i) {
        phi_iv[i].begin_rad = runs[i][0] * bin_rad;
        phi_iv[i].end_rad = runs[i][1] * bin_rad;
      }
      slice.interval_count = static_cast<std::size_t>(run_count);
      // θ = θ_f + π/2 − φ (counter-clockwise from +X); the tooth turning clockwise meets the
      // interval's θ end first.
      for (int i = 0; i < run_count; ++i) {
        const double span = phi_iv[i].end_rad - phi_iv[i].begin_rad;
        const double begin = wrap_2pi(theta_feed + 0.5 * std::numbers::pi - phi_iv[i].end_rad);
        slice.intervals[run_count - 1 - i] = {begin, begin + span};
      }
      top_engaged = j;
      const double width_m = tool.radius_at_m(slice.z_m) * cos_span(phi_iv, run_count);
      if (width_m > best_width_m) {
        best_width_m = width_m;
        out.entry_angle_rad = phi_iv[0].begin_rad;
        out.exit_angle_rad = phi_iv[run_count - 1].end_rad;
      }
    }
    k = k_end;
  }
  out.slice_count = static_cast<std::size_t>(n);
  if (top_engaged < 0) {
    out.entry_angle_rad = 0.0;
    out.exit_angle_rad = 0.0;
    return;
  }
  out.axial_depth_m = (top_engaged + 1) * dz;
  out.radial_depth_m = std::max(0.0, best_width_m);
}

}  // namespace drivecal::workpiece
