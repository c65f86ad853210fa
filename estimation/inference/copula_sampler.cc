#include "estimation/inference/copula_sampler.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/random/exponential_distribution.hpp>
#include <boost/random/normal_distribution.hpp>
#include <cmath>
#include <optional>
#include <random>

#include "estimation/inference/copula_proposal.h"
#include "estimation/inference/seed_sequence.h"
#include "estimation/inference/unit_uniform.h"

namespace d2tsc {
namespace {

// The kernel of one round: fixed for the round.
struct Kernel {
  const CopulaProposal* copula = nullptr;
  Eigen::Matrix3d walk = Eigen::Matrix3d::Identity();  // Cholesky factor
  double independence = 0.0, global = 0.0;
};

// Iterations whose random numbers are drawn ahead together.
constexpr int kDrawAhead = 128;

// Runs `iterations` steps from `x`, appending every state to out->draws
// (and counting the proposals). Leaves the chain's state in x. Every
// proposal lies in the box by construction (the copula's, a reflected step,
// a uniform draw), so none is rejected for leaving it.
//
// The random numbers of kDrawAhead iterations are drawn first, in
// iteration order (the pick, the proposal's numbers, the acceptance's
// exponential). The copula's and the uniform proposals do not depend on the
// chain's state, so their densities are then evaluated together
// (LogDensity::EvaluateBatch, in SIMD lanes); only the random-walk steps
// wait for the state they start from.
void RunRound(const LogDensity& target, const Box& box, const Kernel& k,
              int iterations, std::mt19937_64& rng, Point3* x,
              ChainOutput* out) {
  boost::random::normal_distribution<double> normal(0.0, 1.0);
  boost::random::exponential_distribution<double> exponential(1.0);
  const Point3 width = box.upper - box.lower;
  enum Kind : unsigned char { kIndependent, kGlobal, kWalk };
  Kind kind[kDrawAhead];
  Point3 y[kDrawAhead];  // the proposal, or a walk's normal step
  double lq[kDrawAhead], ly[kDrawAhead], e[kDrawAhead];
  double b0[kDrawAhead], b1[kDrawAhead], b2[kDrawAhead], bl[kDrawAhead];
  int at[kDrawAhead], c_at[kDrawAhead];
  double c_pick[kDrawAhead], c0[kDrawAhead], c1[kDrawAhead], c2[kDrawAhead];
  double lp = CountedLogDensity(target, *x, &out->nonfinite);
  double lq_x = k.copula->LogDensity(*x);
  out->draws.reserve(out->draws.size() + iterations);  // no growth in the loop
  for (int first = 0; first < iterations; first += kDrawAhead) {
    const int block = std::min(kDrawAhead, iterations - first);
    int drawn = 0;
    for (int i = 0; i < block; ++i) {
      const double pick = UnitUniform(rng);
      if (pick < k.independence) {
        // The copula's numbers, in Draw's order; mapped below, together.
        kind[i] = kIndependent;
        c_pick[drawn] = UnitUniform(rng);
        c0[drawn] = normal(rng);
        c1[drawn] = normal(rng);
        c2[drawn] = normal(rng);
        c_at[drawn++] = i;
      } else if (pick < k.independence + k.global) {
        // Named draws: a constructor's arguments have no order.
        kind[i] = kGlobal;
        const double a = UnitUniform(rng), b = UnitUniform(rng),
                     c = UnitUniform(rng);
        y[i] = box.lower + width.cwiseProduct(Point3(a, b, c));
      } else {
        kind[i] = kWalk;
        const double a = normal(rng), b = normal(rng), c = normal(rng);
        y[i] = Point3(a, b, c);
      }
      // log U of a uniform U is minus a unit exponential: Boost's ziggurat
      // draws one without a log.
      e[i] = exponential(rng);
    }
    k.copula->DrawBatch(c_pick, c0, c1, c2, drawn, b0, b1, b2, bl);
    for (int j = 0; j < drawn; ++j) {
      y[c_at[j]] = Point3(b0[j], b1[j], b2[j]);
      lq[c_at[j]] = bl[j];
    }
    int batched = 0;
    for (int i = 0; i < block; ++i) {
      if (kind[i] == kWalk) continue;
      b0[batched] = y[i][0];
      b1[batched] = y[i][1];
      b2[batched] = y[i][2];
      at[batched++] = i;
    }
    target.EvaluateBatch(b0, b1, b2, batched, bl);
    for (int j = 0; j < batched; ++j) {
      double v = bl[j];
      if (std::isnan(v)) {
        ++out->nonfinite;
        v = -INFINITY;
      }
      ly[at[j]] = v;
    }
    for (int i = 0; i < block; ++i) {
      const bool independent = kind[i] == kIndependent;
      if (kind[i] == kWalk) {
        Point3 step = *x + k.walk * y[i];
        for (int d = 0; d < 3; ++d)
          step[d] = Reflect(step[d], box.lower[d], box.upper[d]);
        y[i] = step;
        ly[i] = CountedLogDensity(target, step, &out->nonfinite);
      }
      double log_alpha = ly[i] - lp;
      if (independent && std::isfinite(ly[i])) log_alpha += lq_x - lq[i];
      const bool accept = std::isfinite(ly[i]) && -e[i] < log_alpha;
      if (accept) {
        *x = y[i];
        lp = ly[i];
        lq_x = independent ? lq[i] : k.copula->LogDensity(y[i]);
      }
      ++out->proposals;
      out->accepted += accept;
      out->draws.push_back(*x);
    }
  }
}

Eigen::Matrix3d WalkFactor(const std::vector<Point3>& pool, const Box& box) {
  const Point3 width = box.upper - box.lower;
  Point3 mean = Point3::Zero();
  for (const Point3& p : pool) mean += p;
  mean /= static_cast<double>(pool.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Point3& p : pool) cov += (p - mean) * (p - mean).transpose();
  cov /= static_cast<double>(pool.size() - 1);
  for (int d = 0; d < 3; ++d) cov(d, d) += 1e-8 * width[d] * width[d];
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success)
    llt.compute((0.05 * width).array().square().matrix().asDiagonal());
  return (2.38 / std::sqrt(3.0)) * Eigen::Matrix3d(llt.matrixL());
}

// `warm_rounds` rounds of `per_round` iterations, each with a copula fitted
// to the pool (the first to the pool given, each later one to the copula
// rounds' draws so far), then `kept` iterations into `out`. False when no
// copula could be fitted.
bool RunCopulaRounds(const LogDensity& target, const Box& box,
                     const SamplerOptions& o, int warm_rounds, int per_round,
                     int kept, std::vector<Point3>* pool,
                     std::vector<Point3>* state,
                     std::vector<std::mt19937_64>* rng,
                     std::vector<ChainOutput>* out) {
  const int m = static_cast<int>(state->size());
  const CopulaProposalOptions& po = o.copula_proposal;
  for (int round = 0; round <= warm_rounds; ++round) {
    const std::optional<CopulaProposal> copula =
        CopulaProposal::Fit(*pool, box, po);
    if (!copula) return false;
    Kernel k;
    k.copula = &*copula;
    k.walk = WalkFactor(*pool, box);
    const bool last = round == warm_rounds;
    // The kept iterations use the configured mixture; warm-up rounds
    // propose from the copula more often, to learn it faster.
    k.independence = last ? o.copula_independence_probability : 0.9;
    k.global = last ? o.copula_global_probability : 0.02;
    // What came before the first copula round mixes more slowly: from then
    // on the pool holds the copula rounds' draws alone, all of them.
    if (round == 0) pool->clear();
    for (int c = 0; c < m; ++c) {
      if (last) {
        (*out)[c].draws.reserve(kept);
        RunRound(target, box, k, kept, (*rng)[c], &(*state)[c], &(*out)[c]);
        continue;
      }
      ChainOutput warm;
      RunRound(target, box, k, per_round, (*rng)[c], &(*state)[c], &warm);
      (*out)[c].nonfinite += warm.nonfinite;
      pool->insert(pool->end(), warm.draws.begin(), warm.draws.end());
    }
  }
  return true;
}

}  // namespace

std::vector<ChainOutput> RunCopulaChains(
    const LogDensity& target, const Box& box, const SamplerOptions& o,
    const LaplaceProposal& laplace, const std::vector<std::uint64_t>& seeds) {
  const int m = static_cast<int>(seeds.size());
  const int rounds = o.copula_rounds, per_round = o.copula_round_iterations();
  const int kept = o.iterations - rounds * per_round;
  std::vector<ChainOutput> out(m);
  // Round 1: Laplace chains, the first fifth of each discarded.
  SamplerOptions first = o;
  first.iterations = per_round;
  first.laplace_burn_in_fraction = 0.2;
  std::vector<Point3> state(m), pool;
  for (int c = 0; c < m; ++c) {
    ChainOutput r = RunLaplaceChain(target, box, first, laplace, seeds[c]);
    out[c].nonfinite += r.nonfinite;
    if (r.init_failed || r.draws.empty()) {
      out[c].init_failed = true;
      return out;
    }
    state[c] = r.draws.back();
    pool.insert(pool.end(), r.draws.begin(), r.draws.end());
  }
  std::vector<std::mt19937_64> rng;
  for (int c = 0; c < m; ++c)
    rng.emplace_back(StreamSeed({seeds[c], 0xc0b1a5ULL}));
  if (RunCopulaRounds(target, box, o, rounds - 1, per_round, kept, &pool,
                      &state, &rng, &out))
    return out;
  // A stuck warm-up: the kept draws come from Laplace chains, which the
  // diagnostics will judge.
  SamplerOptions rest = o;
  rest.iterations = kept;
  rest.laplace_burn_in_fraction = 0.0;
  for (int c = 0; c < m; ++c) {
    ChainOutput r = RunLaplaceChain(target, box, rest, laplace,
                                    StreamSeed({seeds[c], 0xfa11ULL}));
    r.nonfinite += out[c].nonfinite;
    r.adaptation_failed = true;
    out[c] = std::move(r);
  }
  return out;
}

std::vector<ChainOutput> ContinueCopulaChains(
    const LogDensity& target, const Box& box, const SamplerOptions& o,
    const std::vector<ChainOutput>& previous,
    const std::vector<std::uint64_t>& seeds, int kept) {
  const int m = static_cast<int>(previous.size());
  std::vector<Point3> state(m), pool;
  for (int c = 0; c < m; ++c) {
    if (previous[c].draws.empty()) return previous;
    state[c] = previous[c].draws.back();
    pool.insert(pool.end(), previous[c].draws.begin(), previous[c].draws.end());
  }
  std::vector<std::mt19937_64> rng;
  for (int c = 0; c < m; ++c)
    rng.emplace_back(StreamSeed({seeds[c], 0xc0b1a5ULL}));
  std::vector<ChainOutput> out(m);
  for (int c = 0; c < m; ++c) out[c].nonfinite = previous[c].nonfinite;
  if (!RunCopulaRounds(target, box, o, 0, 0, kept, &pool, &state, &rng, &out))
    return previous;
  return out;
}

}  // namespace d2tsc
