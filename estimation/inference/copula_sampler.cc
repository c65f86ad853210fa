#include "estimation/inference/copula_sampler.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <boost/random/exponential_distribution.hpp>
#include <cmath>
#include <optional>
#include <random>

#include "estimation/inference/copula_proposal.h"
#include "estimation/inference/normal_block.h"
#include "estimation/inference/sample_covariance.h"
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

// One chain's block of iterations: its random numbers, drawn ahead, and
// where it stands.
struct ChainBlock {
  enum Kind : unsigned char { kIndependent, kGlobal, kWalk };
  Kind kind[kDrawAhead];
  Point3 y[kDrawAhead];  // the proposal, or a walk's normal step
  double lq[kDrawAhead], ly[kDrawAhead], e[kDrawAhead];
  Point3 x;                 // the state
  double lp = 0.0;          // its log density
  double lq_x = 0.0;        // and the copula's
  int next = 0;             // the next iteration of the block
  int drawn = 0;            // the chain's draws before this round
  bool walk_ready = false;  // ly[next] of a walk step is evaluated
  NormalBlock normal;       // the chain's normal draws, from its stream
};

// Runs `iterations` steps of every chain c from (*x)[c], appending every
// state to (*out)[c].draws (and counting the proposals). Leaves each
// chain's state in (*x)[c]. Every proposal lies in the box by construction
// (the copula's, a reflected step, a uniform draw), so none is rejected for
// leaving it.
//
// The random numbers of kDrawAhead iterations of a chain are drawn first,
// from its own stream, in iteration order (the pick, the proposal's
// numbers, the acceptance's exponential). The copula's and the uniform
// proposals do not depend on the chain's state, so the block's of every
// chain are evaluated together (LogDensity::EvaluateBatch, in SIMD lanes).
// A random-walk step waits for the state it starts from: the chains run in
// step until each waits on one (or ends its block), and the waiting steps
// are evaluated together too. Each chain's result depends on its stream
// alone, not on the other chains.
//
// With `resume`, the chains go on from where the last RunRound on this
// thread left them, with the same kernel, engines and outputs: its blocks'
// state (the normal draws left) is kept, so that a round of n iterations
// split at a multiple of kDrawAhead gives the draws of one unsplit. Nothing
// may run a round on the thread in between.
void RunRound(const LogDensity& target, const Box& box, const Kernel& k,
              int iterations, std::vector<std::mt19937_64>* rng,
              std::vector<Point3>* x, std::vector<ChainOutput>* out,
              bool resume = false) {
  using Kind = ChainBlock::Kind;
  const int m = static_cast<int>(x->size());
  boost::random::exponential_distribution<double> exponential(1.0);
  const Point3 width = box.upper - box.lower;
  // Kept per thread: a round is a few hundred iterations.
  thread_local std::vector<ChainBlock> blocks;
  thread_local std::vector<double> b0, b1, b2, bl;
  thread_local std::vector<int> at;
  blocks.resize(m);
  const size_t batch = static_cast<size_t>(m) * kDrawAhead;
  b0.resize(batch);
  b1.resize(batch);
  b2.resize(batch);
  bl.resize(batch);
  at.resize(batch);
  double c_pick[kDrawAhead], c0[kDrawAhead], c1[kDrawAhead], c2[kDrawAhead];
  double d0[kDrawAhead], d1[kDrawAhead], d2[kDrawAhead], dl[kDrawAhead];
  int c_at[kDrawAhead];
  for (int c = 0; c < m; ++c) {
    ChainBlock& s = blocks[c];
    // Sized for the round up front (Eigen leaves the new states unset) and
    // written by index: every iteration writes its slot.
    s.drawn = static_cast<int>((*out)[c].draws.size());
    (*out)[c].draws.resize(s.drawn + iterations);
    if (resume) continue;
    s.normal = NormalBlock();  // nothing left from another round
    s.x = (*x)[c];
    s.lp = CountedBatchDensity(target, s.x, &(*out)[c].nonfinite);
    s.lq_x = k.copula->LogDensity(s.x);
  }
  for (int first = 0; first < iterations; first += kDrawAhead) {
    const int block = std::min(kDrawAhead, iterations - first);
    int batched = 0;
    for (int c = 0; c < m; ++c) {
      ChainBlock& s = blocks[c];
      std::mt19937_64& g = (*rng)[c];
      NormalBlock& normal = s.normal;
      int drawn = 0;
      for (int i = 0; i < block; ++i) {
        const double pick = UnitUniform(g);
        if (pick < k.independence) {
          // The copula's numbers, in Draw's order; mapped below, together.
          s.kind[i] = ChainBlock::kIndependent;
          c_pick[drawn] = UnitUniform(g);
          c0[drawn] = normal(g);
          c1[drawn] = normal(g);
          c2[drawn] = normal(g);
          c_at[drawn++] = i;
        } else if (pick < k.independence + k.global) {
          // Named draws: a constructor's arguments have no order.
          s.kind[i] = ChainBlock::kGlobal;
          const double a = UnitUniform(g), b = UnitUniform(g),
                       cc = UnitUniform(g);
          s.y[i] = box.lower + width.cwiseProduct(Point3(a, b, cc));
        } else {
          s.kind[i] = ChainBlock::kWalk;
          const double a = normal(g), b = normal(g), cc = normal(g);
          s.y[i] = Point3(a, b, cc);
        }
        // log U of a uniform U is minus a unit exponential: Boost's
        // ziggurat draws one without a log.
        s.e[i] = exponential(g);
      }
      k.copula->DrawBatch(c_pick, c0, c1, c2, drawn, d0, d1, d2, dl);
      for (int j = 0; j < drawn; ++j) {
        s.y[c_at[j]] = Point3(d0[j], d1[j], d2[j]);
        s.lq[c_at[j]] = dl[j];
      }
      for (int i = 0; i < block; ++i) {
        if (s.kind[i] == ChainBlock::kWalk) continue;
        b0[batched] = s.y[i][0];
        b1[batched] = s.y[i][1];
        b2[batched] = s.y[i][2];
        at[batched++] = c * kDrawAhead + i;
      }
      s.next = 0;
      s.walk_ready = false;
    }
    target.EvaluateBatch(b0.data(), b1.data(), b2.data(), batched, bl.data());
    for (int j = 0; j < batched; ++j) {
      const int c = at[j] / kDrawAhead;
      blocks[c].ly[at[j] % kDrawAhead] =
          CountedValue(bl[j], &(*out)[c].nonfinite);
    }
    for (;;) {
      // Each chain on to its next unevaluated walk step.
      int waiting = 0;
      for (int c = 0; c < m; ++c) {
        ChainBlock& s = blocks[c];
        ChainOutput& o = (*out)[c];
        // The chain's state and counts in locals: written through `s` and
        // `o` every iteration, each waited on the last one's store.
        Point3 x = s.x;
        double lp = s.lp, lq_x = s.lq_x;
        bool walk_ready = s.walk_ready;
        int accepted = 0;
        const int from = s.next;
        Point3* draw = o.draws.data() + s.drawn + first;
        int i = from;
        for (; i < block; ++i) {
          const Kind kind = s.kind[i];
          if (kind == ChainBlock::kWalk && !walk_ready) {
            Point3 step = x + k.walk * s.y[i];
            for (int d = 0; d < 3; ++d)
              step[d] = Reflect(step[d], box.lower[d], box.upper[d]);
            s.y[i] = step;
            b0[waiting] = step[0];
            b1[waiting] = step[1];
            b2[waiting] = step[2];
            at[waiting++] = c;
            break;
          }
          walk_ready = false;
          const bool independent = kind == ChainBlock::kIndependent;
          double log_alpha = s.ly[i] - lp;
          if (independent && std::isfinite(s.ly[i]))
            log_alpha += lq_x - s.lq[i];
          const bool accept = std::isfinite(s.ly[i]) && -s.e[i] < log_alpha;
          if (accept) {
            x = s.y[i];
            lp = s.ly[i];
            lq_x = independent ? s.lq[i] : k.copula->LogDensity(s.y[i]);
          }
          accepted += accept;
          draw[i] = x;
        }
        s.x = x;
        s.lp = lp;
        s.lq_x = lq_x;
        s.walk_ready = walk_ready;
        s.next = i;
        o.proposals += i - from;
        o.accepted += accepted;
      }
      if (waiting == 0) break;
      target.EvaluateBatch(b0.data(), b1.data(), b2.data(), waiting, bl.data());
      for (int j = 0; j < waiting; ++j) {
        ChainBlock& s = blocks[at[j]];
        s.ly[s.next] = CountedValue(bl[j], &(*out)[at[j]].nonfinite);
        s.walk_ready = true;
      }
    }
  }
  for (int c = 0; c < m; ++c) (*x)[c] = blocks[c].x;
}

Eigen::Matrix3d WalkFactor(const std::vector<Point3>& pool, const Box& box) {
  const Point3 width = box.upper - box.lower;
  Eigen::Vector3d mean;
  Eigen::Matrix3d cov;
  SampleCovariance(pool.data(), static_cast<int>(pool.size()), &mean, &cov);
  for (int d = 0; d < 3; ++d) cov(d, d) += 1e-8 * width[d] * width[d];
  Eigen::LLT<Eigen::Matrix3d> llt(cov);
  if (llt.info() != Eigen::Success)
    llt.compute((0.05 * width).array().square().matrix().asDiagonal());
  return (2.38 / std::sqrt(3.0)) * Eigen::Matrix3d(llt.matrixL());
}

// `warm_rounds` rounds of `per_round` iterations, each with a copula fitted
// to the pool (the first to the pool given, each later one to the copula
// rounds' draws so far), then `kept` iterations into `out` with a share
// `independence` of them proposed from the copula, checked by `early` (when
// given) after `early_kept` of them. False when no copula could be fitted.
bool RunCopulaRounds(const LogDensity& target, const Box& box,
                     const SamplerOptions& o, int warm_rounds, int per_round,
                     int kept, double independence, std::vector<Point3>* pool,
                     std::vector<Point3>* state,
                     std::vector<std::mt19937_64>* rng,
                     std::vector<ChainOutput>* out, EarlyCheck* early = nullptr,
                     int early_kept = 0) {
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
    k.independence = last ? independence : kWarmUpCopulaIndependence;
    k.global = last ? o.copula_global_probability : kWarmUpCopulaGlobal;
    // What came before the first copula round mixes more slowly: from then
    // on the pool holds the copula rounds' draws alone, all of them.
    if (round == 0) pool->clear();
    if (last) {
      if (early == nullptr || early_kept <= 0 || early_kept >= kept) {
        RunRound(target, box, k, kept, rng, state, out);
        continue;
      }
      RunRound(target, box, k, early_kept, rng, state, out);
      early->stopped = early->stop(*out);
      if (!early->stopped)
        RunRound(target, box, k, kept - early_kept, rng, state, out, true);
      continue;
    }
    std::vector<ChainOutput> warm(m);
    RunRound(target, box, k, per_round, rng, state, &warm);
    for (int c = 0; c < m; ++c) {
      (*out)[c].nonfinite += warm[c].nonfinite;
      pool->insert(pool->end(), warm[c].draws.begin(), warm[c].draws.end());
    }
  }
  return true;
}

}  // namespace

std::vector<ChainOutput> RunCopulaChains(
    const LogDensity& target, const Box& box, const SamplerOptions& o,
    const LaplaceProposal& laplace, const std::vector<std::uint64_t>& seeds,
    EarlyCheck* early) {
  const int m = static_cast<int>(seeds.size());
  const int rounds = o.copula_rounds, per_round = o.copula_round_iterations();
  const int kept = o.copula_kept_iterations();
  std::vector<ChainOutput> out(m);
  // Round 1: Laplace chains, the first fifth of each discarded.
  SamplerOptions first = o;
  first.iterations = per_round;
  first.laplace_burn_in_fraction = kLaplaceRoundBurnIn;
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
  if (RunCopulaRounds(target, box, o, rounds - 1, per_round, kept,
                      o.copula_independence_probability, &pool, &state, &rng,
                      &out, early, o.copula_early_kept))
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
    const std::vector<std::uint64_t>& seeds, int kept, EarlyCheck* early,
    int early_kept) {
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
  if (!RunCopulaRounds(target, box, o, 0, 0, kept,
                       o.copula_rerun_independence_probability, &pool, &state,
                       &rng, &out, early, early_kept))
    return previous;
  return out;
}

}  // namespace d2tsc
