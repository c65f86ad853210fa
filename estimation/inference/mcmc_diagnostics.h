// MCMC convergence diagnostics and posterior summaries, after Vehtari,
// Gelman, Simpson, Carpenter and Buerkner (2021), "Rank-normalization,
// folding, and localization: an improved R-hat": rank-normalised split R-hat
// (the larger of bulk and folded), bulk ESS, and tail ESS (the smaller of the
// ESS of the 5% and 95% quantile indicators). ESS uses Geyer's initial
// monotone sequence on the multi-chain autocorrelation.
#ifndef D2TSC_ESTIMATION_INFERENCE_MCMC_DIAGNOSTICS_H_
#define D2TSC_ESTIMATION_INFERENCE_MCMC_DIAGNOSTICS_H_

#include <cstddef>
#include <type_traits>
#include <vector>

namespace d2tsc {

// Draws of one scalar quantity from several chains of equal length, stored
// chain after chain: value(c, i) = data[c * per_chain + i].
struct ChainDraws {
  const double* data = nullptr;
  int chains = 0;
  int per_chain = 0;
  double at(int c, int i) const { return data[c * per_chain + i]; }
};

struct ConvergenceDiagnostics {
  double rhat = 0.0;      // max(bulk, folded) rank-normalised split R-hat
  double ess_bulk = 0.0;  // bulk effective sample size
  double ess_tail = 0.0;  // tail effective sample size
};

struct PosteriorSummary {
  double mean = 0.0;
  double sd = 0.0;
  double q05 = 0.0;
  double q25 = 0.0;
  double q50 = 0.0;
  double q75 = 0.0;
  double q95 = 0.0;
};

// Basic split R-hat of raw values (no rank normalisation).
double SplitRhat(const ChainDraws& draws);
// ESS of raw values over split chains.
double EffectiveSampleSize(const ChainDraws& draws);
// Full diagnostics. Needs at least 4 draws per chain. NaN where undefined
// (for instance every draw identical).
ConvergenceDiagnostics Diagnose(const ChainDraws& draws);

struct QuantitySummary {
  PosteriorSummary posterior;  // over all draws of all chains
  ConvergenceDiagnostics diagnostics;
};

// Runs of repeated draws in chains of equal length. An MH chain repeats its
// state on every rejection, so a run holds one value of every quantity
// computed from the state: the quantities of one set of chains share their
// runs, and each is summarised from one value per run. Runs end at the
// split-chain boundaries (half-way through each chain; for an odd length
// the middle draw is a run of its own, which the diagnostics leave out).
struct DrawRuns {
  int chains = 0;
  int per_chain = 0;
  std::vector<int> first;   // flat index of the run's first draw, ascending
  std::vector<int> length;  // draws in the run
  // First slot of the run in the split-chain layout (split chain 2c holds
  // the first half of chain c, 2c+1 the second), or -1 for a middle draw.
  std::vector<int> split_start;

  int runs() const { return static_cast<int>(first.size()); }
  // `repeats(k)`, or `repeats(c, i)`: whether flat draw k = c per_chain + i
  // equals draw k - 1 of the same chain. Reuses `out`'s storage.
  template <typename Repeats>
  static void Find(int chains, int per_chain, Repeats repeats, DrawRuns* out);
  template <typename Repeats>
  static DrawRuns Find(int chains, int per_chain, Repeats repeats) {
    DrawRuns r;
    Find(chains, per_chain, repeats, &r);
    return r;
  }
};

// Summary and diagnostics together from one sort of the runs: the hot path
// of the batch labeller. `run_value[r]` is the quantity's value in run r.
// Same results as Summarize + Diagnose of the expanded draws. Without
// `diagnose` only the posterior summary is computed.
QuantitySummary SummarizeRuns(const DrawRuns& runs, const double* run_value,
                              bool diagnose = true);
// The mean and sd of SummarizeRuns alone, without its sort; the quantiles
// are NaN. For a quantity only its moments are taken of.
PosteriorSummary SummarizeRunMoments(const DrawRuns& runs,
                                     const double* run_value);
// SummarizeRuns of draws whose runs are found from the values themselves.
QuantitySummary SummarizeDraws(const ChainDraws& draws);

// The p-quantile of sorted, non-empty values, by linear interpolation
// between order statistics (the rule every summary here uses).
double SortedQuantile(const std::vector<double>& sorted, double p);
// The same of sorted[0, n), n > 0.
double SortedQuantile(const double* sorted, std::size_t n, double p);

// Mean, sd and 5/25/50/75/95% quantiles (linear interpolation between order
// statistics) of a set of values. `values` is reordered.
PosteriorSummary Summarize(std::vector<double>& values);

template <typename Repeats>
void DrawRuns::Find(int chains, int per_chain, Repeats repeats, DrawRuns* out) {
  DrawRuns& r = *out;
  r.chains = chains;
  r.per_chain = per_chain;
  const int n = per_chain, half = n / 2;
  const int all = chains * n;
  // Without a branch per draw (an MH chain's repeats are coin flips): each
  // draw writes its index to the next run's slot, which only a run's first
  // draw then claims.
  r.first.resize(static_cast<std::size_t>(all) + 1);
  int* first = r.first.data();
  int runs = 0;
  for (int c = 0; c < chains; ++c) {
    first[runs++] = c * n;  // a chain's first draw starts a run
    for (int i = 1; i < n; ++i) {
      const int k = c * n + i;
      bool repeat;
      if constexpr (std::is_invocable_v<Repeats, int, int>)
        repeat = repeats(c, i);
      else
        repeat = repeats(k);
      const bool boundary = (i == half) | (i == n - half);
      first[runs] = k;
      runs += !repeat | boundary;
    }
  }
  r.first.resize(runs);
  r.length.resize(runs);
  r.split_start.resize(runs);
  for (int q = 0, c = 0; q < runs; ++q) {
    const int k = first[q];
    r.length[q] = (q + 1 < runs ? first[q + 1] : all) - k;
    while (k >= (c + 1) * n) ++c;  // runs ascend: no division per run
    const int i = k - c * n;
    r.split_start[q] = i < half        ? 2 * c * half + i
                       : i >= n - half ? (2 * c + 1) * half + i - half - (n % 2)
                                       : -1;
  }
}

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_MCMC_DIAGNOSTICS_H_
