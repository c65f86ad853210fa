// CopulaSampler: MH chains whose main proposal is learned from the target
// itself (DESIGN.md §7). Warm-up runs in rounds: the first runs every chain
// from the Laplace approximation (RunLaplaceChain); after each round the
// pooled draws of all chains fit a CopulaProposal, and the next round runs
// every chain on, from where it stopped, with that proposal. The last
// proposal is then fixed and the chains' kept draws follow, so they come
// from a valid Markov chain. Each iteration proposes from the copula
// (independence MH with its Hastings correction), or a random walk shaped
// by the pooled warm-up covariance (reflected at the box), or rarely a
// uniform draw over the box (so a mode the warm-up missed stays reachable).
//
// Pooling the chains' warm-up makes the kernel shared, so the chains are
// independent given it; R-hat still compares chains that started apart.
// Every random number comes from the chains' seeds: the result is a pure
// function of (target, options, seeds).
#ifndef D2TSC_ESTIMATION_INFERENCE_COPULA_SAMPLER_H_
#define D2TSC_ESTIMATION_INFERENCE_COPULA_SAMPLER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "estimation/inference/mh_sampler.h"

namespace d2tsc {

// Fixed parts of the warm-up, not options (experiments/peer/defaults.py
// mirrors them, and tests/peer_defaults_test.cc checks that it does). The
// warm-up rounds propose from the copula more often than the kept
// iterations, to learn it faster; the first round's Laplace chains discard
// the first fifth of their iterations.
inline constexpr double kWarmUpCopulaIndependence = 0.9;
inline constexpr double kWarmUpCopulaGlobal = 0.02;
inline constexpr double kLaplaceRoundBurnIn = 0.2;

// A look at the kept draws part-way, after options.copula_early_kept
// iterations per chain: `stop` is given every chain's draws so far (in the
// target's coordinate) and says whether they are enough. The sampler keeps
// no summary: the caller's `stop` does the diagnosing.
struct EarlyCheck {
  std::function<bool(const std::vector<ChainOutput>&)> stop;
  bool stopped = false;  // set: stop returned true, the draws end there
};

// Runs one chain per seed; `options.iterations` per chain, of which
// options.copula_rounds x options.copula_round_iterations() are warm-up.
// Where no copula can be fitted (a stuck warm-up), the chains fall back to
// Laplace chains for the kept draws, and ChainOutput::adaptation_failed is
// set. With `early`, the kept draws are checked part-way (EarlyCheck); a
// check that says go on leaves the draws those of a run without it when
// copula_early_kept is a multiple of 128 (the iterations whose random
// numbers are drawn together).
std::vector<ChainOutput> RunCopulaChains(
    const LogDensity& target, const Box& box, const SamplerOptions& options,
    const LaplaceProposal& laplace, const std::vector<std::uint64_t>& seeds,
    EarlyCheck* early = nullptr);

// Runs the chains of `previous` on from where they stopped, every draw of
// `previous` now warm-up: a copula fitted to all of them proposes `kept`
// further iterations per chain, the only draws returned. For a lane-cycle
// whose diagnostics failed: the larger pool gives a better proposal (and
// sees the modes every chain found). Returns `previous` when no copula can
// be fitted. With `early`, the kept draws are checked after `early_kept`
// of them (0 < early_kept < kept), as RunCopulaChains' are.
std::vector<ChainOutput> ContinueCopulaChains(
    const LogDensity& target, const Box& box, const SamplerOptions& options,
    const std::vector<ChainOutput>& previous,
    const std::vector<std::uint64_t>& seeds, int kept,
    EarlyCheck* early = nullptr, int early_kept = 0);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_COPULA_SAMPLER_H_
