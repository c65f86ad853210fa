// MhSampler: Metropolis-Hastings chains over a bounded 3-parameter box
// (DESIGN.md §7). Two proposal schemes:
//  - adaptive random walk (default): Gaussian steps reflected at the box
//    edges, mixed with occasional uniform proposals over the box; during
//    warm-up the step scale is tuned towards a target acceptance rate and the
//    proposal shape is set from the covariance of three successive warm-up
//    windows (2.38^2/d scaling). After warm-up the kernel is fixed, so the
//    kept draws come from a valid Markov chain; it then also proposes, half
//    of the time, from a multivariate t fitted to the end of warm-up
//    (independence MH with its Hastings correction).
//  - the paper's sampler: independent uniform proposals over the box, no
//    warm-up; the estimate is the mean of the accepted samples after the first
//    75% of them are discarded.
// The sampler knows nothing of traffic: it samples any LogDensity. Summaries
// and diagnostics live in mcmc_diagnostics.h.
#ifndef D2TSC_ESTIMATION_INFERENCE_MH_SAMPLER_H_
#define D2TSC_ESTIMATION_INFERENCE_MH_SAMPLER_H_

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "estimation/inference/copula_proposal_options.h"

namespace d2tsc {

using Point3 = Eigen::Vector3d;

// Unnormalised log density; returns -infinity outside the support.
class LogDensity {
 public:
  virtual ~LogDensity() = default;
  virtual double operator()(const Point3& x) const = 0;
  // out[i] = log p at (x0[i], x1[i], x2[i]), i < count: many points whose
  // values do not depend on one another (a block of proposals drawn ahead).
  // A target may evaluate them in SIMD lanes; this default loops.
  virtual void EvaluateBatch(const double* x0, const double* x1,
                             const double* x2, int count, double* out) const;
};

struct Box {
  Point3 lower = Point3::Zero();
  Point3 upper = Point3::Ones();
};

struct SamplerOptions {
  // Independent chains per lane-cycle (>= 1; R-hat needs >= 2 for
  // between-chain information, split R-hat still works on one).
  int chains = 4;
  // Iterations per chain, warm-up included.
  int iterations = 1000;
  // Share of iterations used for warm-up (adaptation), discarded.
  double warmup_fraction = 0.5;
  // Reproduce the paper's sampler: uniform independent proposals, no warm-up,
  // burn-in of paper_burn_in_fraction of the accepted samples.
  bool paper = false;
  // Share of accepted samples discarded in paper mode (paper: 0.75).
  double paper_burn_in_fraction = 0.75;
  // Acceptance rate the warm-up tunes the random-walk scale towards.
  double target_acceptance = 0.3;
  // Initial random-walk step per coordinate, as a share of the box width.
  double initial_step_fraction = 0.1;
  // Share of random-walk iterations replaced by a uniform proposal over the
  // whole box (0 = pure random walk).
  double global_proposal_probability = 0.1;
  // After warm-up, share of iterations that propose from a multivariate t
  // fitted to the last warm-up window (0 = none).
  double independence_probability = 0.5;
  // Scale of that t proposal relative to the warm-up covariance.
  double independence_inflation = 1.5;
  // Keep the step fixed (no adaptation): for tests of the diagnostics.
  bool adapt = true;
  // RunLaplaceChain: share of independence proposals from the Laplace
  // Gaussian, and its scale relative to the Laplace covariance.
  double laplace_independence_probability = 0.7;
  double laplace_inflation = 1.2;
  // RunLaplaceChain: share of iterations discarded as burn-in (it needs no
  // adaptation).
  double laplace_burn_in_fraction = 0.1;
  // Chains with a learned proposal (copula_sampler.h) where a Laplace
  // approximation starts them; false keeps RunLaplaceChain alone.
  bool copula = true;
  // Warm-up rounds (the first from the Laplace proposal, each later one
  // from the copula fitted to the rounds before), and the share of the
  // iterations they take together (each round at least 20 iterations).
  int copula_rounds = 3;
  double copula_warmup_fraction = 0.3;
  // Shares of the kept iterations that propose from the copula and
  // uniformly over the box; the rest are random-walk steps. A first
  // attempt's copula fits most lane-cycles well, and its independent draws
  // pass the diagnostics sooner than walk steps (BENCHMARKS.md, "A copula
  // share per attempt").
  double copula_independence_probability = 0.97;
  // The same share in the attempts that run failed chains on: there the
  // copula fits less well, and random-walk steps are what get the hard
  // lane-cycles to pass.
  double copula_rerun_independence_probability = 0.8;
  double copula_global_probability = 0.02;
  // The copula itself: its knots, tails and widening.
  CopulaProposalOptions copula_proposal;
  // A lane-cycle whose R-hat or ESS fails its threshold runs its chains on
  // (ContinueCopulaChains) up to this many times, each time with
  // copula_retry_factor times the kept draws of the attempt before.
  int copula_retries = 2;
  double copula_retry_factor = 2.0;
  // The first attempt's diagnostics are checked first after this many kept
  // iterations per chain: where they pass, the chains stop there; where
  // not, the same chains go on to all the kept iterations, as if they had
  // not stopped (0 = no early check). Most lane-cycles pass R-hat and ESS
  // on fewer draws than the hard ones need.
  int copula_early_kept = 384;

  void Validate() const;  // throws OptionError naming the field
  // Iterations per copula warm-up round.
  int copula_round_iterations() const {
    return static_cast<int>(iterations * copula_warmup_fraction) /
           copula_rounds;
  }
  // Kept iterations per chain of the copula sampler's first attempt.
  int copula_kept_iterations() const {
    return iterations - copula_rounds * copula_round_iterations();
  }
  int warmup() const {
    return paper ? 0 : static_cast<int>(iterations * warmup_fraction);
  }
};

struct ChainOutput {
  // Kept draws, one per post-warm-up iteration (repeats on rejection).
  std::vector<Point3> draws;
  // Paper mode: the accepted states in order (the chain's distinct values).
  std::vector<Point3> accepted_states;
  int proposals = 0;         // post-warm-up proposals
  int accepted = 0;          // post-warm-up acceptances
  int nonfinite = 0;         // proposals whose log density was NaN
  bool init_failed = false;  // no finite starting point was found
  // CopulaSampler: no proposal could be fitted to the warm-up, so the kept
  // draws come from a Laplace chain.
  bool adaptation_failed = false;
};

// target(x), with a NaN counted in *nonfinite and returned as -infinity
// (a numerical failure, rejected like a point outside the support).
double CountedLogDensity(const LogDensity& target, const Point3& x,
                         int* nonfinite);
// The same rule for a log density already evaluated (a batch's).
inline double CountedValue(double log_density, int* nonfinite) {
  if (!std::isnan(log_density)) return log_density;
  ++*nonfinite;
  return -std::numeric_limits<double>::infinity();
}
// The same of target.EvaluateBatch at one point. The samplers that batch
// their proposals evaluate every other state this way too, so that a chain
// sees one arithmetic (a batch may round differently from operator()).
double CountedBatchDensity(const LogDensity& target, const Point3& x,
                           int* nonfinite);

// y folded into [lo, hi] by repeated reflection at the bounds: a random
// walk step reflected this way stays symmetric, so needs no Hastings
// correction.
double Reflect(double y, double lo, double hi);

// Runs one chain from a uniform random start inside the box (or from `init`
// when given). Every random number comes from `seed`.
ChainOutput RunChain(const LogDensity& target, const Box& box,
                     const SamplerOptions& options, std::uint64_t seed,
                     const Point3* init = nullptr);

// A Laplace approximation of the target: mode and covariance.
struct LaplaceProposal {
  Point3 mean = Point3::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

// A chain informed by a Laplace approximation, so that it needs no
// adaptation: it starts at a draw from an inflated Gaussian around the mode
// (the chain's own draw, so chains start apart), and mixes an independence
// proposal from that Gaussian, folded back at a bound the mode sits near
// (`laplace_independence_probability`, with its Hastings correction), a
// random walk shaped by the covariance (2.38^2/3 scaling, reflected at the
// box) and occasional uniform proposals over the box, which let a chain
// leave for a mode the approximation missed. The first
// laplace_burn_in_fraction of the iterations are discarded as burn-in.
ChainOutput RunLaplaceChain(const LogDensity& target, const Box& box,
                            const SamplerOptions& options,
                            const LaplaceProposal& laplace, std::uint64_t seed);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_MH_SAMPLER_H_
