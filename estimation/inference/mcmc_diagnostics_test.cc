#include "estimation/inference/mcmc_diagnostics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace d2tsc {
namespace {

// m chains of n AR(1) draws x_i = phi x_{i-1} + e, plus a per-chain offset.
std::vector<double> Ar1(int m, int n, double phi, std::uint64_t seed,
                        double offset_step = 0.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal;
  std::vector<double> out;
  for (int c = 0; c < m; ++c) {
    double x = normal(rng) / std::sqrt(1 - phi * phi);
    for (int i = 0; i < n; ++i) {
      x = phi * x + normal(rng);
      out.push_back(x + c * offset_step);
    }
  }
  return out;
}

TEST(McmcDiagnosticsTest, IndependentDrawsHaveRhatOneAndFullEss) {
  const std::vector<double> x = Ar1(4, 1000, 0.0, 1);
  const ConvergenceDiagnostics d = Diagnose({x.data(), 4, 1000});
  EXPECT_LT(d.rhat, 1.01);
  EXPECT_NEAR(d.ess_bulk, 4000, 600);
  EXPECT_GT(d.ess_tail, 2500);
}

TEST(McmcDiagnosticsTest, Ar1EssMatchesTheory) {
  // ESS of an AR(1) chain is N (1 - phi) / (1 + phi).
  const double phi = 0.8;
  const std::vector<double> x = Ar1(4, 5000, phi, 2);
  const double want = 20000 * (1 - phi) / (1 + phi);
  EXPECT_NEAR(EffectiveSampleSize({x.data(), 4, 5000}), want, 0.2 * want);
  EXPECT_NEAR(Diagnose({x.data(), 4, 5000}).ess_bulk, want, 0.2 * want);
}

TEST(McmcDiagnosticsTest, ChainsInDifferentPlacesHaveLargeRhat) {
  const std::vector<double> x = Ar1(4, 500, 0.5, 3, /*offset_step=*/2.0);
  EXPECT_GT(SplitRhat({x.data(), 4, 500}), 1.5);
  EXPECT_GT(Diagnose({x.data(), 4, 500}).rhat, 1.5);
}

TEST(McmcDiagnosticsTest, TrendWithinOneChainIsCaughtBySplitting) {
  std::vector<double> x;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 1000; ++i) x.push_back(i * 0.01 + normal(rng));
  EXPECT_GT(SplitRhat({x.data(), 1, 1000}), 1.2);
}

TEST(McmcDiagnosticsTest, ScaleDifferenceIsCaughtByFolding) {
  // Same location, different spread: bulk R-hat misses it, folded catches it.
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<double> x;
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < 1000; ++i)
      x.push_back(normal(rng) * (c < 2 ? 1.0 : 4.0));
  EXPECT_GT(Diagnose({x.data(), 4, 1000}).rhat, 1.05);
}

TEST(McmcDiagnosticsTest, ConstantDrawsAreUndefinedNotConverged) {
  const std::vector<double> x(400, 1.5);
  const ConvergenceDiagnostics d = Diagnose({x.data(), 4, 100});
  EXPECT_TRUE(std::isnan(d.rhat));
}

TEST(McmcDiagnosticsTest, SummarizeDrawsMatchesSeparateFunctions) {
  for (int n : {500, 501, 7}) {
    std::vector<double> x = Ar1(4, n, 0.6, 6 + n, 0.3);
    for (double& v : x) v = std::round(v * 4) / 4;  // ties across chains
    // Runs of repeats, as MH rejections give, some across the split points.
    std::mt19937_64 rng(n);
    for (size_t k = 1; k < x.size(); ++k)
      if (k % n != 0 && rng() % 3 != 0) x[k] = x[k - 1];
    const QuantitySummary s = SummarizeDraws({x.data(), 4, n});
    const ConvergenceDiagnostics d = Diagnose({x.data(), 4, n});
    std::vector<double> copy = x;
    const PosteriorSummary p = Summarize(copy);
    // The diagnostics sum per run, not per draw: the same to rounding.
    EXPECT_NEAR(s.diagnostics.rhat, d.rhat, 1e-12 * d.rhat);
    EXPECT_NEAR(s.diagnostics.ess_bulk, d.ess_bulk, 1e-12 * d.ess_bulk);
    EXPECT_NEAR(s.diagnostics.ess_tail, d.ess_tail, 1e-12 * d.ess_tail);
    EXPECT_DOUBLE_EQ(s.posterior.q05, p.q05);
    EXPECT_DOUBLE_EQ(s.posterior.q25, p.q25);
    EXPECT_DOUBLE_EQ(s.posterior.q50, p.q50);
    EXPECT_DOUBLE_EQ(s.posterior.q75, p.q75);
    EXPECT_DOUBLE_EQ(s.posterior.q95, p.q95);
    EXPECT_NEAR(s.posterior.mean, p.mean, 1e-12);
    EXPECT_NEAR(s.posterior.sd, p.sd, 1e-12);
    // Without diagnostics the quantiles come by selection, not by a sort.
    const DrawRuns runs =
        DrawRuns::Find(4, n, [&](int k) { return x[k] == x[k - 1]; });
    std::vector<double> value;
    for (int first : runs.first) value.push_back(x[first]);
    const PosteriorSummary q =
        SummarizeRuns(runs, value.data(), false).posterior;
    EXPECT_DOUBLE_EQ(q.q05, p.q05);
    EXPECT_DOUBLE_EQ(q.q25, p.q25);
    EXPECT_DOUBLE_EQ(q.q50, p.q50);
    EXPECT_DOUBLE_EQ(q.q75, p.q75);
    EXPECT_DOUBLE_EQ(q.q95, p.q95);
    EXPECT_NEAR(q.mean, p.mean, 1e-12);
    // The moments alone: the same mean and sd, no quantiles.
    const PosteriorSummary m = SummarizeRunMoments(runs, value.data());
    EXPECT_EQ(m.mean, q.mean);
    EXPECT_EQ(m.sd, q.sd);
    EXPECT_NEAR(m.sd, p.sd, 1e-12);
    EXPECT_TRUE(std::isnan(m.q05) && std::isnan(m.q50) && std::isnan(m.q95));
  }
}

// Folded values that tie across the median in large groups (draws of -2 ..
// 2): the folded order is merged from both ends, and a tie group that
// spans the middle must be split between the two merges exactly once.
TEST(McmcDiagnosticsTest, FoldedTiesAcrossTheMedianMatchTheDraws) {
  for (int n : {200, 201, 9}) {
    std::mt19937_64 rng(40 + n);
    std::vector<double> x(4 * static_cast<size_t>(n));
    for (size_t k = 0; k < x.size(); ++k)
      x[k] = (k % n != 0 && rng() % 2 == 0)
                 ? x[k - 1]
                 : static_cast<double>(static_cast<int>(rng() % 5) - 2);
    const QuantitySummary s = SummarizeDraws({x.data(), 4, n});
    const ConvergenceDiagnostics d = Diagnose({x.data(), 4, n});
    EXPECT_NEAR(s.diagnostics.rhat, d.rhat, 1e-12 * d.rhat) << n;
    EXPECT_NEAR(s.diagnostics.ess_bulk, d.ess_bulk, 1e-12 * d.ess_bulk) << n;
  }
}

// The run path counts the tail indicators' lag products in 64-bit words:
// slow chains (autocorrelation past lag 200) and split lengths that are not
// whole words check the shifts across word boundaries against the draws.
TEST(McmcDiagnosticsTest, TailEssOfSlowChainsMatchesTheDraws) {
  for (int n : {1001, 700, 258}) {
    std::vector<double> x = Ar1(4, n, 0.99, 40 + n);
    std::mt19937_64 rng(n);
    for (size_t k = 1; k < x.size(); ++k)
      if (k % n != 0 && rng() % 2 == 0) x[k] = x[k - 1];
    const ConvergenceDiagnostics d = Diagnose({x.data(), 4, n});
    const QuantitySummary s = SummarizeDraws({x.data(), 4, n});
    ASSERT_TRUE(std::isfinite(d.ess_tail));
    EXPECT_LT(d.ess_tail, 0.05 * 4 * n);  // the lags reach far
    EXPECT_NEAR(s.diagnostics.ess_tail, d.ess_tail, 1e-10 * d.ess_tail);
    EXPECT_NEAR(s.diagnostics.ess_bulk, d.ess_bulk, 1e-10 * d.ess_bulk);
  }
}

TEST(McmcDiagnosticsTest, SummarizeQuantilesByHand) {
  std::vector<double> v = {5, 1, 4, 2, 3};  // sorted 1..5
  const PosteriorSummary s = Summarize(v);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.q50, 3.0);
  EXPECT_DOUBLE_EQ(s.q05, 1.2);  // h = 4 * 0.05 = 0.2
  EXPECT_DOUBLE_EQ(s.q95, 4.8);
  EXPECT_NEAR(s.sd, std::sqrt(2.5), 1e-12);
}

}  // namespace
}  // namespace d2tsc
