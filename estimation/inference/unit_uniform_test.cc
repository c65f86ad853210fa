#include "estimation/inference/unit_uniform.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>

namespace d2tsc {
namespace {

// An engine that returns one fixed word.
struct FixedEngine {
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }
  result_type word = 0;
  result_type operator()() { return word; }
};

TEST(UnitUniformTest, MapsTheTop53BitsOntoMultiplesOfTwoToTheMinus53) {
  FixedEngine e;
  EXPECT_EQ(UnitUniform(e), 0.0);
  e.word = ~std::uint64_t{0};  // the largest value stays below 1
  EXPECT_EQ(UnitUniform(e), 1.0 - 0x1.0p-53);
  e.word = std::uint64_t{1} << 63;
  EXPECT_EQ(UnitUniform(e), 0.5);
  e.word = (std::uint64_t{1} << 11) - 1;  // the low 11 bits are dropped
  EXPECT_EQ(UnitUniform(e), 0.0);
  e.word = std::uint64_t{3} << 11;
  EXPECT_EQ(UnitUniform(e), 3 * 0x1.0p-53);
}

TEST(UnitUniformTest, DrawsAreUniformOnTheUnitInterval) {
  std::mt19937_64 rng(17);
  const int n = 200000;
  int bins[10] = {};
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = UnitUniform(rng);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    ++bins[static_cast<int>(u * 10)];
  }
  EXPECT_NEAR(sum / n, 0.5, 0.003);  // sd of the mean 0.00065
  // Each decile holds n / 10 = 20 000 draws, sd about 134.
  for (int b : bins) EXPECT_NEAR(b, n / 10, 700);
}

}  // namespace
}  // namespace d2tsc
