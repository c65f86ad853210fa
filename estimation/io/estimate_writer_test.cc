#include "estimation/io/estimate_writer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace d2tsc {
namespace {

std::string Printf6g(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// Every number in the outputs is "%.6g": the files are compared byte for
// byte across runs and versions, so FormatNumber must be printf's to the
// character, over magnitudes, signs, exponent switches and round-offs.
TEST(FormatNumberTest, IsPrintfsSixSignificantDigits) {
  const double cases[] = {0.0,
                          -0.0,
                          1.0,
                          -1.0,
                          0.5,
                          123456.0,
                          1234567.,
                          999999.5,
                          9999995.0,
                          1e-5,
                          1e-4,
                          0.0001234567,
                          1e21,
                          1e-300,
                          2.5,
                          0.125,
                          1.0 / 3,
                          -2.0 / 3,
                          100000.0,
                          1e6,
                          std::numeric_limits<double>::denorm_min(),
                          std::numeric_limits<double>::max()};
  for (double v : cases) EXPECT_EQ(FormatNumber(v), Printf6g(v)) << v;
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int i = 0; i < 100000; ++i) {
    // Magnitudes 1e-12 to 1e12, and values on a six-digit grid whose
    // seventh digit is a tie (round-half cases).
    const double v =
        unit(rng) * std::pow(10.0, static_cast<int>(rng() % 25) - 12);
    ASSERT_EQ(FormatNumber(v), Printf6g(v)) << v;
    const double tie = (std::floor(v * 1e6) + 0.5) / 1e6;
    ASSERT_EQ(FormatNumber(tie), Printf6g(tie)) << tie;
  }
  EXPECT_EQ(FormatNumber(NAN), "nan");
  EXPECT_EQ(FormatNumber(INFINITY), "inf");
  EXPECT_EQ(FormatNumber(-INFINITY), "-inf");
}

}  // namespace
}  // namespace d2tsc
