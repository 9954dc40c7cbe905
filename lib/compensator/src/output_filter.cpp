#include "drivecal/compensator/output_filter.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::compensator {
namespace {

// ω²/(s² + (ω/Q) s + ω²) by the bilinear transform s = (2/T)(z − 1)/(z + 1) with ω pre-warped to
// (2/T) tan(ωT/2), as the transposed direct form II
//   x₁[k+1] = −a₁ x₁[k] + x₂[k] + (b₁ − a₁ b₀) u[k],  x₂[k+1] = −a₂ x₁[k] + (b₂ − a₂ b₀) u[k],
//   y[k] = x₁[k] + b₀ u[k].
DiscreteStateSpace low_pass_section(double corner_hz, double quality, double sample_time_s) {
  const double k = 2.0 / sample_time_s;
  const double w = k * std::tan(std::numbers::pi * corner_hz * sample_time_s);
  const double a0 = k * k + k * w / quality + w * w;
  const double b0 = w * w / a0, b1 = 2.0 * w * w / a0, b2 = w * w / a0;
  const double a1 = (2.0 * w * w - 2.0 * k * k) / a0;
  const double a2 = (k * k - k * w / quality + w * w) / a0;
  DiscreteStateSpace s;
  s.A.resize(2, 2);
  s.A << -a1, 1.0, -a2, 0.0;
  s.B.resize(2, 1);
  s.B << b1 - a1 * b0, b2 - a2 * b0;
  s.C.resize(1, 2);
  s.C << 1.0, 0.0;
  s.D = Eigen::MatrixXd::Constant(1, 1, b0);
  s.sample_time_s = sample_time_s;
  return s;
}

}  // namespace

void OutputFilterOptions::validate() const {
  if (!(min_corner_hz > 0.0) || !std::isfinite(min_corner_hz)) {
    throw InputError("must be positive and finite", "OutputFilterOptions.min_corner_hz");
  }
  if (!(max_corner_fraction > 0.0 && max_corner_fraction < 1.0)) {
    throw InputError("must be in (0, 1)", "OutputFilterOptions.max_corner_fraction");
  }
  if (!(min_quality > 0.0) || !std::isfinite(min_quality)) {
    throw InputError("must be positive and finite", "OutputFilterOptions.min_quality");
  }
  if (!(max_quality >= min_quality) || !std::isfinite(max_quality)) {
    throw InputError("must be finite and at least min_quality", "OutputFilterOptions.max_quality");
  }
  for (std::size_t i = 0; i < corner_over_bandwidth.size(); ++i) {
    if (!(corner_over_bandwidth[i] > 0.0) || !std::isfinite(corner_over_bandwidth[i])) {
      throw InputError("must be positive and finite",
                       "OutputFilterOptions.corner_over_bandwidth[" + std::to_string(i) + "]");
    }
  }
  for (std::size_t i = 0; i < qualities.size(); ++i) {
    if (!(qualities[i] >= min_quality && qualities[i] <= max_quality)) {
      throw InputError("must be within [min_quality, max_quality]",
                       "OutputFilterOptions.qualities[" + std::to_string(i) + "]");
    }
  }
  if (local_evaluations < 0) {
    throw InputError("must not be negative", "OutputFilterOptions.local_evaluations");
  }
  if (!(second_section_ratio >= 1.0) || !(second_section_ratio * max_corner_fraction < 1.0)) {
    throw InputError("must be ≥ 1 with second_section_ratio · max_corner_fraction < 1",
                     "OutputFilterOptions.second_section_ratio");
  }
}

DiscreteStateSpace output_low_pass(double corner_hz, double quality, double second_section_ratio,
                                   double sample_time_s) {
  if (!(sample_time_s > 0.0) || !std::isfinite(sample_time_s)) {
    throw InputError("sample time must be positive and finite", "output_low_pass");
  }
  const double nyquist_hz = 0.5 / sample_time_s;
  if (!(corner_hz > 0.0) || !(second_section_ratio >= 1.0) ||
      !(corner_hz * second_section_ratio < nyquist_hz) || !(quality > 0.0) ||
      !std::isfinite(quality)) {
    throw InputError("needs 0 < f_c, r ≥ 1, r·f_c below the Nyquist frequency and Q > 0",
                     "output_low_pass");
  }
  return series(low_pass_section(corner_hz, quality, sample_time_s),
                low_pass_section(second_section_ratio * corner_hz, std::sqrt(0.5), sample_time_s));
}

DiscreteStateSpace series(const DiscreteStateSpace& first, const DiscreteStateSpace& second) {
  first.validate();
  second.validate();
  if (first.B.cols() != 1 || first.C.rows() != 1 || second.B.cols() != 1 || second.C.rows() != 1) {
    throw InputError("takes single-input single-output systems", "series");
  }
  if (first.sample_time_s != second.sample_time_s) {
    throw InputError("the systems have different sample times", "series");
  }
  const Eigen::Index n1 = first.A.rows(), n2 = second.A.rows();
  DiscreteStateSpace s;
  s.A = Eigen::MatrixXd::Zero(n1 + n2, n1 + n2);
  s.A.topLeftCorner(n1, n1) = first.A;
  s.A.bottomLeftCorner(n2, n1) = second.B * first.C;
  s.A.bottomRightCorner(n2, n2) = second.A;
  s.B = Eigen::MatrixXd::Zero(n1 + n2, 1);
  s.B.topRows(n1) = first.B;
  s.B.bottomRows(n2) = second.B * first.D;
  s.C = Eigen::MatrixXd::Zero(1, n1 + n2);
  s.C.leftCols(n1) = second.D * first.C;
  s.C.rightCols(n2) = second.C;
  s.D = second.D * first.D;
  s.sample_time_s = first.sample_time_s;
  return s;
}

}  // namespace drivecal::compensator
