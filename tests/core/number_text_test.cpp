#include "drivecal/core/number_text.hpp"

#include <gtest/gtest.h>

namespace drivecal {
namespace {

TEST(ParseFiniteNumber, TakesAWholeFiniteNumber) {
  EXPECT_EQ(parse_finite_number("1.55"), 1.55);
  EXPECT_EQ(parse_finite_number("-2e-3"), -2e-3);
  EXPECT_EQ(parse_finite_number("0"), 0.0);
}

TEST(ParseFiniteNumber, RefusesEmptyTrailingAndNonFiniteText) {
  for (const char* bad : {"", "heavy", "1.5Nm", "1.5 ", "nan", "inf", "-infinity", "1e999", "."}) {
    EXPECT_FALSE(parse_finite_number(bad)) << "'" << bad << "'";
  }
}

}  // namespace
}  // namespace drivecal
