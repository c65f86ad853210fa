#include "estimation/inference/radix_order.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

namespace d2tsc {
namespace {

// The reference: a stable comparison sort of the indices.
std::vector<int> StableOrder(const std::vector<double>& v) {
  std::vector<int> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return v[a] < v[b]; });
  return order;
}

TEST(RadixOrderTest, MatchesAStableSortOnMixedSignsTiesAndMagnitudes) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  RadixWorkspace w;
  for (int n : {0, 1, 2, 3, 17, 256, 257, 2500, 5000}) {
    std::vector<double> v(n);
    for (int i = 0; i < n; ++i) {
      // Repeats (an MH chain's rejections), both signs, and magnitudes from
      // 1e-300 to 1e300, so that every byte of the key varies somewhere.
      if (i > 0 && i % 3 == 0) {
        v[i] = v[i - 1];
      } else {
        v[i] =
            normal(rng) * std::pow(10.0, static_cast<int>(rng() % 601) - 300);
      }
    }
    std::vector<int> order;
    RadixOrder(v.data(), n, &order, &w);
    // Ties in index order: the same permutation as the stable sort.
    EXPECT_EQ(order, StableOrder(v)) << "n = " << n;
    std::vector<double> sorted = v;
    RadixSort(&sorted, &w);
    std::vector<double> expected = v;
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(sorted, expected) << "n = " << n;
  }
}

// Values that share the keys' top 32 bits without being equal: a few, which
// the insertion pass orders, and many (all within a relative 1e-9), which
// take the full sort. Both must give the stable order.
TEST(RadixOrderTest, OrdersValuesThatDifferOnlyInTheirLowBits) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> unit;
  RadixWorkspace w;
  for (int packed_every : {1, 7, 100}) {
    for (int n : {2, 33, 640, 3001}) {
      std::vector<double> v(n);
      for (int i = 0; i < n; ++i) {
        const double base = i % packed_every == 0 ? 0.125 : 1.0 + unit(rng);
        // A low-bit offset, reversed against the index so the prefix sort
        // leaves them out of order; some exact repeats.
        v[i] = i % 5 == 4 ? v[i - 1]
                          : base * (1.0 + 1e-12 * static_cast<double>(n - i));
      }
      std::vector<int> order;
      RadixOrder(v.data(), n, &order, &w);
      EXPECT_EQ(order, StableOrder(v))
          << "n = " << n << ", packed every " << packed_every;
      std::vector<double> sorted = v;
      RadixSort(&sorted, &w);
      std::vector<double> expected = v;
      std::sort(expected.begin(), expected.end());
      EXPECT_EQ(sorted, expected)
          << "n = " << n << ", packed every " << packed_every;
    }
  }
}

TEST(RadixOrderTest, OrdersSignedZerosInfinitiesAndSubnormals) {
  const double inf = std::numeric_limits<double>::infinity();
  const double tiny = std::numeric_limits<double>::denorm_min();
  const std::vector<double> v = {1.0, -0.0, inf, 0.0, -tiny, tiny, -inf, -1.0};
  std::vector<int> order;
  RadixWorkspace w;
  RadixOrder(v.data(), static_cast<int>(v.size()), &order, &w);
  // -0.0 before +0.0 (its bits are smaller), the rest by value.
  EXPECT_EQ(order, (std::vector<int>{6, 7, 4, 1, 3, 5, 0, 2}));
}

// A few distinct values, each repeated all over the array (the other cases
// repeat only neighbours): equal values far apart must still come in index
// order.
TEST(RadixOrderTest, TiesSpreadOverTheArrayKeepTheirIndexOrder) {
  std::mt19937_64 rng(3);
  const std::vector<double> levels = {-2.5, 0.125, 0.75, 3.0, 1e6};
  RadixWorkspace w;
  for (int n : {2, 3, 4, 5, 64, 999, 1000}) {
    std::vector<double> v(n);
    for (double& x : v) x = levels[rng() % levels.size()];
    std::vector<int> order;
    RadixOrder(v.data(), n, &order, &w);
    EXPECT_EQ(order, StableOrder(v)) << "n = " << n;
  }
}

TEST(RadixOrderTest, ConstantValuesKeepTheirIndexOrder) {
  // Every pass is skipped: the identity order, and the values unchanged.
  const std::vector<double> v(100, 0.25);
  std::vector<int> order;
  RadixWorkspace w;
  RadixOrder(v.data(), 100, &order, &w);
  std::vector<int> identity(100);
  std::iota(identity.begin(), identity.end(), 0);
  EXPECT_EQ(order, identity);
  std::vector<double> s = v;
  RadixSort(&s, &w);
  EXPECT_EQ(s, v);
}

}  // namespace
}  // namespace d2tsc
