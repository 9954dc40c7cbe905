#pragma once
// The shared two-axis refit of the independent plant (the expensive part), reused by the target
// tests of refit_independent_test.cpp and refit_bandwidth_test.cpp.

#include <string>

#include "drivecal/refit/refit.hpp"
#include "independent_capture.hpp"

namespace drivecal::refit::testing {

struct RefitFixture {
  IndependentPlant plant_x;
  IndependentPlant plant_y;
  capture::Capture capture;
  RefitResult result;
  RefitFixture();
};

const RefitFixture& fixture();
const AxisRefit& axis_result(const std::string& name);

}  // namespace drivecal::refit::testing
