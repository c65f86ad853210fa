#include "estimation/inference/copula_sampler.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/io/input_error.h"

namespace d2tsc {
namespace {

// A quiet lane-cycle's shape (copula_proposal_test.cc): log-normal rate at
// its bound, normal flow, half-normal residual queue at its bound; the
// queue traded against the rate (a ridge) when `ridge`.
class QuietPosterior : public LogDensity {
 public:
  explicit QuietPosterior(bool ridge) : ridge_(ridge) {}
  double operator()(const Point3& x) const override {
    if (x[0] <= 0 || x[2] < 0) return -INFINITY;
    const double a = (std::log(x[0]) + 5.0) / 0.8;
    const double b = (x[1] - 0.45) / 0.15;
    double c = x[2] / 0.5;
    // Ridge: r_0 + 60 v_n is what the counts see.
    if (ridge_) c = (x[2] + 60.0 * x[0] - 0.7) / 0.2;
    return -0.5 * (a * a + b * b + c * c) - std::log(x[0]);
  }

 private:
  bool ridge_;
};

// Two separated modes in r_0, weights 1/2 each: a queue that cleared or not.
class TwoModes : public LogDensity {
 public:
  double operator()(const Point3& x) const override {
    const double a = (x[0] - 0.1) / 0.01, b = (x[1] - 0.45) / 0.05;
    const double c1 = x[2] / 0.3, c2 = (x[2] - 8.0) / 0.5;
    const double m1 = std::log(2.0 / 0.3) - 0.5 * c1 * c1;
    const double m2 = std::log(1.0 / 0.5) - 0.5 * c2 * c2;
    const double top = std::max(m1, m2);
    return -0.5 * (a * a + b * b) + top +
           std::log(std::exp(m1 - top) + std::exp(m2 - top));
  }
};

Box LaneBox() {
  Box b;
  b.lower = Point3(0, 0.1, 0);
  b.upper = Point3(0.6, 1.0, 30.0);
  return b;
}

std::vector<std::uint64_t> Seeds(std::uint64_t base) {
  return {base, base + 1, base + 2, base + 3};
}

ConvergenceDiagnostics DiagnoseCoordinate(const std::vector<ChainOutput>& c,
                                          int d) {
  const int m = static_cast<int>(c.size());
  const int n = static_cast<int>(c[0].draws.size());
  std::vector<double> v;
  for (const ChainOutput& chain : c)
    for (const Point3& x : chain.draws) v.push_back(x[d]);
  return Diagnose({v.data(), m, n});
}

bool PassesStan(const std::vector<ChainOutput>& chains) {
  for (int d = 0; d < 3; ++d) {
    const ConvergenceDiagnostics g = DiagnoseCoordinate(chains, d);
    if (!(g.rhat <= 1.01 && g.ess_bulk >= 400 && g.ess_tail >= 400))
      return false;
  }
  return true;
}

// The lane-cycle fit's rule (newell_fit.cc): a first attempt, and where its
// diagnostics fail up to copula_retries continuations, each with
// copula_retry_factor times the kept draws. On this target a first attempt
// passes about 60% of the time (17 and 23 of 29 seeds, without and with the
// ridge); the continuations passed all 29.
TEST(CopulaSamplerTest, PassesStansThresholdsOnAQuietLaneCycle) {
  const SamplerOptions o;
  for (bool ridge : {false, true}) {
    const QuietPosterior target(ridge);
    // A Laplace approximation as poor as the MAP gives: at the mode, with
    // a covariance that misses the skew.
    LaplaceProposal laplace;
    laplace.mean = Point3(0.003, 0.45, ridge ? 0.5 : 0.05);
    laplace.covariance = Eigen::Vector3d(1e-6, 0.02, 0.04).asDiagonal();
    int first_passes = 0;
    const int seeds = 8;
    for (int s = 0; s < seeds; ++s) {
      const std::uint64_t seed = 11 + 7 * s;
      std::vector<ChainOutput> chains =
          RunCopulaChains(target, LaneBox(), o, laplace, Seeds(seed));
      ASSERT_EQ(chains.size(), 4u);
      const int kept =
          o.iterations - o.copula_rounds * o.copula_round_iterations();
      for (const ChainOutput& c : chains) {
        ASSERT_EQ(static_cast<int>(c.draws.size()), kept);
        EXPECT_FALSE(c.adaptation_failed);
        EXPECT_EQ(c.nonfinite, 0);
      }
      bool pass = PassesStan(chains);
      first_passes += pass;
      int n = kept;
      for (int attempt = 1; attempt <= o.copula_retries && !pass; ++attempt) {
        n = static_cast<int>(n * o.copula_retry_factor);
        chains = ContinueCopulaChains(target, LaneBox(), o, chains,
                                      Seeds(1000 * seed + attempt), n);
        pass = PassesStan(chains);
      }
      EXPECT_TRUE(pass) << "ridge " << ridge << " seed " << seed;
      if (ridge) continue;
      // Moments of the known marginals: E r_0 = 0.5 sqrt(2 / pi), median
      // v_n = exp(-5).
      std::vector<double> vn;
      double vs = 0.0, r0 = 0.0;
      for (const ChainOutput& c : chains)
        for (const Point3& x : c.draws) {
          vn.push_back(x[0]);
          vs += x[1];
          r0 += x[2];
        }
      const double n_draws = static_cast<double>(vn.size());
      std::sort(vn.begin(), vn.end());
      // Within four Monte Carlo sds, from each coordinate's bulk ESS: sd
      // 0.15 for v_s, 0.5 sqrt(1 - 2 / pi) for r_0, and about 1.25 x 0.8
      // for the median of log v_n.
      auto tolerance = [&](int d, double sd) {
        return 4.0 * sd / std::sqrt(DiagnoseCoordinate(chains, d).ess_bulk);
      };
      // v_s's normal is cut at the box, [0.1, 1]: its mean is 0.45 + 0.15
      // (phi(a) - phi(b)) / (Phi(b) - Phi(a)), a = -7 / 3, b = 11 / 3.
      const double a = -7.0 / 3.0, b = 11.0 / 3.0;
      auto phi = [](double z) {
        return std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
      };
      auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
      const double vs_mean =
          0.45 + 0.15 * (phi(a) - phi(b)) / (Phi(b) - Phi(a));
      EXPECT_NEAR(vs / n_draws, vs_mean, tolerance(1, 0.15)) << "seed " << seed;
      EXPECT_NEAR(r0 / n_draws, 0.5 * std::sqrt(2.0 / M_PI),
                  tolerance(2, 0.5 * std::sqrt(1.0 - 2.0 / M_PI)))
          << "seed " << seed;
      EXPECT_NEAR(std::log(SortedQuantile(vn, 0.5)), -5.0,
                  tolerance(0, 1.25 * 0.8))
          << "seed " << seed;
    }
    // Most first attempts pass: the continuations are the exception.
    EXPECT_GE(first_passes, seeds / 2) << "ridge " << ridge;
  }
}

// A Laplace approximation near QuietPosterior's mode.
LaplaceProposal NearTheQuietMode() {
  LaplaceProposal laplace;
  laplace.mean = Point3(0.007, 0.45, 0.3);
  laplace.covariance = Eigen::Vector3d(1e-5, 0.02, 0.1).asDiagonal();
  return laplace;
}

TEST(CopulaSamplerTest, SameSeedsSameDraws) {
  const QuietPosterior target(false);
  const LaplaceProposal laplace = NearTheQuietMode();
  const SamplerOptions o;
  const auto a = RunCopulaChains(target, LaneBox(), o, laplace, Seeds(3));
  const auto b = RunCopulaChains(target, LaneBox(), o, laplace, Seeds(3));
  const auto c = RunCopulaChains(target, LaneBox(), o, laplace, Seeds(4));
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a[k].draws, b[k].draws);
    EXPECT_NE(a[k].draws, c[k].draws);
  }
}

// An early check that says go on leaves every draw, count and state as a
// run without it; one that says stop leaves the first copula_early_kept
// kept draws of that run, having been shown exactly those.
TEST(CopulaSamplerTest, AnEarlyCheckStopsOrLeavesTheDrawsAsTheyWere) {
  const QuietPosterior target(true);
  const LaplaceProposal laplace = NearTheQuietMode();
  const SamplerOptions o;
  ASSERT_EQ(o.copula_early_kept % 128, 0);
  const int kept = o.copula_kept_iterations();
  ASSERT_LT(o.copula_early_kept, kept);
  const auto plain = RunCopulaChains(target, LaneBox(), o, laplace, Seeds(5));
  int looks = 0;
  EarlyCheck go_on;
  go_on.stop = [&](const std::vector<ChainOutput>& so_far) {
    ++looks;
    EXPECT_EQ(so_far.size(), 4u);
    for (size_t c = 0; c < so_far.size(); ++c) {
      EXPECT_EQ(so_far[c].draws.size(),
                static_cast<size_t>(o.copula_early_kept));
      EXPECT_TRUE(std::equal(so_far[c].draws.begin(), so_far[c].draws.end(),
                             plain[c].draws.begin()));
    }
    return false;
  };
  const auto went_on =
      RunCopulaChains(target, LaneBox(), o, laplace, Seeds(5), &go_on);
  EXPECT_EQ(looks, 1);
  EXPECT_FALSE(go_on.stopped);
  EarlyCheck stop;
  stop.stop = [](const std::vector<ChainOutput>&) { return true; };
  const auto stopped =
      RunCopulaChains(target, LaneBox(), o, laplace, Seeds(5), &stop);
  EXPECT_TRUE(stop.stopped);
  for (int c = 0; c < 4; ++c) {
    EXPECT_EQ(went_on[c].draws, plain[c].draws);
    EXPECT_EQ(went_on[c].accepted, plain[c].accepted);
    EXPECT_EQ(went_on[c].proposals, plain[c].proposals);
    ASSERT_EQ(stopped[c].draws.size(),
              static_cast<size_t>(o.copula_early_kept));
    EXPECT_TRUE(std::equal(stopped[c].draws.begin(), stopped[c].draws.end(),
                           plain[c].draws.begin()));
    EXPECT_EQ(stopped[c].proposals, o.copula_early_kept);
  }
  // No early look without one asked for, or with copula_early_kept 0.
  SamplerOptions none = o;
  none.copula_early_kept = 0;
  EarlyCheck unused;
  unused.stop = [&](const std::vector<ChainOutput>&) {
    ADD_FAILURE() << "looked";
    return true;
  };
  const auto full =
      RunCopulaChains(target, LaneBox(), none, laplace, Seeds(5), &unused);
  EXPECT_EQ(full[0].draws, plain[0].draws);
}

// A first attempt proposes from the copula at copula_independence_
// probability, the attempts that run its chains on at copula_rerun_
// independence_probability: each share changes its own attempt's draws
// and not the other's.
TEST(CopulaSamplerTest, FirstAttemptsAndRerunsEachUseTheirOwnShare) {
  const QuietPosterior target(true);
  const LaplaceProposal laplace = NearTheQuietMode();
  SamplerOptions o;
  o.copula_independence_probability = 0.97;
  o.copula_rerun_independence_probability = 0.8;
  SamplerOptions first = o, rerun = o;
  first.copula_independence_probability = 0.5;
  rerun.copula_rerun_independence_probability = 0.5;
  const auto a = RunCopulaChains(target, LaneBox(), o, laplace, Seeds(7));
  EXPECT_EQ(
      RunCopulaChains(target, LaneBox(), rerun, laplace, Seeds(7))[0].draws,
      a[0].draws);
  EXPECT_NE(
      RunCopulaChains(target, LaneBox(), first, laplace, Seeds(7))[0].draws,
      a[0].draws);
  const auto on = ContinueCopulaChains(target, LaneBox(), o, a, Seeds(8), 1400);
  EXPECT_EQ(ContinueCopulaChains(target, LaneBox(), first, a, Seeds(8), 1400)[0]
                .draws,
            on[0].draws);
  EXPECT_NE(ContinueCopulaChains(target, LaneBox(), rerun, a, Seeds(8), 1400)[0]
                .draws,
            on[0].draws);
  // Each share must leave random-walk steps room beside the global ones.
  SamplerOptions full = o;
  full.copula_rerun_independence_probability =
      1.0 - o.copula_global_probability;
  try {
    full.Validate();
    FAIL() << "no error";
  } catch (const OptionError& e) {
    EXPECT_EQ(e.field(), "copula_rerun_independence_probability");
  }
}

TEST(CopulaSamplerTest, ContinuingJoinsChainsStuckInDifferentModes) {
  // Two chains found the cleared queue, two the standing one, and none
  // crossed (what R-hat flags on a lane-cycle).
  const TwoModes target;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n;
  std::vector<ChainOutput> stuck(4);
  for (int c = 0; c < 4; ++c)
    for (int i = 0; i < 700; ++i)
      stuck[c].draws.emplace_back(
          0.1 + 0.01 * n(rng), 0.45 + 0.05 * n(rng),
          c < 2 ? std::abs(0.3 * n(rng)) : 8.0 + 0.5 * n(rng));
  EXPECT_GT(DiagnoseCoordinate(stuck, 2).rhat, 1.5);
  const SamplerOptions o;
  const std::vector<ChainOutput> joined =
      ContinueCopulaChains(target, LaneBox(), o, stuck, Seeds(21), 2800);
  ASSERT_EQ(joined[0].draws.size(), 2800u);
  // Every chain visits both modes in about their weights (acceptance is
  // about 0.3 here, some 500 effective draws per chain: a share's sd is
  // about 0.02).
  double all = 0.0;
  for (const ChainOutput& c : joined) {
    double cleared = 0.0;
    for (const Point3& x : c.draws) cleared += x[2] < 4.0;
    EXPECT_NEAR(cleared / c.draws.size(), 0.5, 0.12);
    all += cleared / c.draws.size() / 4;
  }
  EXPECT_NEAR(all, 0.5, 0.05);
  EXPECT_LE(DiagnoseCoordinate(joined, 2).rhat, 1.01);
}

}  // namespace
}  // namespace d2tsc
