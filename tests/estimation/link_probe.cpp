// The smallest runtime front end: read a profile with the shared reader and run the force
// estimation of each of its axes on a few samples. tests/estimation's link test inspects this
// executable's shared libraries (no Ceres, NLopt or OpenCV) and runs it.
#include <cstdio>

#include "drivecal/core/error.hpp"
#include "drivecal/estimation/axis_force_estimator.hpp"
#include "drivecal/profile/profile_io.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PROFILE.json\n", argv[0]);
    return 2;
  }
  try {
    const drivecal::profile::Profile profile = drivecal::profile::read_profile_file(argv[1]);
    for (const auto& [name, axis] : profile.axes) {
      drivecal::estimation::AxisForceEstimator estimator(axis, profile.sample_rate_hz, {}, name,
                                                         argv[1]);
      drivecal::estimation::AxisEstimate e;
      for (int k = 0; k < 1000; ++k) e = estimator.step({1.0, 10.0, std::nullopt});
      std::printf("%s: %.6g N\n", name.c_str(), e.force_N);
    }
  } catch (const drivecal::Error& e) {
    std::fprintf(stderr, "%s: %s\n", e.where().c_str(), e.what_part().c_str());
    return 1;
  }
  return 0;
}
