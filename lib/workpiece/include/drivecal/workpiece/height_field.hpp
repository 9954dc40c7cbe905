#pragma once
// The workpiece as a height field (z-map) raster: one top-surface height per XY cell, an
// OpenCV matrix (docs/workpiece.md). The tool sweep and the engagement query work on the
// raster with OpenCV operations. SI inside (m); mm only at the edges.

#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "drivecal/cutting/engagement.hpp"
#include "drivecal/cutting/tool.hpp"

namespace drivecal::workpiece {

// Default cell size of the raster (docs/workpiece.md, "Resolution"): 0.25 mm, i.e. 80 cells
// across a D20 end mill; engagement angles then come out within about res / R ≈ 1.4° at R =
// 10 mm, and a pocket of realistic length is simulated in a few seconds.
inline constexpr double kDefaultResolution_m = 0.25e-3;

// Axis-aligned stock box in machine coordinates.
struct Stock {
  Eigen::Vector3d min_m{0.0, 0.0, 0.0};
  Eigen::Vector3d max_m{0.0, 0.0, 0.0};
  void validate(const std::string& where) const;  // InputError: empty or inverted box
  double volume_m3() const noexcept;
};

struct EngagementOptions {
  int axial_slices = 16;                // slices over the engaged depth (<= Engagement::kMaxSlices)
  double angular_resolution_rad = 0.0;  // 0: from the raster resolution at the tool radius
                                        // (2 cells of arc); gaps narrower than this are closed
  void validate(const std::string& where) const;
};

class HeightField {
 public:
  // resolution_m: cell size (default kDefaultResolution_m, docs/workpiece.md). The raster covers
  // the stock's XY extent rounded to whole cells (round(extent / resolution), at least one);
  // heights start at stock.max_m.z() and never go below stock.min_m.z().
  // InputError for an invalid stock, a non-positive resolution or a raster of more than
  // kMaxCells cells.
  explicit HeightField(const Stock& stock, double resolution_m = kDefaultResolution_m);

  static constexpr long long kMaxCells = 1LL << 27;  // 134 M cells, 0.5 GB of heights

  // Copies are deep (their own raster, fresh scratch); cv::Mat alone would share the heights.
  HeightField(const HeightField& other);
  HeightField& operator=(const HeightField& other);
  HeightField(HeightField&&) noexcept = default;
  HeightField& operator=(HeightField&&) noexcept = default;
  ~HeightField() = default;

  // Removes the material the tool envelope (flat or bull-nose, from the tip up to the flute
  // length and the shank above it) sweeps moving linearly from tip position a to b.
  // Throws InputError when the tool would cut below the stock bottom (the fixture); the raster
  // is then unchanged.
  void sweep(const cutting::Tool& tool, const Eigen::Vector3d& from_tip_m,
             const Eigen::Vector3d& to_tip_m);

  // Engagement of the tool at tip position `tip_m` against the current raster (call before
  // sweeping the step that moves there): per axial slice the angular intervals where the edge
  // circle meets remaining material on the side of feed_direction (unit vector, XY part used;
  // a zero XY part, a plunge, looks at the whole circle). Fills `out` without allocating any
  // raster buffer once warm (scratch buffers are members; not thread-safe).
  void engagement(const cutting::Tool& tool, const Eigen::Vector3d& tip_m,
                  const Eigen::Vector2d& feed_direction, const EngagementOptions& options,
                  cutting::Engagement& out) const;

  double resolution_m() const noexcept;
  const Stock& stock() const noexcept;
  const cv::Mat1f& heights_m() const noexcept;  // rows: y, cols: x; cell (0,0) at stock min
  int rows() const noexcept;                    // cells along y
  int cols() const noexcept;                    // cells along x
  // Machine XY of the centre of cell (row, col).
  Eigen::Vector2d cell_centre_m(int row, int col) const noexcept;
  // Height of the cell containing xy_m; stock.min_m.z() outside the raster.
  double height_at_m(const Eigen::Vector2d& xy_m) const noexcept;
  double initial_volume_m3() const noexcept;   // the raster's stock: rows·cols·res²·height
  double material_volume_m3() const noexcept;  // remaining volume above stock.min_m.z()
  double removed_volume_m3() const noexcept;   // initial_volume_m3() − remaining

 private:
  struct Segment;  // one chunk of a move in cell units (src/height_field.cpp)
  void ensure_scratch(int rows, int cols) const;
  void sweep_segment(const cutting::Tool& tool, const Segment& segment);
  void check_bottom(const cutting::Tool& tool, const Eigen::Vector3d& from_tip_m,
                    const Eigen::Vector3d& to_tip_m) const;

  Stock stock_;
  double resolution_m_;
  cv::Mat1f heights_m_;
  // Scratch (grown on first use to the largest region of interest, then reused): local cell
  // coordinate grids, float images, 8-bit masks, histograms and per-bin work arrays.
  mutable cv::Mat1f grid_x_, grid_y_, far_;
  mutable std::array<cv::Mat, 7> scratch_f_;
  mutable std::array<cv::Mat, 3> scratch_mask_;
  mutable cv::Mat scratch_hist_, scratch_cut_hist_;
  mutable std::vector<float> bin_material_, bin_ring_, bin_cut_;
  mutable std::vector<signed char> bin_state_;
};

}  // namespace drivecal::workpiece
