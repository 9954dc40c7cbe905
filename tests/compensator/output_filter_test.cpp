// The band limit of the estimate (output_filter.hpp): the fourth-order low-pass (F1) and the
// series connection of two discrete systems.
#include "drivecal/compensator/output_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "drivecal/compensator/frequency_response.hpp"
#include "drivecal/compensator/noise_gain.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::compensator {
namespace {

constexpr double kT = 1e-4;

TEST(OutputLowPass, PassesAConstantLoadUnchanged) {
  const DiscreteStateSpace f = output_low_pass(500.0, 0.8, 1.5, kT);
  EXPECT_EQ(f.states(), 4);
  const TransferEvaluator e(f);
  EXPECT_NEAR(std::abs(e.at(1.0) - 1.0), 0.0, 1e-12);
  EXPECT_NEAR(std::abs(e.frequency_response(0.1)), 1.0, 1e-7);
  EXPECT_LT(noise_rms_gain(f), 1.0);  // a low-pass only removes noise
}

TEST(OutputLowPass, HasTheAnalogueGainsAtItsCornerAndRollsOffAtFortyDecibelsPerDecadeEach) {
  const double fc = 400.0, q = 0.9, r = 1.5;
  const TransferEvaluator e(output_low_pass(fc, q, r, kT));
  // Section 1 has |H(jω_c)| = Q; the Butterworth section at r·f_c has 1/sqrt(1 + r⁻⁴) there
  // (pre-warped at its own corner, so at f_c it differs from the analogue by the warping, < 1 %).
  EXPECT_NEAR(std::abs(e.frequency_response(fc)), q / std::sqrt(1.0 + std::pow(r, -4.0)), 0.01 * q);
  // Fourth order: a decade above the corners, −80 dB relative to the corner region (bilinear: the
  // response falls faster still towards Nyquist).
  EXPECT_LT(std::abs(e.frequency_response(4000.0)),
            2.0 * std::pow(fc / 4000.0, 2) * std::pow(r * fc / 4000.0, 2));
}

TEST(OutputLowPass, RejectsCornersItCannotRealise) {
  EXPECT_THROW(output_low_pass(0.0, 0.8, 1.5, kT), InputError);
  EXPECT_THROW(output_low_pass(4000.0, 0.8, 1.5, kT), InputError);  // 6 kHz > Nyquist
  EXPECT_THROW(output_low_pass(500.0, -1.0, 1.5, kT), InputError);
  EXPECT_THROW(output_low_pass(500.0, 0.8, 0.5, kT), InputError);
}

TEST(Series, ResponseIsTheProductOfTheResponses) {
  const DiscreteStateSpace a = output_low_pass(300.0, 0.7, 2.0, kT);
  DiscreteStateSpace b;
  b.A = Eigen::MatrixXd::Constant(1, 1, 0.9);
  b.B = Eigen::MatrixXd::Constant(1, 1, 1.0);
  b.C = Eigen::MatrixXd::Constant(1, 1, 0.3);
  b.D = Eigen::MatrixXd::Constant(1, 1, 0.5);
  b.sample_time_s = kT;
  const TransferEvaluator ea(a), eb(b), eab(series(a, b)), eba(series(b, a));
  for (double f : {0.5, 50.0, 300.0, 2000.0}) {
    const std::complex<double> product = ea.frequency_response(f) * eb.frequency_response(f);
    EXPECT_NEAR(std::abs(eab.frequency_response(f) - product), 0.0, 1e-12 * std::abs(product));
    EXPECT_NEAR(std::abs(eba.frequency_response(f) - product), 0.0, 1e-12 * std::abs(product));
  }
  b.sample_time_s = 2 * kT;
  EXPECT_THROW(series(a, b), InputError);
}

TEST(OutputFilterOptions, ValidationNamesTheViolatedField) {
  OutputFilterOptions o;
  o.second_section_ratio = 4.0;  // 4 · 0.3 ≥ 1: beyond Nyquist
  try {
    o.validate();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "OutputFilterOptions.second_section_ratio");
  }
  o = {};
  o.qualities = {2.0};
  EXPECT_THROW(o.validate(), InputError);
  o = {};
  o.max_quality = 0.1;
  EXPECT_THROW(o.validate(), InputError);
}

}  // namespace
}  // namespace drivecal::compensator
