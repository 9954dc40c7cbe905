#include "real_fft.hpp"

#include <fftw3.h>

#include <limits>
#include <mutex>
#include <new>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::chatter::detail {
namespace {

std::mutex& planner_mutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace

RealFft::RealFft(std::size_t n) : n_(n) {
  if (n == 0 || n > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw InputError("FFT length " + std::to_string(n) + " out of range", "chatter FFT");
  }
  std::lock_guard lock(planner_mutex());
  in_ = static_cast<double*>(fftw_malloc(sizeof(double) * n));
  out_ = fftw_malloc(sizeof(fftw_complex) * (n / 2 + 1));
  if (!in_ || !out_) {
    fftw_free(in_);
    fftw_free(out_);
    throw std::bad_alloc();
  }
  // FFTW_ESTIMATE: deterministic and fast to plan (FFTW_MEASURE gains about 10 % of an
  // evaluation at 4096 points, measured, where the FFT is not the main cost).
  plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(n), in_, static_cast<fftw_complex*>(out_),
                               FFTW_ESTIMATE);
  if (!plan_) {
    fftw_free(in_);
    fftw_free(out_);
    throw InputError("FFTW could not plan a transform of length " + std::to_string(n),
                     "chatter FFT");
  }
  for (std::size_t i = 0; i < n; ++i) in_[i] = 0.0;
}

RealFft::~RealFft() {
  std::lock_guard lock(planner_mutex());
  fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(in_);
  fftw_free(out_);
}

std::span<const std::complex<double>> RealFft::output() const noexcept {
  // fftw_complex is double[2], layout-compatible with std::complex<double> (FFTW manual 4.1.1).
  return {reinterpret_cast<const std::complex<double>*>(out_), bins()};
}

void RealFft::execute() noexcept { fftw_execute(static_cast<fftw_plan>(plan_)); }

}  // namespace drivecal::chatter::detail
