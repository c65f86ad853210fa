// Simulation-based calibration (Talts et al. 2018) of the Newell model's
// lane-cycle posterior as the default sampler draws it: theta from the
// prior, counts and departures from the likelihood, then the rank of the
// true theta among thinned posterior draws. If the sampler draws from the
// posterior the density defines, every rank is uniform; a wrong Hastings
// correction, a proposal density that is not the density of its draws, or
// chains that do not mix all show as a rank histogram that is not.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/newell_ceres_fit.h"
#include "estimation/inference/newell_fit.h"
#include "estimation/inference/r0_stretch.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc {
namespace {

// Draws from a density on [lo, hi] known up to a constant, by inverting
// its CDF on a fine grid.
class GridSampler {
 public:
  template <typename LogDensityFn>
  GridSampler(double lo, double hi, LogDensityFn log_density)
      : lo_(lo), step_((hi - lo) / (kPoints - 1)), cdf_(kPoints, 0.0) {
    std::vector<double> lp(kPoints);
    double top = -INFINITY;
    for (int i = 0; i < kPoints; ++i) {
      lp[i] = log_density(lo + i * step_);
      top = std::max(top, lp[i]);
    }
    for (int i = 1; i < kPoints; ++i)
      cdf_[i] = cdf_[i - 1] +
                0.5 * (std::exp(lp[i - 1] - top) + std::exp(lp[i] - top));
    for (double& c : cdf_) c /= cdf_.back();
  }
  double Draw(std::mt19937_64& rng) const {
    const double u = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    const int i = static_cast<int>(
        std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
    const int k = std::clamp(i, 1, kPoints - 1);
    const double w =
        (u - cdf_[k - 1]) / std::max(cdf_[k] - cdf_[k - 1], 1e-300);
    return lo_ + (k - 1 + w) * step_;
  }

 private:
  static constexpr int kPoints = 20001;
  double lo_, step_;
  std::vector<double> cdf_;
};

// One lane-cycle whose previous cycle may or may not have cleared (a
// bimodal prior on r_0), its prior's marginals, and replications drawn
// from it: theta from the prior, counts and departures from the likelihood.
struct SbcCase {
  Lane lane;
  NewellOptions priors;
  LaneCycleFitOptions fit;
  Box box;
  NewellLane nl;
  CarriedState carried;
  LaneCycle cycle;
  GpKernelOptions gp;
  std::unique_ptr<GpFactor> factor;
  std::vector<GridSampler> marginal;
  static constexpr int kReplications = 200, kBins = 10;

  SbcCase() {
    lane.fd.free_speed_m_s = 13.9;
    lane.storage_m = 300.0;
    priors.flow_sd_share = 0.0;  // the departures' sd must not depend on data
    box = NewellBox(lane, fit.bounds, priors);
    nl = NewellLaneOf(lane, priors.halt_time_s);
    // What the previous cycle passed on: maybe cleared, maybe about 4
    // vehicles left, demand 0.15 veh/s.
    carried.valid = true;
    carried.zero_share = 0.5;
    carried.residual_mean_veh = 4.0;
    carried.residual_sd_veh = 1.5;
    carried.departures_veh = 12.0;
    carried.demand_veh_s = 0.15;
    cycle.red_s = 70.0;
    cycle.green_s = 30.0;
    cycle.prev_green_s = 30.0;
    cycle.flow_complete = true;
    for (double t = 2.5; t < 100.0; t += 5.0) {
      cycle.t_s.push_back(t);
      cycle.count_veh.push_back(0.0);
    }
    cycle.cycle_flow_veh = 10.0;
    gp.shape = GpKernelShape::kExponential;
    gp.h0 = 0.4;
    gp.length_scale_s = 12.0;
    gp.eta = 0.3;
    factor = std::make_unique<GpFactor>(cycle.t_s, gp);
    // The prior does not depend on the counts: its marginals, once.
    const NewellCycleDensity prior_of(cycle, lane, *factor, priors, box,
                                      carried);
    const Point3 centre = 0.5 * (box.lower + box.upper);
    for (int d = 0; d < 3; ++d)
      marginal.emplace_back(box.lower[d], box.upper[d], [&](double v) {
        Point3 x = centre;
        x[d] = v;
        return prior_of.LogPrior(x);
      });
  }

  // A replication's truth and its lane-cycle.
  Point3 Draw(std::mt19937_64& rng, std::normal_distribution<double>& normal,
              LaneCycle* c) const {
    const Point3 truth(marginal[0].Draw(rng), marginal[1].Draw(rng),
                       marginal[2].Draw(rng));
    const NewellModel m(nl, ToNewellCycle(cycle, carried),
                        {truth[0], truth[1], truth[2]});
    *c = cycle;
    const Eigen::VectorXd z = Eigen::VectorXd::NullaryExpr(
        static_cast<int>(c->t_s.size()), [&] { return normal(rng); });
    const Eigen::VectorXd e = factor->cholesky() * z;
    for (size_t i = 0; i < c->t_s.size(); ++i)
      c->count_veh[i] = m.Count(c->t_s[i]) + e[i];
    // The density clamps a negative flow at 0, which makes the likelihood
    // inexact there: rare with about 15 arrivals a cycle expected.
    c->cycle_flow_veh =
        m.QueueDelay().departures_veh + priors.flow_sd_veh * normal(rng);
    return truth;
  }
};

// Ranks of the truths among 25 thinned draws of each chain, and the share
// of truths inside the central 90% of the draws, per coordinate.
class RankTally {
 public:
  void Add(const Point3& truth, const std::vector<ChainOutput>& chains) {
    const size_t thin = chains[0].draws.size() / 25;
    for (int d = 0; d < 3; ++d) {
      int below = 0, draws = 0;
      for (const ChainOutput& ch : chains)
        for (size_t i = thin - 1; i < ch.draws.size(); i += thin) {
          below += ch.draws[i][d] < truth[d];
          ++draws;
        }
      // Rank in 0..draws, binned.
      ++histogram_[d][std::min(kBins - 1, below * kBins / (draws + 1))];
      const double p = below / static_cast<double>(draws);
      coverage90_[d] += p >= 0.05 && p <= 0.95;
    }
    ++replications_;
  }
  // Chi-square against uniform, 9 degrees of freedom: 27.9 is its 99.9%
  // point (a fixed seed: this either passes or fails, always). The central
  // 90% credible interval covers the truth between `low` and `high` of the
  // time (binomial sd of the share: 2.1 points at 200 replications, 0.95 at
  // 1 000).
  void Check(double low, double high) const {
    const char* names[3] = {"v_n", "v_s", "r_0"};
    for (int d = 0; d < 3; ++d) {
      const double expected = static_cast<double>(replications_) / kBins;
      double chi2 = 0.0;
      std::string counts;
      for (int b = 0; b < kBins; ++b) {
        chi2 += std::pow(histogram_[d][b] - expected, 2) / expected;
        counts += std::to_string(histogram_[d][b]) + " ";
      }
      const double cover = coverage90_[d] / static_cast<double>(replications_);
      std::printf("SBC %s: chi-square %.1f, 90%% coverage %.3f\n", names[d],
                  chi2, cover);
      EXPECT_LT(chi2, 27.9) << names[d] << " rank histogram: " << counts;
      EXPECT_GE(cover, low) << names[d];
      EXPECT_LE(cover, high) << names[d];
    }
  }

 private:
  static constexpr int kBins = SbcCase::kBins;
  int histogram_[3][kBins] = {};
  int coverage90_[3] = {};
  int replications_ = 0;
};

// The copula sampler's first attempt, from the Laplace approximation at
// the MAP, at the default budget, with the reruns' share of copula
// proposals. At the first attempt's own share (0.97) one attempt of these
// bimodal cycles mixes too little: r_0 read 0.86-0.87 and the chi-squares
// 14-62 over three seeds, and the diagnostics send two thirds of them on;
// the test below checks that default, reruns included. This one checks the
// kernel itself, at a walk share that mixes in one attempt.
// 1 000 replications (0.4 s): at 200, the band of 0.85-0.95 was 2.4
// binomial sd either side, and any change of the random numbers failed it
// about once in twenty (v_s read 0.845 at one seed; 0.893, 0.903, 0.894 at
// three others with 1 000).
TEST(NewellSbcTest, RanksOfTheTruthAreUniform) {
  const SbcCase k;
  constexpr int kReplications = 1000;
  const Point3 centre = 0.5 * (k.box.lower + k.box.upper);
  SamplerOptions sampler;
  sampler.copula_independence_probability =
      sampler.copula_rerun_independence_probability;
  RankTally tally;
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> normal;
  for (int rep = 0; rep < kReplications; ++rep) {
    LaneCycle c;
    const Point3 truth = k.Draw(rng, normal, &c);
    const NewellCycleDensity target(c, k.lane, *k.factor, k.priors, k.box,
                                    k.carried);
    const CeresFitResult map =
        FitNewellCeres(c, k.nl, ToNewellCycle(c, k.carried), *k.factor, k.box,
                       target.MapPrior(), {});
    LaplaceProposal laplace;
    if (map.usable && map.has_covariance) {
      laplace.mean = Point3(map.theta.v_n, map.theta.v_s, map.theta.xi0);
      laplace.covariance = map.covariance;
    } else {
      laplace.mean = centre;
      laplace.covariance = (0.1 * (k.box.upper - k.box.lower))
                               .array()
                               .square()
                               .matrix()
                               .asDiagonal();
    }
    std::vector<std::uint64_t> seeds;
    for (int ch = 0; ch < sampler.chains; ++ch)
      seeds.push_back(StreamSeed({77, static_cast<std::uint64_t>(rep),
                                  static_cast<std::uint64_t>(ch)}));
    // In the chains' coordinate of r_0, as FitNewellLaneCycle runs them.
    const R0Stretch stretch(k.priors.r0_stretch_slope,
                            k.priors.r0_stretch_knee_veh);
    const StretchedDensity stretched(target, stretch);
    tally.Add(truth, stretch.ToTheta(RunCopulaChains(
                         stretched, stretch.ToChains(k.box), sampler,
                         stretch.ToChains(laplace), seeds)));
  }
  tally.Check(0.87, 0.93);
}

// The fit as FitNewellLane runs it, reruns included: what the user gets.
// (With chains in r_0 itself, a cleared-queue spike of 0.05 veh failed the
// test above and the reruns brought most of it back, not all: over five
// seeds the 90% coverage of v_n read 0.87. ACCURACY.md.)
TEST(NewellSbcTest, RanksOfTheTruthAreUniformAfterReruns) {
  const SbcCase k;
  RankTally tally;
  int reruns = 0, passed = 0;
  std::mt19937_64 rng(2025);
  std::normal_distribution<double> normal;
  for (int rep = 0; rep < SbcCase::kReplications; ++rep) {
    LaneCycle c;
    const Point3 truth = k.Draw(rng, normal, &c);
    std::vector<ChainOutput> chains;
    const LaneCycleEstimate fitted = FitNewellLaneCycle(
        c, k.lane, k.nl, k.factor.get(), k.fit, k.priors, NewellFitMethod{},
        k.box, k.carried, StreamSeed({2026, static_cast<std::uint64_t>(rep)}),
        &chains);
    ASSERT_EQ(fitted.status, FitStatus::kOk);
    reruns += fitted.sampler_attempts > 1;
    passed += !(fitted.flags & (kFlagRhat | kFlagLowEss));
    tally.Add(truth, chains);
  }
  // These bimodal cycles are hard: most need the chains to run on, and
  // then nearly all pass.
  std::printf("SBC: %d of %d replications rerun, %d pass R-hat and ESS\n",
              reruns, SbcCase::kReplications, passed);
  EXPECT_GE(passed, 0.95 * SbcCase::kReplications);
  // A rerun depends on the draws it follows, which spreads the coverage
  // wider than a binomial's: over eight seeds v_s read 0.82-0.955 (mean
  // 0.91), v_n 0.87-0.935 and r_0 0.87-0.915, while every chi-square stayed
  // under 18.2. So the coverage band is wider here; the chi-square is not.
  tally.Check(0.80, 0.97);
}

}  // namespace
}  // namespace d2tsc
