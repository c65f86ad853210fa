#include "estimation/model/gp_kernels.h"

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

namespace d2tsc::gp_kernels {
namespace {

constexpr int kB = kBlock;

// A lower-triangular matrix of n rows (padded to blocks of 8), stored both
// dense and as the kernels' blocks, and a padded residual.
struct Case {
  int n = 0, padded = 0;
  std::vector<double> dense;   // padded x padded, column-major
  std::vector<double> blocks;  // (I, J) blocks, J <= I, each column-major
  std::vector<double> r;
  explicit Case(int n_rows, std::uint64_t seed) : n(n_rows) {
    padded = (n + kB - 1) / kB * kB;
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal;
    dense.assign(static_cast<size_t>(padded) * padded, 0.0);
    for (int j = 0; j < n; ++j)
      for (int i = j; i < n; ++i) dense[j * padded + i] = normal(rng);
    for (int bi = 0; bi < padded / kB; ++bi)
      for (int bj = 0; bj <= bi; ++bj)
        for (int c = 0; c < kB; ++c)
          for (int row = 0; row < kB; ++row)
            blocks.push_back(dense[(bj * kB + c) * padded + bi * kB + row]);
    r.assign(padded, 0.0);
    for (int i = 0; i < n; ++i) r[i] = normal(rng);
  }
};

// Plain loops, in long double: the reference every target is held to.
long double ReferenceNorm(const Case& c) {
  long double total = 0.0L;
  for (int i = 0; i < c.n; ++i) {
    long double w = 0.0L;
    for (int j = 0; j <= i; ++j)
      w += static_cast<long double>(c.dense[j * c.padded + i]) * c.r[j];
    total += w * w;
  }
  return total;
}

// The kernels' results under one target.
struct Results {
  double norm = 0.0;
  std::vector<double> prefix;
};

Results RunAll(const Case& c) {
  Results out;
  out.norm = WhitenedSquaredNorm(c.blocks.data(), c.padded / kB, c.r.data());
  out.prefix.assign(c.padded, NAN);
  // The dense matrix serves as a column-major S with `padded` rows.
  SmoothPrefix(c.dense.data(), c.padded, c.n, c.r.data(), c.n,
               out.prefix.data());
  return out;
}

TEST(GpKernelsTest, EveryTargetMatchesTheReferenceAndFmaTargetsAgreeBitForBit) {
  const std::vector<std::int64_t> targets = RunnableTargets();
  ASSERT_FALSE(targets.empty());
  // This binary always carries a path the CPU can run beside its best.
  std::cout << "SIMD targets on this CPU:";
  for (std::int64_t t : targets) std::cout << " " << TargetName(t);
  std::cout << " (dispatching " << ActiveTarget() << ")\n";
  for (int n : {1, 7, 8, 13, 24, 36}) {
    const Case c(n, 100 + n);
    const long double want = ReferenceNorm(c);
    std::map<std::int64_t, Results> by_target;
    for (std::int64_t t : targets) {
      hwy::SetSupportedTargetsForTest(t);
      ASSERT_EQ(ActiveTarget(), TargetName(t));
      const Results got = RunAll(c);
      // Against long double plain loops: 1e-13 relative covers the
      // rounding of either order of summation at these sizes.
      EXPECT_NEAR(got.norm, static_cast<double>(want),
                  1e-13 * static_cast<double>(want))
          << TargetName(t) << " n=" << n;
      for (int i = 0; i < n; ++i) {
        long double s = 0.0L, scale = 0.0L;
        for (int j = 0; j < n; ++j) {
          const long double term =
              static_cast<long double>(c.dense[j * c.padded + i]) * c.r[j];
          s += term;
          scale += std::fabs(term);
        }
        EXPECT_NEAR(got.prefix[i], static_cast<double>(s),
                    1e-14 * static_cast<double>(scale) + 1e-300)
            << TargetName(t) << " n=" << n << " row " << i;
      }
      by_target[t] = got;
    }
    hwy::SetSupportedTargetsForTest(0);
    // AVX2 and AVX-512 both fuse every multiply-add: the same bits, so a
    // binary gives the same estimates on either kind of machine.
    if (!by_target.count(HWY_AVX2)) continue;
    const Results& a = by_target[HWY_AVX2];
    for (std::int64_t wide : {HWY_AVX3, HWY_AVX3_DL}) {
      if (!by_target.count(wide)) continue;
      const Results& b = by_target[wide];
      EXPECT_EQ(a.norm, b.norm) << TargetName(wide) << " n=" << n;
      for (int i = 0; i < n; ++i)
        EXPECT_EQ(a.prefix[i], b.prefix[i]) << TargetName(wide) << " " << i;
    }
  }
}

TEST(GpKernelsTest, SmoothPrefixWritesWholeBlocksOnlyAsFarAsAsked) {
  const Case c(20, 7);  // 24 padded rows: three blocks
  std::vector<double> out(c.padded, NAN);
  SmoothPrefix(c.dense.data(), c.padded, c.n, c.r.data(), 9, out.data());
  for (int i = 0; i < 16; ++i) EXPECT_FALSE(std::isnan(out[i])) << i;
  for (int i = 16; i < 24; ++i) EXPECT_TRUE(std::isnan(out[i])) << i;
  SmoothPrefix(c.dense.data(), c.padded, c.n, c.r.data(), 0, out.data());
}

}  // namespace
}  // namespace d2tsc::gp_kernels
