#pragma once
// A capture of an independent plant for the refit tests, sharing no code with lib/sim: the sweep
// from tests/identify's synthetic drive (its own LuGre integration, loops and quantisation) and
// the impulse run from drive_plant.hpp's closed-loop drive structure (continuous loops, exact ZOH
// record), whose FRF and poles are the ground truth of the disturbance FRF (G(0) = 1).

#include <complex>
#include <cstdint>
#include <vector>

#include "drive_plant.hpp"
#include "drivecal/capture/capture.hpp"
#include "frf/synthetic.hpp"
#include "identify/synthetic_plant.hpp"

namespace drivecal::refit::testing {

struct IndependentPlant {
  identify::testing::SyntheticPlant drive;
  identify::testing::SyntheticSweep sweep;
  // The disturbance path (drive_plant.hpp); its datasheet values are the sweep plant's.
  ClosedLoopDrive structure;
  double impulse_rate_hz = 10000.0;
  int hits = 10;
  double hit_spacing_s = 1.6;
  double hit_peak_N = 1500.0;
  double output_noise_std_Nm = 0.004;
  double force_noise_std_N = 1.0;
  std::uint64_t seed = 11;

  std::complex<double> true_frf(double frequency_hz) const;
};

// One axis's sweep and impulse runs named "sweep_<axis>_1" and "impulse_<axis>_1".
struct IndependentAxisRuns {
  capture::Run sweep;
  capture::Run impulse;
  capture::AxisParameters datasheet;
};

IndependentAxisRuns make_independent_runs(const IndependentPlant& plant, const std::string& axis);

// A capture in memory holding the given axes' runs.
capture::Capture make_capture(const std::vector<std::pair<std::string, IndependentAxisRuns>>& axes,
                              const std::string& source = "independent.h5");

// Writes a capture file with CaptureWriter (the runs as recorded by drivecal).
void write_capture_file(const capture::Capture& capture, const std::string& path);

}  // namespace drivecal::refit::testing
