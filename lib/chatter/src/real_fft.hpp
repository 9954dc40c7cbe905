#pragma once
// A planned real-to-complex FFT of fixed length (FFTW3, private to the module). The plan and the
// arrays are made in the constructor (planner calls serialised by a mutex: FFTW's planner is not
// thread-safe); execute() neither allocates nor throws.

#include <complex>
#include <cstddef>
#include <span>

namespace drivecal::chatter::detail {

class RealFft {
 public:
  explicit RealFft(std::size_t n);
  ~RealFft();
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  std::size_t size() const noexcept { return n_; }
  std::size_t bins() const noexcept { return n_ / 2 + 1; }
  std::span<double> input() noexcept { return {in_, n_}; }
  std::span<const std::complex<double>> output() const noexcept;
  void execute() noexcept;

 private:
  std::size_t n_;
  double* in_ = nullptr;
  void* out_ = nullptr;   // fftw_complex[n/2 + 1]
  void* plan_ = nullptr;  // fftw_plan
};

}  // namespace drivecal::chatter::detail
