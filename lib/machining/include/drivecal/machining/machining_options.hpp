#pragma once
// Settings of the virtual machining model (docs/virtual-machining.md): raster, engagement and
// force sampling, state period, and the control's interpolator limits the program is run with.

#include <Eigen/Core>
#include <cstddef>
#include <optional>

#include "drivecal/nc/interpolator.hpp"
#include "drivecal/process/format.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::machining {

// Default z-map cell size: lib/workpiece's (docs/workpiece.md), 0.25 mm.
inline constexpr double kDefaultResolution_m = workpiece::kDefaultResolution_m;

struct MachiningOptions {
  double resolution_m = kDefaultResolution_m;  // z-map cell size, 0.01 mm .. 5 mm
  int axial_slices = 16;                       // engagement slices over the engaged depth, 1..64
  int samples_per_tooth = 32;                  // force samples per tooth period, 4..1024
  double state_period_s = process::kDefaultStatePeriod_s;  // nominal time between states, > 0
  // Machine position (tool tip) before the first block, mm. Absent: the end point of the
  // program's first motion block (the program starts where its first positioning move goes).
  std::optional<Eigen::Vector3d> start_mm;
  nc::InterpolatorLimits limits;  // the control's path limits (lib/nc defaults)
  // Guard against runaway programs: at most this many states (10 M: 14 h at 5 ms).
  std::size_t max_states = std::size_t{10'000'000};
  // InputError naming the field (e.g. "machining options: resolution_m").
  void validate() const;
};

}  // namespace drivecal::machining
