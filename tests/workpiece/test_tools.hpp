#pragma once
// Tools and stocks shared by the workpiece tests (SI units).

#include "drivecal/cutting/tool.hpp"
#include "drivecal/workpiece/height_field.hpp"

namespace drivecal::workpiece::test {

inline constexpr double kMm = 1e-3;

inline cutting::Tool flat_end_mill(double diameter_mm, double flute_length_mm = 30.0) {
  cutting::Tool t;
  t.id = 1;
  t.name = "flat";
  t.shape = cutting::ToolShape::kFlatEndMill;
  t.diameter_m = diameter_mm * kMm;
  t.flutes = 4;
  t.helix_angle_rad = 0.0;
  t.flute_length_m = flute_length_mm * kMm;
  return t;
}

inline cutting::Tool bull_nose(double diameter_mm, double corner_mm,
                               double flute_length_mm = 30.0) {
  cutting::Tool t = flat_end_mill(diameter_mm, flute_length_mm);
  t.id = 2;
  t.name = "bull-nose";
  t.shape = cutting::ToolShape::kBullNoseEndMill;
  t.corner_radius_m = corner_mm * kMm;
  return t;
}

inline Stock stock_mm(double x0, double y0, double z0, double x1, double y1, double z1) {
  Stock s;
  s.min_m = Eigen::Vector3d(x0, y0, z0) * kMm;
  s.max_m = Eigen::Vector3d(x1, y1, z1) * kMm;
  return s;
}

inline Eigen::Vector3d mm(double x, double y, double z) { return Eigen::Vector3d(x, y, z) * kMm; }

}  // namespace drivecal::workpiece::test
