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
#include <random>
#include <vector>

#include "estimation/inference/copula_sampler.h"
#include "estimation/inference/newell_ceres_fit.h"
#include "estimation/inference/newell_fit.h"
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

TEST(NewellSbcTest, RanksOfTheTruthAreUniform) {
  Lane lane;
  lane.fd.free_speed_m_s = 13.9;
  lane.storage_m = 300.0;
  NewellOptions priors;
  priors.flow_sd_share = 0.0;  // the departures' sd must not depend on data
  LaneCycleFitOptions fit;
  const Box box = NewellBox(lane, fit.bounds, priors);
  const NewellLane nl = NewellLaneOf(lane, priors.halt_time_s);
  // What the previous cycle passed on: maybe cleared, maybe about 4
  // vehicles left (a bimodal prior on r_0), demand 0.15 veh/s.
  CarriedState carried;
  carried.valid = true;
  carried.zero_share = 0.5;
  carried.residual_mean_veh = 4.0;
  carried.residual_sd_veh = 1.5;
  carried.departures_veh = 12.0;
  carried.demand_veh_s = 0.15;
  LaneCycle cycle;
  cycle.red_s = 70.0;
  cycle.green_s = 30.0;
  cycle.prev_green_s = 30.0;
  cycle.flow_complete = true;
  for (double t = 2.5; t < 100.0; t += 5.0) {
    cycle.t_s.push_back(t);
    cycle.count_veh.push_back(0.0);
  }
  cycle.cycle_flow_veh = 10.0;
  GpKernelOptions gp;
  gp.shape = GpKernelShape::kExponential;
  gp.h0 = 0.4;
  gp.length_scale_s = 12.0;
  gp.eta = 0.3;
  const GpFactor factor(cycle.t_s, gp);
  const NewellCycle geometry = ToNewellCycle(cycle, carried);

  // The prior does not depend on the counts: its marginals, once.
  const NewellCycleDensity prior_of(cycle, lane, factor, priors, box, carried);
  const Point3 centre = 0.5 * (box.lower + box.upper);
  std::vector<GridSampler> marginal;
  for (int d = 0; d < 3; ++d)
    marginal.emplace_back(box.lower[d], box.upper[d], [&](double v) {
      Point3 x = centre;
      x[d] = v;
      return prior_of.LogPrior(x);
    });

  const int replications = 200, thin = 28, bins = 10;
  const SamplerOptions sampler;
  std::vector<std::vector<int>> histogram(3, std::vector<int>(bins, 0));
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> normal;
  int coverage90[3] = {0, 0, 0};
  for (int rep = 0; rep < replications; ++rep) {
    const Point3 truth(marginal[0].Draw(rng), marginal[1].Draw(rng),
                       marginal[2].Draw(rng));
    const NewellModel m(nl, geometry, {truth[0], truth[1], truth[2]});
    LaneCycle c = cycle;
    const Eigen::VectorXd z = Eigen::VectorXd::NullaryExpr(
        static_cast<int>(c.t_s.size()), [&] { return normal(rng); });
    const Eigen::VectorXd e = factor.cholesky() * z;
    for (size_t i = 0; i < c.t_s.size(); ++i)
      c.count_veh[i] = m.Count(c.t_s[i]) + e[i];
    c.cycle_flow_veh =
        m.QueueDelay().departures_veh + priors.flow_sd_veh * normal(rng);
    // The density clamps a negative flow at 0, which makes the likelihood
    // inexact there: rare with about 15 arrivals a cycle expected.
    const NewellCycleDensity target(c, lane, factor, priors, box, carried);
    const CeresFitResult map =
        FitNewellCeres(c, nl, geometry, factor, box, target.MapPrior(), {});
    LaplaceProposal laplace;
    if (map.usable && map.has_covariance) {
      laplace.mean = Point3(map.theta.v_n, map.theta.v_s, map.theta.xi0);
      laplace.covariance = map.covariance;
    } else {
      laplace.mean = centre;
      laplace.covariance = (0.1 * (box.upper - box.lower))
                               .array()
                               .square()
                               .matrix()
                               .asDiagonal();
    }
    std::vector<std::uint64_t> seeds;
    for (int ch = 0; ch < sampler.chains; ++ch)
      seeds.push_back(StreamSeed({77, static_cast<std::uint64_t>(rep),
                                  static_cast<std::uint64_t>(ch)}));
    const std::vector<ChainOutput> chains =
        RunCopulaChains(target, box, sampler, laplace, seeds);
    for (int d = 0; d < 3; ++d) {
      int below = 0, draws = 0;
      for (const ChainOutput& ch : chains)
        for (size_t i = thin - 1; i < ch.draws.size(); i += thin) {
          below += ch.draws[i][d] < truth[d];
          ++draws;
        }
      // Rank in 0..draws, binned.
      const int bin = std::min(bins - 1, below * bins / (draws + 1));
      ++histogram[d][bin];
      const double p = below / static_cast<double>(draws);
      coverage90[d] += p >= 0.05 && p <= 0.95;
    }
  }
  // Chi-square against uniform, 9 degrees of freedom: 27.9 is its 99.9%
  // point (a fixed seed: this either passes or fails, always).
  const char* names[3] = {"v_n", "v_s", "r_0"};
  for (int d = 0; d < 3; ++d) {
    const double expected = static_cast<double>(replications) / bins;
    double chi2 = 0.0;
    std::string counts;
    for (int b = 0; b < bins; ++b) {
      chi2 += std::pow(histogram[d][b] - expected, 2) / expected;
      counts += std::to_string(histogram[d][b]) + " ";
    }
    EXPECT_LT(chi2, 27.9) << names[d] << " rank histogram: " << counts;
    // The central 90% credible interval covers the truth 85-95% of the time
    // (binomial sd of the share at 200 replications: 2.1 points).
    EXPECT_GE(coverage90[d], 0.85 * replications) << names[d];
    EXPECT_LE(coverage90[d], 0.95 * replications) << names[d];
  }
}

}  // namespace
}  // namespace d2tsc
