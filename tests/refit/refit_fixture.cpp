#include "refit_fixture.hpp"

#include <stdexcept>

namespace drivecal::refit::testing {

RefitFixture::RefitFixture() {
  plant_y.drive.seed = 21;
  plant_y.drive.load_inertia_kgm2 = 0.0024;
  plant_y.drive.positive = {0.62, 0.80, 1.8, 0.0040};
  plant_y.drive.negative = {0.60, 0.78, 2.0, 0.0042};
  plant_y.structure.coupling_stiffness_Nm_per_rad = 1.5e3;
  plant_y.structure.frame_stiffness_N_per_m = 2.0e8;
  plant_y.structure.nut_stiffness_N_per_m = 1.2e8;
  plant_y.structure.table_mass_kg = 520.0;
  plant_y.seed = 31;
  capture = make_capture(
      {{"X", make_independent_runs(plant_x, "X")}, {"Y", make_independent_runs(plant_y, "Y")}});
  result = refit_capture(capture, "0123");
}

const RefitFixture& fixture() {
  static const RefitFixture f;
  return f;
}

const AxisRefit& axis_result(const std::string& name) {
  for (const auto& a : fixture().result.axes)
    if (a.axis == name) return a;
  throw std::runtime_error("no axis " + name);
}

}  // namespace drivecal::refit::testing
