#pragma once
// Shared by the report tests: a scratch directory per test, PNG inspection with OpenCV, and
// synthetic identification results built from known parameters.

#include <complex>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "drivecal/frf/frf_estimator.hpp"
#include "drivecal/identify/sweep_identification.hpp"
#include "drivecal/modal/modal_model.hpp"
#include "drivecal/report/figure.hpp"

namespace drivecal::report::test {

// A fresh empty directory under the system temp dir, removed on destruction (kept when the
// environment variable DRIVECAL_KEEP_TEST_FILES is set, to look at the plots).
class ScratchDirectory {
 public:
  explicit ScratchDirectory(const std::string& name);
  ~ScratchDirectory();
  ScratchDirectory(const ScratchDirectory&) = delete;
  ScratchDirectory& operator=(const ScratchDirectory&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The image as 8-bit BGR (empty Mat if it cannot be read).
cv::Mat read_png(const std::filesystem::path& path);
// Pixels that are not (near) white: the drawn part of the page.
double ink_fraction(const cv::Mat& image);
// Mask (CV_8U, 255/0) of pixels within `tolerance` per channel of the palette colour.
cv::Mat colour_mask(const cv::Mat& image, Colour colour, int tolerance = 12);
int count(const cv::Mat& mask);
// Bounding box of the mask's pixels (empty rect if none).
cv::Rect bounds(const cv::Mat& mask);
// Mean column and row of the mask's pixels.
double mean_column(const cv::Mat& mask);
double mean_row(const cv::Mat& mask);

// A seed-paper-like axis (compensator tests' model): modes at 40, 64 and 175 Hz with 5–8 %
// damping and static contributions 1.5, −0.6, 0.1, so G(0) = 1.
modal::ModalModel seed_like_model();

// An impulse FRF result of `model` on the lines 1, 2, …, 500 Hz with output noise of one-sided
// PSD `noise_psd` (fixed seed): H1 = G + e, γ² from the signal-to-noise ratio, H2 = H1/γ².
frf::FrfResult synthetic_frf(const modal::ModalModel& model, double noise_psd);

// A sweep identification filled by hand from known parameters: both directions of the static map
// (plateaus with noise, fitted curves), the inertia ramps and the pre-sliding strokes.
identify::SweepIdentification synthetic_sweep();

}  // namespace drivecal::report::test
