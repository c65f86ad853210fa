#include "estimation/inference/normal_block.h"

#include <gtest/gtest.h>
#include <hwy/highway.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <random>
#include <vector>

#include "estimation/model/gp_kernels.h"

namespace d2tsc {
namespace {

constexpr int kHalf = NormalBlock::kSize / 2;

// The documented map with libm's functions.
std::vector<double> ByHand(const std::uint64_t* w) {
  std::vector<double> z(NormalBlock::kSize);
  for (int i = 0; i < kHalf; ++i) {
    const double u = (static_cast<double>(w[i] >> 11) + 1.0) * 0x1.0p-53;
    const double t = static_cast<double>(w[i + kHalf] >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u));
    const double a = 2.0 * std::numbers::pi * t - std::numbers::pi;
    z[i] = r * std::cos(a);
    z[i + kHalf] = r * std::sin(a);
  }
  return z;
}

TEST(NormalBlockTest, IsTheBoxMullerMapOfTheWordsOnEveryTarget) {
  std::mt19937_64 rng(5);
  std::vector<std::uint64_t> w(NormalBlock::kSize);
  for (auto& x : w) x = rng();
  // The extremes: u = 2^-53 (the largest radius) and u = 1 (radius 0);
  // t = 0 and t just below 1 (the angle's ends).
  w[0] = 0;
  w[1] = ~std::uint64_t{0};
  w[kHalf] = 0;
  w[kHalf + 1] = ~std::uint64_t{0};
  const std::vector<double> want = ByHand(w.data());
  EXPECT_NEAR(want[0], -std::sqrt(2.0 * 53.0 * std::log(2.0)), 1e-9);
  std::map<std::int64_t, std::vector<double>> by_target;
  for (std::int64_t t : gp_kernels::RunnableTargets()) {
    hwy::SetSupportedTargetsForTest(t);
    std::vector<double> got(NormalBlock::kSize, NAN);
    NormalBlock::Fill(w.data(), got.data());
    for (int i = 0; i < NormalBlock::kSize; ++i)
      // Highway's log, sin and cos are within a few ulp of libm's.
      EXPECT_NEAR(got[i], want[i], 1e-14 * std::max(1.0, std::abs(want[i])))
          << gp_kernels::TargetName(t) << " draw " << i;
    by_target[t] = got;
  }
  hwy::SetSupportedTargetsForTest(0);
  // The same fused arithmetic in every lane: AVX2 and AVX-512 agree to the
  // bit, so the chains do not depend on the machine's vector width.
  if (by_target.count(HWY_AVX2))
    for (std::int64_t wide : {HWY_AVX3, HWY_AVX3_DL})
      if (by_target.count(wide))
        EXPECT_EQ(by_target[HWY_AVX2], by_target[wide]);
}

TEST(NormalBlockTest, DrawsAreStandardNormalAndReproducible) {
  std::mt19937_64 a(9), b(9);
  NormalBlock na, nb;
  const int n = 256000;
  double sum = 0.0, sq = 0.0;
  int beyond = 0, below_minus_one = 0;
  for (int i = 0; i < n; ++i) {
    const double z = na(a);
    ASSERT_EQ(z, nb(b));
    sum += z;
    sq += z * z;
    beyond += std::abs(z) > 1.959964;
    below_minus_one += z < -1.0;
  }
  // sds of the estimates: mean 0.002, variance 0.0028, shares 0.0004 and
  // 0.0007; four of each.
  EXPECT_NEAR(sum / n, 0.0, 0.008);
  EXPECT_NEAR(sq / n, 1.0, 0.012);
  EXPECT_NEAR(static_cast<double>(beyond) / n, 0.05, 0.0018);
  EXPECT_NEAR(static_cast<double>(below_minus_one) / n, 0.158655, 0.0029);
  // A block takes kSize words: after n draws the engines stand n words on.
  std::mt19937_64 c(9);
  c.discard(n);
  EXPECT_EQ(a(), c());
}

}  // namespace
}  // namespace d2tsc
