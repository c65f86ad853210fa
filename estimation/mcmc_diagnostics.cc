#include "estimation/mcmc_diagnostics.h"

#include <Eigen/Core>
#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <numeric>
#include <unordered_map>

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

double Rhat(const std::vector<double>& x, int m, int n) {
  double mean_all = 0.0, W = 0.0;
  std::vector<double> means(m);
  for (int c = 0; c < m; ++c) {
    const double* v = x.data() + c * n;
    const double mu = std::accumulate(v, v + n, 0.0) / n;
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += (v[i] - mu) * (v[i] - mu);
    W += s / (n - 1);
    means[c] = mu;
    mean_all += mu;
  }
  W /= m;
  mean_all /= m;
  double B = 0.0;
  for (double mu : means) B += (mu - mean_all) * (mu - mean_all);
  B = m > 1 ? B * n / (m - 1) : 0.0;
  if (!(W > 0.0)) return B > 0.0 ? INFINITY : NAN;
  const double var_plus = (n - 1.0) / n * W + B / n;
  return std::sqrt(var_plus / W);
}

double Ess(const std::vector<double>& x, int m, int n) {
  std::vector<double> means(m), vars(m);
  double mean_all = 0.0;
  for (int c = 0; c < m; ++c) {
    const double* v = x.data() + c * n;
    means[c] = std::accumulate(v, v + n, 0.0) / n;
    double s = 0.0;
    for (int i = 0; i < n; ++i) s += (v[i] - means[c]) * (v[i] - means[c]);
    vars[c] = s / (n - 1);
    mean_all += means[c];
  }
  mean_all /= m;
  double W = std::accumulate(vars.begin(), vars.end(), 0.0) / m;
  double B = 0.0;
  for (double mu : means) B += (mu - mean_all) * (mu - mean_all);
  B = m > 1 ? B * n / (m - 1) : 0.0;
  const double var_plus = (n - 1.0) / n * W + B / n;
  if (!(W > 0.0) || !(var_plus > 0.0)) return NAN;
  // Centre each chain once; the autocovariance at lag t is then a dot
  // product of two shifted slices, which Eigen vectorises (a plain loop
  // reduction would not be, without reassociation).
  std::vector<double> centred(x.size());
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) centred[c * n + i] = x[c * n + i] - means[c];
  // Mean over chains of the biased autocovariance at lag t.
  auto rho = [&](int t) {
    double acov = 0.0;
    for (int c = 0; c < m; ++c) {
      const double* v = centred.data() + c * n;
      acov += Eigen::Map<const Eigen::VectorXd>(v, n - t).dot(
          Eigen::Map<const Eigen::VectorXd>(v + t, n - t));
    }
    acov /= static_cast<double>(m) * n;
    return 1.0 - (W - acov) / var_plus;
  };
  // Geyer's initial monotone sequence over pairs (rho_2k + rho_2k+1).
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

double Quantile(const std::vector<double>& sorted, double p) {
  const double h = (sorted.size() - 1) * p;
  const size_t lo = static_cast<size_t>(std::floor(h));
  const size_t hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - lo) * (sorted[hi] - sorted[lo]);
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
  const double median = Quantile(sorted, 0.5);
  std::vector<double> folded(s.size());
  for (size_t i = 0; i < s.size(); ++i) folded[i] = std::abs(s[i] - median);
  const std::vector<double> zf = RankNormalise(folded);
  out.rhat = std::max(Rhat(z, m, n), Rhat(zf, m, n));
  if (sorted.front() == sorted.back()) out.rhat = NAN;
  out.ess_bulk = Ess(z, m, n);
  const double q05 = Quantile(sorted, 0.05), q95 = Quantile(sorted, 0.95);
  std::vector<double> lo(s.size()), hi(s.size());
  for (size_t i = 0; i < s.size(); ++i) {
    lo[i] = s[i] <= q05 ? 1.0 : 0.0;
    hi[i] = s[i] <= q95 ? 1.0 : 0.0;
  }
  out.ess_tail = std::min(Ess(lo, m, n), Ess(hi, m, n));
  return out;
}

QuantitySummary SummarizeDraws(const ChainDraws& d) {
  QuantitySummary out;
  const int n = d.per_chain, m = d.chains;
  const size_t all = static_cast<size_t>(n) * m;
  // Sort (value, flat index) once. MH chains repeat a value on every
  // rejection, so sort runs of repeats and expand them: a third of the
  // elements at typical acceptance rates. Runs end at the split-chain
  // boundaries so each lies within one split chain.
  const int half_n = n / 2;
  std::vector<std::pair<double, int>> runs;  // (value, first flat index)
  std::vector<int> run_length;
  runs.reserve(all);
  run_length.reserve(all);
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) {
      const int k = c * n + i;
      const bool boundary = i == 0 || i == half_n || i == n - half_n;
      if (!boundary && d.data[k] == d.data[k - 1]) {
        ++run_length[runs.size() - 1];
      } else {
        runs.push_back({d.data[k], static_cast<int>(runs.size())});
        run_length.push_back(1);
      }
    }
  std::vector<int> run_start(runs.size());
  for (size_t r = 0, k = 0; r < runs.size(); k += run_length[r], ++r)
    run_start[r] = static_cast<int>(k);
  std::sort(runs.begin(), runs.end());
  std::vector<std::pair<double, int>> sorted;
  sorted.reserve(all);
  for (const auto& [value, r] : runs)
    for (int j = 0; j < run_length[r]; ++j)
      sorted.push_back({value, run_start[r] + j});
  std::vector<double> values(all);
  double sum = 0.0;
  for (size_t k = 0; k < all; ++k) {
    values[k] = sorted[k].first;
    sum += values[k];
  }
  PosteriorSummary& p = out.posterior;
  p.mean = sum / all;
  double ss = 0.0;
  for (double v : values) ss += (v - p.mean) * (v - p.mean);
  p.sd = all > 1 ? std::sqrt(ss / (all - 1)) : 0.0;
  p.q05 = Quantile(values, 0.05);
  p.q25 = Quantile(values, 0.25);
  p.q50 = Quantile(values, 0.5);
  p.q75 = Quantile(values, 0.75);
  p.q95 = Quantile(values, 0.95);
  if (n < 4) {
    out.diagnostics = {NAN, NAN, NAN};
    return out;
  }
  // Split chains: draw (c, i) goes to split chain 2c (first half) or 2c+1
  // (second half); the middle draw of an odd-length chain is left out.
  const int half = n / 2, sm = 2 * m;
  const size_t S = static_cast<size_t>(sm) * half;
  auto split_slot = [&](int flat) -> int {
    const int c = flat / n, i = flat % n;
    if (i < half) return (2 * c) * half + i;
    if (i >= n - half) return (2 * c + 1) * half + (i - (n - half));
    return -1;
  };
  std::vector<int> inc_slot;  // split slots in increasing value order
  std::vector<double> inc_value;
  inc_slot.reserve(S);
  inc_value.reserve(S);
  std::vector<double> raw(S);
  for (size_t k = 0; k < all; ++k) {
    const int s = split_slot(sorted[k].second);
    if (s < 0) continue;
    inc_slot.push_back(s);
    inc_value.push_back(sorted[k].first);
    raw[s] = sorted[k].first;
  }
  ConvergenceDiagnostics& g = out.diagnostics;
  if (inc_value.front() == inc_value.back()) {
    g = {NAN, NAN, NAN};
    return out;
  }
  std::vector<double> z(S), zf(S);
  ScoreSorted(
      S, [&](size_t k) { return inc_value[k]; },
      [&](size_t k) { return inc_slot[k]; }, &z);
  // Folded values |x - median| in increasing order: merge the values below
  // the median (walking down) with those above it (walking up).
  const double med = Quantile(inc_value, 0.5);
  const size_t mid = std::lower_bound(inc_value.begin(), inc_value.end(), med) -
                     inc_value.begin();
  std::vector<size_t> folded_order;
  folded_order.reserve(S);
  size_t lo = mid, hi = mid;
  while (lo > 0 || hi < S) {
    if (hi >= S || (lo > 0 && med - inc_value[lo - 1] <= inc_value[hi] - med)) {
      folded_order.push_back(--lo);
    } else {
      folded_order.push_back(hi++);
    }
  }
  ScoreSorted(
      S, [&](size_t k) { return std::abs(inc_value[folded_order[k]] - med); },
      [&](size_t k) { return inc_slot[folded_order[k]]; }, &zf);
  g.rhat = std::max(Rhat(z, sm, half), Rhat(zf, sm, half));
  g.ess_bulk = Ess(z, sm, half);
  const double q05 = Quantile(inc_value, 0.05), q95 = Quantile(inc_value, 0.95);
  std::vector<double> ilo(S), ihi(S);
  for (size_t k = 0; k < S; ++k) {
    ilo[k] = raw[k] <= q05 ? 1.0 : 0.0;
    ihi[k] = raw[k] <= q95 ? 1.0 : 0.0;
  }
  g.ess_tail = std::min(Ess(ilo, sm, half), Ess(ihi, sm, half));
  return out;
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
  // Selection instead of a full sort: each quantile needs two order
  // statistics, found in increasing order so each search narrows the next.
  auto quantile = [&](double p) {
    const double h = (v.size() - 1) * p;
    const size_t lo = static_cast<size_t>(std::floor(h));
    std::nth_element(v.begin(), v.begin() + lo, v.end());
    const double a = v[lo];
    if (lo + 1 >= v.size()) return a;
    const double b = *std::min_element(v.begin() + lo + 1, v.end());
    return a + (h - lo) * (b - a);
  };
  s.q05 = quantile(0.05);
  s.q25 = quantile(0.25);
  s.q50 = quantile(0.5);
  s.q75 = quantile(0.75);
  s.q95 = quantile(0.95);
  return s;
}

}  // namespace d2tsc
