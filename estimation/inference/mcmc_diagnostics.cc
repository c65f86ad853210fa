#include "estimation/inference/mcmc_diagnostics.h"

#include <algorithm>
#include <bit>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <unordered_map>

#include "estimation/inference/radix_order.h"

namespace d2tsc {
namespace {

// Split chains: each chain's first and second halves become two chains (the
// middle draw is dropped for odd lengths).
std::vector<double> Split(const ChainDraws& d, int* chains, int* n) {
  const int half = d.per_chain / 2;
  std::vector<double> out;
  out.reserve(2 * d.chains * half);
  for (int c = 0; c < d.chains; ++c) {
    for (int i = 0; i < half; ++i) out.push_back(d.at(c, i));
    for (int i = d.per_chain - half; i < d.per_chain; ++i)
      out.push_back(d.at(c, i));
  }
  *chains = 2 * d.chains;
  *n = half;
  return out;
}

// Buffers of the summaries, kept per thread and reused: the batch labeller
// summarises every lane-cycle, and fresh buffers each time made glibc return
// and page-fault the memory back (measured up to 5x slower summaries).
struct Workspace {
  RadixWorkspace radix;
  std::vector<int> order, split_order, folded, chain_begin, chain_end;
  std::vector<size_t> all_cum, split_cum;
  std::vector<double> per_run, centred, means, vars, gap;
  std::vector<std::uint64_t> bits;
};
Workspace& ThreadWorkspace() {
  thread_local Workspace w;
  return w;
}

// Sum of f(v[i]) in a fixed order: eight interleaved partial sums, which the
// compiler turns into one vector register without reassociating anything.
// (An Eigen reduction over a Map peels to the first aligned element, so its
// rounding would depend on where the allocator put the draws.)
template <typename F>
double LaneSum(const double* v, int n, F f) {
  double acc[8] = {};
  int i = 0;
  for (; i + 8 <= n; i += 8)
    for (int k = 0; k < 8; ++k) acc[k] += f(v[i + k]);
  for (int k = 0; i < n; ++i, ++k) acc[k] += f(v[i]);
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) +
         ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// Per-chain means and (n - 1)-denominator variances of m chains of n values.
void ChainMoments(const std::vector<double>& x, int m, int n, double* means,
                  double* vars) {
  for (int c = 0; c < m; ++c) {
    const double* v = x.data() + static_cast<size_t>(c) * n;
    const double mu = LaneSum(v, n, [](double a) { return a; }) / n;
    means[c] = mu;
    vars[c] =
        LaneSum(v, n, [mu](double a) { return (a - mu) * (a - mu); }) / (n - 1);
  }
}

// Within-chain variance W, between-chain variance B and the pooled
// estimate var+ = (n - 1)/n W + B/n of m chains of n values, from the
// chains' moments in the thread's workspace (`means` and `vars`).
struct ChainVariances {
  double W, B, var_plus;
};
ChainVariances Pool(int m, int n) {
  const std::vector<double>& means = ThreadWorkspace().means;
  const std::vector<double>& vars = ThreadWorkspace().vars;
  const double W = std::accumulate(vars.begin(), vars.end(), 0.0) / m;
  const double mean_all = std::accumulate(means.begin(), means.end(), 0.0) / m;
  double B = 0.0;
  for (double mu : means) B += (mu - mean_all) * (mu - mean_all);
  B = m > 1 ? B * n / (m - 1) : 0.0;
  return {W, B, (n - 1.0) / n * W + B / n};
}
ChainVariances Variances(const std::vector<double>& x, int m, int n) {
  std::vector<double>& means = ThreadWorkspace().means;
  std::vector<double>& vars = ThreadWorkspace().vars;
  means.resize(m);
  vars.resize(m);
  ChainMoments(x, m, n, means.data(), vars.data());
  return Pool(m, n);
}

// Split chains held as runs (DrawRuns) with one value per run: m chains of
// n draws, run k filling draws split_start[k] ... + length[k] - 1. The runs
// come in flat order, so split chain c holds runs begin[c] .. end[c] - 1
// (a middle draw, in no split chain, lies between two chains' ranges).
struct RunChains {
  const DrawRuns* runs;
  int m, n;
  const int* begin;  // first run of each chain
  const int* end;    // one past each chain's last run
};
// The same moments from the runs instead of the draws.
ChainVariances Variances(const RunChains& x, const double* v) {
  std::vector<double>& means = ThreadWorkspace().means;
  std::vector<double>& vars = ThreadWorkspace().vars;
  means.resize(x.m);
  vars.resize(x.m);
  const int* length = x.runs->length.data();
  // Four partial sums each: one running sum waits on its adds' latency.
  for (int c = 0; c < x.m; ++c) {
    const int b = x.begin[c], e = x.end[c];
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    int k = b;
    for (; k + 4 <= e; k += 4)
      for (int p = 0; p < 4; ++p) s[p] += length[k + p] * v[k + p];
    for (; k < e; ++k) s[0] += length[k] * v[k];
    const double mu = ((s[0] + s[1]) + (s[2] + s[3])) / x.n;
    double q[4] = {0.0, 0.0, 0.0, 0.0};
    for (k = b; k + 4 <= e; k += 4)
      for (int p = 0; p < 4; ++p) {
        const double d = v[k + p] - mu;
        q[p] += length[k + p] * d * d;
      }
    for (; k < e; ++k) q[0] += length[k] * (v[k] - mu) * (v[k] - mu);
    means[c] = mu;
    vars[c] = ((q[0] + q[1]) + (q[2] + q[3])) / (x.n - 1);
  }
  return Pool(x.m, x.n);
}

double RhatOf(const ChainVariances& v) {
  if (!(v.W > 0.0)) return v.B > 0.0 ? INFINITY : NAN;
  return std::sqrt(v.var_plus / v.W);
}
double Rhat(const std::vector<double>& x, int m, int n) {
  return RhatOf(Variances(x, m, n));
}

// Dot product of x[0, len) with x[t, t + len): eight interleaved partial
// sums in a fixed order (like LaneSum), so the result does not depend on
// where the buffer lies in memory. (Eigen's dot peels to the first aligned
// element: its rounding moved with the workspace's address.)
inline double LagDot(const double* x, int len, int t) {
  double acc[8] = {};
  int i = 0;
  for (; i + 8 <= len; i += 8)
    for (int k = 0; k < 8; ++k) acc[k] += x[i + k] * x[i + k + t];
  for (int k = 0; i < len; ++i, ++k) acc[k] += x[i] * x[i + t];
  return ((acc[0] + acc[1]) + (acc[2] + acc[3])) +
         ((acc[4] + acc[5]) + (acc[6] + acc[7]));
}

// ESS of m chains of n values by Geyer's initial monotone sequence over
// pairs (rho_2k + rho_2k+1) of the multi-chain autocorrelation.
// `lag_sum(t)` is the sum over chains of the lag-t products of the values
// centred by their chain means, sum_c sum_{i < n - t} x_ci x_c,i+t.
template <typename LagSum>
double GeyerEss(LagSum lag_sum, int m, int n, const ChainVariances& v) {
  // Mean over chains of the biased autocovariance at lag t.
  auto rho = [&](int t) {
    const double acov = lag_sum(t) / (static_cast<double>(m) * n);
    return 1.0 - (v.W - acov) / v.var_plus;
  };
  double tau = 0.0;
  double prev_pair = INFINITY;
  int t = 0;
  for (; t + 1 < n; t += 2) {
    double pair = (t == 0 ? 1.0 : rho(t)) + rho(t + 1);
    if (!(pair > 0.0)) break;
    pair = std::min(pair, prev_pair);  // monotone
    tau += pair;
    prev_pair = pair;
  }
  tau = -1.0 + 2.0 * tau;
  const double S = static_cast<double>(m) * n;
  tau = std::max(tau, 1.0 / std::log10(S));
  return S / tau;
}
double GeyerEss(const std::vector<double>& centred, int m, int n,
                const ChainVariances& v) {
  return GeyerEss(
      [&](int t) {
        double sum = 0.0;
        for (int c = 0; c < m; ++c)
          sum += LagDot(centred.data() + static_cast<size_t>(c) * n, n - t, t);
        return sum;
      },
      m, n, v);
}

double Ess(const std::vector<double>& x, int m, int n) {
  const ChainVariances v = Variances(x, m, n);
  if (!(v.W > 0.0) || !(v.var_plus > 0.0)) return NAN;
  const std::vector<double>& means = ThreadWorkspace().means;
  std::vector<double>& centred = ThreadWorkspace().centred;
  centred.resize(x.size());
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) centred[c * n + i] = x[c * n + i] - means[c];
  return GeyerEss(centred, m, n, v);
}

// The same of runs: the centred draws are filled run by run. `v` is
// Variances(x, value), the last computed (its chain means are the
// workspace's).
double Ess(const RunChains& x, const double* value, const ChainVariances& v) {
  if (!(v.W > 0.0) || !(v.var_plus > 0.0)) return NAN;
  const std::vector<double>& means = ThreadWorkspace().means;
  std::vector<double>& centred = ThreadWorkspace().centred;
  centred.resize(static_cast<size_t>(x.m) * x.n);
  const DrawRuns& r = *x.runs;
  for (int c = 0; c < x.m; ++c)
    for (int k = x.begin[c]; k < x.end[c]; ++k)
      std::fill_n(centred.data() + r.split_start[k], r.length[k],
                  value[k] - means[c]);
  return GeyerEss(centred, x.m, x.n, v);
}

// ESS of the 0/1 indicator value[r] <= upto of split-chain runs, exactly
// as Ess of the expanded draws (to rounding), from bit sets: the lag-t
// products of a chain's centred indicator sum to P(t) - mu (A(t) + B(t)) +
// (n - t) mu^2, where P(t) counts the pairs of ones t apart (a popcount of
// the chain's bits and-ed with themselves shifted by t), A(t) the ones
// before n - t and B(t) those from t on. A lag costs n / 64 words instead
// of n products: the tail ESS's two indicators were two thirds of the ESS
// work. The indicator is tested as each chain's runs are read, in order: a
// per-run array of it, filled in sorted order, cost a scattered write per
// run.
double IndicatorEss(const RunChains& x, const double* value, double upto) {
  const int m = x.m, n = x.n;
  const int words = (n + 63) / 64;
  const size_t stride = words + 1;  // a zero word after each chain's bits
  Workspace& w = ThreadWorkspace();
  std::vector<std::uint64_t>& bits = w.bits;
  bits.assign(static_cast<size_t>(m) * stride, 0);
  std::vector<double>& means = w.means;
  std::vector<double>& vars = w.vars;
  means.resize(m);
  vars.resize(m);
  const DrawRuns& r = *x.runs;
  // Ones in [0, to) of a chain's bits.
  auto ones_before = [](const std::uint64_t* b, int to) {
    int count = 0, i = 0;
    for (; (i + 1) * 64 <= to; ++i) count += std::popcount(b[i]);
    if (to & 63)
      count += std::popcount(b[i] & ((std::uint64_t{1} << (to & 63)) - 1));
    return count;
  };
  for (int c = 0; c < m; ++c) {
    std::uint64_t* b = bits.data() + c * stride;
    int ones = 0;
    for (int k = x.begin[c]; k < x.end[c]; ++k) {
      if (!(value[k] <= upto)) continue;
      ones += r.length[k];
      // The run's bits [i, e), a word at a time.
      for (int i = r.split_start[k] - c * n, e = i + r.length[k]; i < e;) {
        const int lo = i & 63, hi = std::min(64, lo + (e - i));
        const std::uint64_t upto =
            hi == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << hi) - 1;
        b[i >> 6] |= upto & (~std::uint64_t{0} << lo);
        i += hi - lo;
      }
    }
    means[c] = static_cast<double>(ones) / n;
    vars[c] = static_cast<double>(ones) * (n - ones) /
              (static_cast<double>(n) * (n - 1));
  }
  const ChainVariances v = Pool(m, n);
  if (!(v.W > 0.0) || !(v.var_plus > 0.0)) return NAN;
  auto lag_sum = [&](int t) {
    const int q = t >> 6, s = t & 63;
    double sum = 0.0;
    for (int c = 0; c < m; ++c) {
      const std::uint64_t* b = bits.data() + c * stride;
      int pairs = 0;
      for (int i = 0; i + q < words; ++i) {
        // Bits 64 i ... 64 i + 63 of the chain shifted down by t; the zero
        // word after the chain's last supplies the high part at its end.
        const std::uint64_t shifted =
            s == 0 ? b[i + q] : (b[i + q] >> s) | (b[i + q + 1] << (64 - s));
        pairs += std::popcount(b[i] & shifted);
      }
      const double mu = means[c], ones = mu * n;
      const double a = ones_before(b, n - t), from_t = ones - ones_before(b, t);
      sum += pairs - mu * (a + from_t) + (n - t) * mu * mu;
    }
    return sum;
  };
  return GeyerEss(lag_sum, m, n, v);
}

// Normal scores Phi^{-1}((r - 3/8) / (S + 1/4)) of every average rank r of
// S values; ranks of ties are half-integers, so the table is indexed by 2r.
// Cached per thread and per S: quantiles are the expensive part otherwise.
const std::vector<double>& NormalScores(size_t S) {
  thread_local std::unordered_map<size_t, std::vector<double>> cache;
  auto it = cache.find(S);
  if (it != cache.end()) return it->second;
  std::vector<double> table(2 * S + 1, NAN);
  const boost::math::normal normal;
  for (size_t h = 2; h <= 2 * S; ++h)
    table[h] = boost::math::quantile(normal, (0.5 * h - 0.375) / (S + 0.25));
  return cache.emplace(S, std::move(table)).first->second;
}

// Assigns normal scores to values visited in increasing order. `key(k)` is
// the k-th smallest value, `slot(k)` where its score goes.
template <typename Key, typename Slot>
void ScoreSorted(size_t S, Key key, Slot slot, std::vector<double>* z) {
  const std::vector<double>& table = NormalScores(S);
  for (size_t i = 0; i < S;) {
    size_t j = i;
    while (j + 1 < S && key(j + 1) == key(i)) ++j;
    const double score = table[i + j + 2];  // 2 x (1-based average rank)
    for (size_t k = i; k <= j; ++k) (*z)[slot(k)] = score;
    i = j + 1;
  }
}

// Pooled ranks (average for ties) mapped to normal scores.
std::vector<double> RankNormalise(const std::vector<double>& x) {
  const size_t S = x.size();
  std::vector<size_t> order(S);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return x[a] < x[b]; });
  std::vector<double> z(S);
  ScoreSorted(
      S, [&](size_t k) { return x[order[k]]; },
      [&](size_t k) { return order[k]; }, &z);
  return z;
}

// The 5/25/50/75/95% quantiles of non-empty values by selection instead
// of a full sort: each needs two order statistics, found in increasing
// order so each search narrows the next. `v` is reordered.
void SelectQuantiles(std::vector<double>& v, PosteriorSummary* s) {
  size_t from = 0;
  auto quantile = [&](double p) {
    const double h = (v.size() - 1) * p;
    const size_t lo = static_cast<size_t>(std::floor(h));
    std::nth_element(v.begin() + from, v.begin() + lo, v.end());
    from = lo;
    const double a = v[lo];
    if (lo + 1 >= v.size()) return a;
    const double b = *std::min_element(v.begin() + lo + 1, v.end());
    return a + (h - lo) * (b - a);
  };
  s->q05 = quantile(0.05);
  s->q25 = quantile(0.25);
  s->q50 = quantile(0.5);
  s->q75 = quantile(0.75);
  s->q95 = quantile(0.95);
}

}  // namespace

double SplitRhat(const ChainDraws& d) {
  int m, n;
  const std::vector<double> s = Split(d, &m, &n);
  return Rhat(s, m, n);
}

double EffectiveSampleSize(const ChainDraws& d) {
  int m, n;
  const std::vector<double> s = Split(d, &m, &n);
  return Ess(s, m, n);
}

ConvergenceDiagnostics Diagnose(const ChainDraws& d) {
  ConvergenceDiagnostics out;
  int m, n;
  const std::vector<double> s = Split(d, &m, &n);
  const std::vector<double> z = RankNormalise(s);
  std::vector<double> sorted = s;
  std::sort(sorted.begin(), sorted.end());
  const double median = SortedQuantile(sorted, 0.5);
  std::vector<double> folded(s.size());
  for (size_t i = 0; i < s.size(); ++i) folded[i] = std::abs(s[i] - median);
  const std::vector<double> zf = RankNormalise(folded);
  out.rhat = std::max(Rhat(z, m, n), Rhat(zf, m, n));
  if (sorted.front() == sorted.back()) out.rhat = NAN;
  out.ess_bulk = Ess(z, m, n);
  const double q05 = SortedQuantile(sorted, 0.05),
               q95 = SortedQuantile(sorted, 0.95);
  std::vector<double> lo(s.size()), hi(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    lo[i] = s[i] <= q05 ? 1.0 : 0.0;
    hi[i] = s[i] <= q95 ? 1.0 : 0.0;
  }
  out.ess_tail = std::min(Ess(lo, m, n), Ess(hi, m, n));
  return out;
}

QuantitySummary SummarizeDraws(const ChainDraws& d) {
  const DrawRuns runs = DrawRuns::Find(
      d.chains, d.per_chain, [&](int k) { return d.data[k] == d.data[k - 1]; });
  std::vector<double> value(runs.runs());
  for (int r = 0; r < runs.runs(); ++r) value[r] = d.data[runs.first[r]];
  return SummarizeRuns(runs, value.data());
}

PosteriorSummary SummarizeRunMoments(const DrawRuns& runs,
                                     const double* run_value) {
  PosteriorSummary p;
  p.q05 = p.q25 = p.q50 = p.q75 = p.q95 = NAN;
  const size_t all = static_cast<size_t>(runs.per_chain) * runs.chains;
  // Over the runs in run order, four partial sums each (one running sum
  // waits on its adds' latency).
  const int* length = runs.length.data();
  const int n_runs = runs.runs();
  auto weighted_sum = [&](auto term) {
    double s[4] = {0.0, 0.0, 0.0, 0.0};
    int r = 0;
    for (; r + 4 <= n_runs; r += 4)
      for (int q = 0; q < 4; ++q) s[q] += length[r + q] * term(r + q);
    for (; r < n_runs; ++r) s[0] += length[r] * term(r);
    return (s[0] + s[1]) + (s[2] + s[3]);
  };
  p.mean = weighted_sum([&](int r) { return run_value[r]; }) / all;
  const double ss = weighted_sum([&](int r) {
    const double d = run_value[r] - p.mean;
    return d * d;
  });
  p.sd = all > 1 ? std::sqrt(ss / (all - 1)) : 0.0;
  return p;
}

QuantitySummary SummarizeRuns(const DrawRuns& runs, const double* run_value,
                              bool diagnose) {
  QuantitySummary out;
  const int n = runs.per_chain, m = runs.chains;
  const size_t all = static_cast<size_t>(n) * m;
  const int half = n / 2, sm = 2 * m;
  const size_t S = static_cast<size_t>(sm) * half;
  Workspace& w = ThreadWorkspace();
  // Runs in increasing value, all of them and only those in split chains,
  // with the number of draws before each. Equal values come in run order;
  // ties are scored as groups, so their order does not matter.
  std::vector<int>& order = w.order;
  RadixOrder(run_value, runs.runs(), &order, &w.radix);
  std::vector<int>& split_order = w.split_order;
  std::vector<size_t>&all_cum = w.all_cum, &split_cum = w.split_cum;
  {
    // Sized once and written through pointers: push_back on the thread's
    // vectors re-reads their ends every step.
    const size_t n_runs = order.size();
    split_order.resize(n_runs);
    all_cum.resize(n_runs);
    split_cum.resize(n_runs);
    const int *length = runs.length.data(), *start = runs.split_start.data();
    int* so = split_order.data();
    size_t *ac = all_cum.data(), *sc = split_cum.data();
    size_t k_all = 0, k_split = 0, kept = 0;
    for (size_t i = 0; i < n_runs; ++i) {
      const int r = order[i], len = length[r];
      ac[i] = k_all;
      k_all += len;
      // Written always, kept only for split runs: no branch to mispredict.
      const bool in_split = start[r] >= 0;
      so[kept] = r;
      sc[kept] = k_split;
      kept += in_split;
      k_split += in_split ? len : 0;
    }
    split_order.resize(kept);
    split_cum.resize(kept);
  }
  // Interpolated quantile of the sorted draws, from the cumulative counts.
  auto quantile = [&](const std::vector<int>& sorted,
                      const std::vector<size_t>& cum, size_t count, double p) {
    const double h = (count - 1) * p;
    const size_t lo = static_cast<size_t>(std::floor(h));
    const size_t hi = std::min(lo + 1, count - 1);
    auto at = [&](size_t k) {  // k-th smallest draw, 0-based
      const size_t i =
          std::upper_bound(cum.begin(), cum.end(), k) - cum.begin() - 1;
      return run_value[sorted[i]];
    };
    const double a = at(lo);
    return a + (h - lo) * (at(hi) - a);
  };
  PosteriorSummary& p = out.posterior;
  const PosteriorSummary moments = SummarizeRunMoments(runs, run_value);
  p.mean = moments.mean;
  p.sd = moments.sd;
  p.q05 = quantile(order, all_cum, all, 0.05);
  p.q25 = quantile(order, all_cum, all, 0.25);
  p.q50 = quantile(order, all_cum, all, 0.5);
  p.q75 = quantile(order, all_cum, all, 0.75);
  p.q95 = quantile(order, all_cum, all, 0.95);
  if (!diagnose) return out;
  ConvergenceDiagnostics& g = out.diagnostics;
  if (n < 4 ||
      run_value[split_order.front()] == run_value[split_order.back()]) {
    g = {NAN, NAN, NAN};
    return out;
  }

  // Normal scores of the average ranks of the split draws, visited in
  // increasing order of `key`; ties get the score of their average rank.
  // A run's draws share their value, so every per-draw sequence below is
  // held as one value per run, and the chains' moments come from the runs.
  const std::vector<double>& table = NormalScores(S);
  auto score = [&](const std::vector<int>& sorted, auto key, double* z) {
    size_t rank0 = 0;  // draws before the current tie group
    for (size_t i = 0; i < sorted.size();) {
      size_t j = i, count = runs.length[sorted[i]];
      const double k0 = key(sorted[i]);
      while (j + 1 < sorted.size() && key(sorted[j + 1]) == k0)
        count += runs.length[sorted[++j]];
      const double value = table[2 * rank0 + count + 1];  // 2 x average rank
      for (size_t k = i; k <= j; ++k) z[sorted[k]] = value;
      rank0 += count;
      i = j + 1;
    }
  };
  const int R = runs.runs();
  std::vector<double>& per_run = w.per_run;
  per_run.resize(2 * static_cast<size_t>(R));
  double *z = per_run.data(), *zf = z + R;
  score(
      split_order, [&](int r) { return run_value[r]; }, z);
  // Folded values |x - median| in increasing order: merge the runs below the
  // median (walking down) with those above it (walking up).
  const double med = quantile(split_order, split_cum, S, 0.5);
  const size_t mid =
      std::lower_bound(split_order.begin(), split_order.end(), med,
                       [&](int r, double v) { return run_value[r] < v; }) -
      split_order.begin();
  // The merge is branch-free (a select and two increments per step): which
  // side comes next is a coin flip the branch predictor kept missing. Each
  // step waits on the last, so two merges run at once, one up from the
  // smallest gaps and one down from the largest, each filling its half.
  // Ties go below-first up and above-first down: one total order, so the
  // halves meet exactly.
  const size_t n_split = split_order.size(), n_above = n_split - mid;
  std::vector<int>& folded = w.folded;
  folded.resize(n_split);
  // Gaps of each side in increasing order, between sentinels: gb[1 + k]
  // the k-th below the median walking down, ga[1 + k] the k-th above.
  std::vector<double>& gap = w.gap;
  gap.resize(n_split + 4);
  double* gb = gap.data();
  double* ga = gb + mid + 2;
  const double inf = std::numeric_limits<double>::infinity();
  gb[0] = ga[0] = -inf;
  gb[mid + 1] = ga[n_above + 1] = inf;
  for (size_t k = 0; k < mid; ++k)
    gb[1 + k] = med - run_value[split_order[mid - 1 - k]];
  for (size_t k = 0; k < n_above; ++k)
    ga[1 + k] = run_value[split_order[mid + k]] - med;
  {
    // Up: i, j the next of each side; the below side's k-th is
    // split_order[mid - k], the above side's split_order[mid + k - 1].
    size_t i = 1, j = 1, up = 0;
    // Down: the last unmerged of each side.
    size_t i2 = mid, j2 = n_above, down = n_split;
    auto step_up = [&] {
      const size_t below = gb[i] <= ga[j];
      folded[up++] = split_order[mid + j - 1 - below * (j - 1 + i)];
      i += below;
      j += 1 - below;
    };
    for (size_t t = 0; t < n_split / 2; ++t) {
      step_up();
      const size_t above = ga[j2] >= gb[i2];
      folded[--down] = split_order[mid - i2 + above * (i2 + j2 - 1)];
      j2 -= above;
      i2 -= 1 - above;
    }
    if (n_split % 2) step_up();
  }
  score(
      folded, [&](int r) { return std::abs(run_value[r] - med); }, zf);
  const double q05 = quantile(split_order, split_cum, S, 0.05);
  const double q95 = quantile(split_order, split_cum, S, 0.95);
  // Each split chain's runs: a run starts at each half's first draw (flat
  // c n and c n + n - half), and for an odd n the middle draw is a run of
  // its own just before the second half's.
  std::vector<int>& begin = w.chain_begin;
  std::vector<int>& end = w.chain_end;
  begin.resize(sm);
  end.resize(sm);
  auto run_at = [&](int flat) {
    return static_cast<int>(
        std::lower_bound(runs.first.begin(), runs.first.end(), flat) -
        runs.first.begin());
  };
  for (int c = 0; c < m; ++c) {
    begin[2 * c] = run_at(c * n);
    begin[2 * c + 1] = run_at(c * n + n - half);
    end[2 * c] = begin[2 * c + 1] - n % 2;
    end[2 * c + 1] = c + 1 < m ? run_at((c + 1) * n) : R;
  }
  const RunChains split{&runs, sm, half, begin.data(), end.data()};
  // Each sequence's chain moments once, for its R-hat and its ESS.
  const ChainVariances vz = Variances(split, z);
  g.ess_bulk = Ess(split, z, vz);
  g.rhat = std::max(RhatOf(vz), RhatOf(Variances(split, zf)));
  g.ess_tail = std::min(IndicatorEss(split, run_value, q05),
                        IndicatorEss(split, run_value, q95));
  return out;
}

double SortedQuantile(const double* sorted, size_t n, double p) {
  const double h = (n - 1) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, n - 1);
  return sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
}

double SortedQuantile(const std::vector<double>& sorted, double p) {
  return SortedQuantile(sorted.data(), sorted.size(), p);
}

PosteriorSummary Summarize(std::vector<double>& v) {
  PosteriorSummary s;
  if (v.empty()) {
    s.mean = s.sd = s.q05 = s.q25 = s.q50 = s.q75 = s.q95 = NAN;
    return s;
  }
  const double n = static_cast<double>(v.size());
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / n;
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (n - 1)) : 0.0;
  SelectQuantiles(v, &s);
  return s;
}

}  // namespace d2tsc
