// MCMC convergence diagnostics and posterior summaries, after Vehtari,
// Gelman, Simpson, Carpenter and Buerkner (2021), "Rank-normalization,
// folding, and localization: an improved R-hat": rank-normalised split R-hat
// (the larger of bulk and folded), bulk ESS, and tail ESS (the smaller of the
// ESS of the 5% and 95% quantile indicators). ESS uses Geyer's initial
// monotone sequence on the multi-chain autocorrelation.
#ifndef D2TSC_ESTIMATION_MCMC_DIAGNOSTICS_H_
#define D2TSC_ESTIMATION_MCMC_DIAGNOSTICS_H_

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
// Summary and diagnostics together from one sort of the draws: the hot path
// of the batch labeller. Same results as Summarize + Diagnose.
QuantitySummary SummarizeDraws(const ChainDraws& draws);

// Mean, sd and 5/25/50/75/95% quantiles (linear interpolation between order
// statistics) of a set of values. `values` is reordered.
PosteriorSummary Summarize(std::vector<double>& values);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_MCMC_DIAGNOSTICS_H_
