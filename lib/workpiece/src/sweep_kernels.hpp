#pragma once
// Raster kernels of the tool sweep (docs/workpiece.md, "Sweep"): whole-array OpenCV operations
// on a region of interest, in cell units (cell (i, j) centre at (j, i) of the region). Private.

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <opencv2/core.hpp>

namespace drivecal::workpiece::detail {

// Value of the envelope where the tool does not reach (above any stock).
inline constexpr float kFar_m = 1e30F;
// Largest number of angular bins of the engagement histogram.
inline constexpr int kMaxAngleBins = 1024;

// Views into the height field's scratch buffers, all of the region's size.
struct KernelScratch {
  static constexpr std::size_t kFloats = 6;
  static constexpr std::size_t kMasks = 3;
  cv::Mat gx, gy;                    // local cell coordinates: gx(i, j) = j, gy(i, j) = i
  cv::Mat far;                       // CV_32F, all kFar_m
  std::array<cv::Mat, kFloats> f{};  // CV_32F
  std::array<cv::Mat, kMasks> m{};   // CV_8U
};

// A linear tip move in region cell coordinates; heights in m.
struct LinearMove {
  Eigen::Vector2d a_cells{0.0, 0.0};
  Eigen::Vector2d b_cells{0.0, 0.0};
  double za_m = 0.0;
  double zb_m = 0.0;
};

// env = lowest height the bottom face of a flat cylinder of radius radius_cells, whose bottom is
// bottom_offset_m above the tip, reaches over each cell during the move; kFar_m where it does not
// reach. Exact for any linear move (level, ramp, plunge): with s the coordinate along the XY
// path and c the distance across it, the cylinder covers the cell for s_tip in [s − w, s + w],
// w = √(R² − c²), and the tip height is linear in s_tip, so the minimum sits at an end of that
// interval clipped to [0, L]. Uses f[0..4], m[0..1].
void flat_cylinder_envelope(KernelScratch& k, const LinearMove& move, double radius_cells,
                            double bottom_offset_m, cv::Mat& env);

// inside = cells within radius_cells of the move's XY segment (255), for a level move of a flat
// end mill, whose envelope is then the tip height over that capsule. Uses f[0..2].
void capsule_mask(KernelScratch& k, const LinearMove& move, double radius_cells, cv::Mat& inside);

// env for a level move of a bull-nose end mill (radius R, corner radius r_c, cells): with d the
// distance of the cell from the path segment, env = z + H(d), H(d) = 0 for d <= R − r_c and
// r_c − √(r_c² − (d − R + r_c)²) on the corner (exact). Uses f[0..3], m[0].
void bull_nose_level_envelope(KernelScratch& k, const LinearMove& move, double radius_cells,
                              double corner_radius_cells, double resolution_m, cv::Mat& env);

}  // namespace drivecal::workpiece::detail
