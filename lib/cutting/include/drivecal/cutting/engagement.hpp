#pragma once
// Cutter–workpiece engagement: where, around the cutter and along its axis, the edges meet
// remaining material (docs/cutting-model.md). Produced by the workpiece model (z-map), consumed
// by the milling force model. Plain data with fixed capacity so that the simulated machine can
// hold one without allocating per step.

#include <array>
#include <cstddef>

namespace drivecal::cutting {

// Angles θ are measured in the machine XY plane, counter-clockwise from +X, in [0, 2π), at the
// tool axis: the edge at angle θ sits at tool_axis + r(z)·(cos θ, sin θ).
struct AngleInterval {
  double begin_rad = 0.0;  // start, counter-clockwise to end_rad
  double end_rad = 0.0;    // end; end_rad > begin_rad, end_rad - begin_rad <= 2π (may exceed 2π
                           // when the interval wraps through θ = 0)
};

// One axial slice of the cutter.
struct SliceEngagement {
  static constexpr std::size_t kMaxIntervals = 4;
  double z_m = 0.0;   // height of the slice centre above the tool tip
  double dz_m = 0.0;  // slice thickness along the axis
  std::array<AngleInterval, kMaxIntervals> intervals{};  // material present in front of the edge
  std::size_t interval_count = 0;                        // 0: this slice cuts air
};

struct Engagement {
  static constexpr std::size_t kMaxSlices = 64;
  std::array<SliceEngagement, kMaxSlices> slices{};
  std::size_t slice_count = 0;   // slices evaluated (bottom up); the rest unused
  double axial_depth_m = 0.0;    // a_p: height from the tip to the highest engaged slice top
  double radial_depth_m = 0.0;   // a_e: largest engaged width across the feed direction
  double entry_angle_rad = 0.0;  // φ_st of the widest slice, Altintas' convention (from +Y of the
  double exit_angle_rad = 0.0;   // feed frame, clockwise); both 0 when nothing is engaged
  bool engaged() const noexcept { return axial_depth_m > 0.0; }
};

}  // namespace drivecal::cutting
