#include "estimation/inference/lane_cycle_fit.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <string_view>

#include "estimation/inference/seed_sequence.h"
#include "estimation/io/input_error.h"
#include "estimation/model/shockwave.h"

namespace d2tsc {

void ParameterBounds::Validate() const {
  if (!(v_n_max_veh_s > 0.0))
    throw OptionError("v_n_max_veh_s", "must be positive");
  if (!(v_s_min_veh_s >= 0.0))
    throw OptionError("v_s_min_veh_s", "must be non-negative");
  if (!(v_s_max_veh_s > v_s_min_veh_s))
    throw OptionError("v_s_max_veh_s", "must exceed v_s_min_veh_s");
}

void LaneCycleFitOptions::Validate() const {
  sampler.Validate();
  bounds.Validate();
  if (min_samples < 2) throw OptionError("min_samples", "must be at least 2");
  if (!(rhat_threshold >= 1.0))
    throw OptionError("rhat_threshold", "must be at least 1");
  if (!(min_ess >= 0.0)) throw OptionError("min_ess", "must be non-negative");
  if (reward_draws < 1) throw OptionError("reward_draws", "must be at least 1");
  if (!(storage_margin_m >= 0.0))
    throw OptionError("storage_margin_m", "must be non-negative");
  if (!(nearly_cleared_veh >= 0.0))
    throw OptionError("nearly_cleared_veh", "must be non-negative");
}

const char* FitStatusName(FitStatus status) {
  switch (status) {
    case FitStatus::kOk:
      return "ok";
    case FitStatus::kTooFewSamples:
      return "too_few_samples";
    case FitStatus::kIncompleteFlow:
      return "incomplete_flow";
    case FitStatus::kInitFailed:
      return "init_failed";
  }
  return "unknown";
}

namespace {
constexpr const char* kFlagNames[] = {
    "oversaturated", "beyond_range",      "rhat",
    "low_ess",       "count_gap",         "flow_fallback",
    "nonfinite",     "few_accepted",      "methods_disagree",
    "ceres_failed",  "proposal_fallback", "at_storage",
    "long_queue",    "nearly_cleared"};
constexpr int kFlagCount = static_cast<int>(std::size(kFlagNames));
}  // namespace

std::string FlagNames(unsigned flags) {
  std::string out;
  for (int b = 0; b < kFlagCount; ++b)
    if (flags & (1u << b))
      out += (out.empty() ? "" : ";") + std::string(kFlagNames[b]);
  return out;
}

unsigned FlagsFromNames(const std::string& names) {
  unsigned flags = 0;
  for (size_t from = 0; from <= names.size();) {
    size_t to = names.find(';', from);
    if (to == std::string::npos) to = names.size();
    const std::string_view name(names.data() + from, to - from);
    for (int b = 0; b < kFlagCount; ++b)
      if (name == kFlagNames[b]) flags |= 1u << b;
    from = to + 1;
  }
  return flags;
}

PaddedSamples::PaddedSamples(const LaneCycle& cycle, const GpFactor& factor)
    : t(factor.padded_size(), 0.0),
      y(factor.padded_size(), 0.0),
      mask(factor.padded_size(), 0.0),
      residual(factor.padded_size(), 0.0) {
  for (size_t i = 0; i < cycle.t_s.size(); ++i) {
    t[i] = cycle.t_s[i];
    y[i] = cycle.count_veh[i];
    mask[i] = 1.0;
  }
}

void PaddedSamples::Residual(double* r) const {
  const int n = static_cast<int>(t.size());
  for (int i = 0; i < n; ++i) r[i] = mask[i] * (y[i] - r[i]);
}

CycleLikelihood::CycleLikelihood(const LaneCycle& cycle, const Lane& lane,
                                 const GpFactor& factor)
    : factor_(factor), samples_(cycle, factor) {
  geometry_.red_s = cycle.red_s;
  geometry_.green_s = cycle.green_s;
  geometry_.flow_veh = std::max(0.0, cycle.cycle_flow_veh);
  geometry_.capacity_veh = lane.capacity_veh();
  geometry_.starting_wave_s = lane.fd.starting_wave_time_s;
}

double CycleLikelihood::operator()(const Point3& x) const {
  if (!(x[0] < x[1])) return -INFINITY;  // v_n < v_s
  const QueueModel model(geometry_, Theta{x[0], x[1], x[2]});
  double* r = samples_.residual.data();
  model.Evaluate(samples_.t.data(), static_cast<int>(samples_.t.size()), r);
  samples_.Residual(r);
  return factor_.LogDensity(r);
}

Box ThetaBox(const Lane& lane, const ParameterBounds& b) {
  Box box;
  box.lower = Point3(0.0, b.v_s_min_veh_s, 0.0);
  box.upper = Point3(b.v_n_max_veh_s, b.v_s_max_veh_s, lane.capacity_veh());
  return box;
}

std::uint64_t ChainSeed(std::uint64_t run_seed, int lane, double start_s,
                        int chain) {
  return StreamSeed({run_seed, static_cast<std::uint64_t>(lane),
                     static_cast<std::uint64_t>(std::llround(start_s * 1000.0)),
                     static_cast<std::uint64_t>(chain)});
}

FitStatus PrecheckLaneCycle(const LaneCycle& c, const LaneCycleFitOptions& o) {
  if (static_cast<int>(c.t_s.size()) < o.min_samples)
    return FitStatus::kTooFewSamples;
  if (!c.flow_complete) return FitStatus::kIncompleteFlow;
  return FitStatus::kOk;
}

unsigned QueueFlags(const Lane& lane, const LaneCycleFitOptions& o,
                    bool oversaturated, double max_queue_m,
                    double end_residual_veh) {
  unsigned flags = 0;
  if (oversaturated) flags |= kFlagOversaturated;
  if (max_queue_m > lane.detection_range_m) flags |= kFlagBeyondRange;
  if (max_queue_m >= 2.0 * lane.detection_range_m) flags |= kFlagLongQueue;
  if (std::isfinite(lane.storage_m) &&
      max_queue_m >= lane.storage_m - o.storage_margin_m)
    flags |= kFlagAtStorage;
  if (oversaturated && end_residual_veh < o.nearly_cleared_veh)
    flags |= kFlagNearlyCleared;
  return flags;
}

ChainOutput RunLaneCycleChain(const LaneCycle& cycle, const Lane& lane,
                              const GpFactor& factor,
                              const LaneCycleFitOptions& options,
                              std::uint64_t run_seed, int chain,
                              const Point3* center) {
  const CycleLikelihood target(cycle, lane, factor);
  const Box box = ThetaBox(lane, options.bounds);
  const std::uint64_t seed =
      ChainSeed(run_seed, cycle.lane, cycle.start_s, chain);
  if (center == nullptr) return RunChain(target, box, options.sampler, seed);
  std::mt19937_64 rng(seed ^ 0x5eedc3e5ULL);
  std::normal_distribution<double> normal;
  Point3 init;
  for (int d = 0; d < 3; ++d)
    init[d] = std::clamp(
        (*center)[d] + 0.05 * (box.upper[d] - box.lower[d]) * normal(rng),
        box.lower[d], box.upper[d]);
  return RunChain(target, box, options.sampler, seed, &init);
}

namespace {

// Status, acceptance and non-finite counts over the chains; false when the
// lane-cycle cannot be summarised.
bool StartEstimate(const LaneCycle& cycle,
                   const std::vector<ChainOutput>& chains,
                   const LaneCycleFitOptions& o, LaneCycleEstimate* e) {
  e->status = PrecheckLaneCycle(cycle, o);
  if (e->status != FitStatus::kOk) return false;
  int proposals = 0, accepted = 0;
  for (const ChainOutput& c : chains) {
    if (c.init_failed) e->status = FitStatus::kInitFailed;
    proposals += c.proposals;
    accepted += c.accepted;
    e->nonfinite += c.nonfinite;
  }
  if (e->status != FitStatus::kOk) return false;
  e->acceptance = proposals ? static_cast<double>(accepted) / proposals : 0.0;
  return true;
}

// The R-hat and ESS flags one quantity's diagnostics earn; NaN fails, as
// in FinishEstimate.
unsigned ConvergenceFlags(const ConvergenceDiagnostics& g,
                          const LaneCycleFitOptions& o) {
  unsigned flags = 0;
  if (!(g.rhat <= o.rhat_threshold)) flags |= kFlagRhat;
  if (!(g.ess_bulk >= o.min_ess) || !(g.ess_tail >= o.min_ess))
    flags |= kFlagLowEss;
  return flags;
}

// Convergence summary, thinned reward draws, shares and flags, once the
// posterior summaries are in place.
void FinishEstimate(const LaneCycle& cycle, const Lane& lane,
                    const std::vector<double>& pool_delay, int over, int beyond,
                    bool residual_known, const LaneCycleFitOptions& o,
                    LaneCycleEstimate* e) {
  e->rhat_max = 0.0;
  e->ess_min = INFINITY;
  for (const ConvergenceDiagnostics& g : e->diagnostics) {
    // A quantity that never moved has undefined R-hat: count it as not
    // converged rather than hide it.
    e->rhat_max = std::max(e->rhat_max, std::isnan(g.rhat) ? INFINITY : g.rhat);
    for (double ess : {g.ess_bulk, g.ess_tail})
      e->ess_min = std::min(e->ess_min, std::isnan(ess) ? 0.0 : ess);
  }
  // Thinned delay draws, evenly spaced over the pool.
  const size_t pool_size = pool_delay.size();
  const int keep = std::min<int>(o.reward_draws, static_cast<int>(pool_size));
  e->delay_draws.resize(keep);
  for (int j = 0; j < keep; ++j)
    e->delay_draws[j] = pool_delay[static_cast<size_t>(j) * pool_size / keep];
  e->oversaturated_share =
      pool_size ? static_cast<double>(over) / pool_size : 0.0;
  e->beyond_range_share =
      pool_size ? static_cast<double>(beyond) / pool_size : 0.0;

  e->flags |=
      QueueFlags(lane, o, e->oversaturated_share > 0.5, e->max_queue_m.q50,
                 residual_known ? e->end_residual_veh.q50 : NAN);
  if (!(e->rhat_max <= o.rhat_threshold)) e->flags |= kFlagRhat;
  if (!(e->ess_min >= o.min_ess)) e->flags |= kFlagLowEss;
  if (cycle.count_gap) e->flags |= kFlagCountGap;
  if (cycle.flow_split_fallback) e->flags |= kFlagFlowFallback;
  if (e->nonfinite > 0) e->flags |= kFlagNonFinite;
}

}  // namespace

LaneCycleEstimate SummarizeChains(const LaneCycle& cycle, const Lane& lane,
                                  const std::vector<ChainOutput>& chains,
                                  const LaneCycleFitOptions& o,
                                  const DrawQuantityFn& quantities,
                                  bool carries_residual) {
  return SummarizeChains(
      cycle, lane, chains, o,
      [&](const Point3* x, int count, DrawQuantities* out) {
        for (int i = 0; i < count; ++i) out[i] = quantities(x[i]);
      },
      carries_residual);
}

LaneCycleEstimate SummarizeChains(const LaneCycle& cycle, const Lane& lane,
                                  const std::vector<ChainOutput>& chains,
                                  const LaneCycleFitOptions& o,
                                  const DrawQuantityBatchFn& quantities,
                                  bool carries_residual, bool provisional) {
  LaneCycleEstimate e;
  if (!StartEstimate(cycle, chains, o, &e)) return e;
  // The summarised draws are the diagnosed draws. A rejected proposal
  // repeats the state, so the queue model runs once per run of repeats and
  // every quantity is summarised from its values per run.
  const int m = static_cast<int>(chains.size());
  const int n = static_cast<int>(chains[0].draws.size());
  // Buffers kept per thread: fresh ones per lane-cycle cost page faults.
  thread_local DrawRuns runs;
  thread_local std::vector<double> values, pool_delay;
  thread_local std::vector<Point3> distinct;
  thread_local std::vector<DrawQuantities> derived;
  DrawRuns::Find(
      m, n,
      [&](int c, int i) {
        // All three compared, without a branch between them.
        const Point3 &a = chains[c].draws[i], &b = chains[c].draws[i - 1];
        return (a[0] == b[0]) & (a[1] == b[1]) & (a[2] == b[2]);
      },
      &runs);
  const int R = runs.runs();
  values.resize(7 * static_cast<size_t>(R));
  auto quantity = [&](int q) {
    return values.data() + static_cast<size_t>(q) * R;
  };
  pool_delay.resize(static_cast<size_t>(m) * n);
  int over = 0, beyond = 0, cleared = 0;
  distinct.resize(R);
  derived.resize(R);
  for (int r = 0, c = 0; r < R; ++r) {
    const int k = runs.first[r];
    while (k >= (c + 1) * n) ++c;  // runs ascend: no division per run
    distinct[r] = chains[c].draws[k - c * n];
    for (int d = 0; d < 3; ++d) quantity(d)[r] = distinct[r][d];
  }
  PosteriorSummary* theta_summary[3] = {&e.v_n, &e.v_s, &e.xi0};
  unsigned theta_flags = 0;
  // r_0 first: its tail ESS fails most often, and a provisional summary
  // stops at the first quantity that fails.
  for (int q : {2, 0, 1}) {
    const QuantitySummary qs = SummarizeRuns(runs, quantity(q));
    e.diagnostics[q] = qs.diagnostics;
    *theta_summary[q] = qs.posterior;
    theta_flags |= ConvergenceFlags(qs.diagnostics, o);
    if (provisional && theta_flags) break;
  }
  if (provisional && theta_flags) {
    // What FinishEstimate would flag, from theta alone (as far as its
    // first failure): the rest could only add to it.
    e.flags |= theta_flags;
    e.draws = m * n;
    e.provisional = true;
    return e;
  }
  quantities(distinct.data(), R, derived.data());
  for (int r = 0; r < R; ++r) {
    const DrawQuantities& qd = derived[r];
    quantity(3)[r] = qd.delay_veh_s;
    quantity(4)[r] = qd.max_queue_m;
    quantity(5)[r] = qd.end_residual_veh;
    quantity(6)[r] = qd.departures_veh;
    std::fill_n(pool_delay.begin() + runs.first[r], runs.length[r],
                qd.delay_veh_s);
    over += qd.oversaturated * runs.length[r];
    cleared += !qd.oversaturated * runs.length[r];
    beyond += (qd.max_queue_m > lane.detection_range_m) * runs.length[r];
  }
  {
    const QuantitySummary qs = SummarizeRuns(runs, quantity(3));
    e.diagnostics[3] = qs.diagnostics;
    e.delay_veh_s = qs.posterior;
  }
  e.max_queue_m = SummarizeRuns(runs, quantity(4), false).posterior;
  if (carries_residual) {
    e.end_residual_veh = SummarizeRuns(runs, quantity(5), false).posterior;
    // Only its mean is carried to the next cycle: no sort for quantiles.
    e.departures_veh = SummarizeRunMoments(runs, quantity(6));
  }
  e.cleared_share = static_cast<double>(cleared) / (static_cast<double>(m) * n);
  e.draws = m * n;
  FinishEstimate(cycle, lane, pool_delay, over, beyond, carries_residual, o,
                 &e);
  return e;
}

LaneCycleEstimate SummarizeLaneCycle(const LaneCycle& cycle, const Lane& lane,
                                     const std::vector<ChainOutput>& chains,
                                     const LaneCycleFitOptions& o) {
  if (!o.sampler.paper)
    return SummarizeChains(
        cycle, lane, chains, o,
        [&](const Point3& x) {
          const QueueDelay qd = ShockwaveQueueDelay(
              {x[0], x[1], x[2]}, cycle.red_s, cycle.cycle_s(), lane);
          return DrawQuantities{qd.max_queue_m, qd.delay_veh_s, 0.0, 0.0,
                                qd.oversaturated};
        },
        false);
  LaneCycleEstimate e;
  if (!StartEstimate(cycle, chains, o, &e)) return e;
  // Diagnostics run on iteration-indexed draws: those after the burn-in
  // share of iterations. The summaries are of the accepted states after
  // discarding the first share of them.
  const int m = static_cast<int>(chains.size());
  const int total = static_cast<int>(chains[0].draws.size());
  const int skip = static_cast<int>(total * o.sampler.paper_burn_in_fraction);
  const int n = total - skip;
  std::vector<double> pool_delay;
  int over = 0, beyond = 0;
  std::vector<double> diag_values(4 * static_cast<size_t>(m) * n);
  auto slot = [&](int q) {
    return diag_values.data() + static_cast<size_t>(q) * m * n;
  };
  for (int c = 0; c < m; ++c)
    for (int i = 0; i < n; ++i) {
      const Point3& x = chains[c].draws[skip + i];
      const QueueDelay qd = ShockwaveQueueDelay({x[0], x[1], x[2]}, cycle.red_s,
                                                cycle.cycle_s(), lane);
      const size_t k = static_cast<size_t>(c) * n + i;
      for (int d = 0; d < 3; ++d) slot(d)[k] = x[d];
      slot(3)[k] = qd.delay_veh_s;
    }
  for (int q = 0; q < 4; ++q)
    e.diagnostics[q] = n >= 4 ? Diagnose({slot(q), m, n})
                              : ConvergenceDiagnostics{NAN, NAN, NAN};
  std::vector<Point3> pool;
  for (const ChainOutput& c : chains) {
    const size_t drop = static_cast<size_t>(c.accepted_states.size() *
                                            o.sampler.paper_burn_in_fraction);
    pool.insert(pool.end(), c.accepted_states.begin() + drop,
                c.accepted_states.end());
  }
  if (pool.size() < 4) e.flags |= kFlagFewAccepted;
  e.draws = static_cast<int>(pool.size());
  std::vector<double> v[3], queue;
  for (const Point3& x : pool) {
    const QueueDelay qd = ShockwaveQueueDelay({x[0], x[1], x[2]}, cycle.red_s,
                                              cycle.cycle_s(), lane);
    for (int k = 0; k < 3; ++k) v[k].push_back(x[k]);
    queue.push_back(qd.max_queue_m);
    pool_delay.push_back(qd.delay_veh_s);
    over += qd.oversaturated;
    beyond += qd.max_queue_m > lane.detection_range_m;
  }
  PosteriorSummary* theta_summary[3] = {&e.v_n, &e.v_s, &e.xi0};
  for (int k = 0; k < 3; ++k) *theta_summary[k] = Summarize(v[k]);
  std::vector<double> d = pool_delay;
  e.delay_veh_s = Summarize(d);
  e.max_queue_m = Summarize(queue);
  FinishEstimate(cycle, lane, pool_delay, over, beyond, false, o, &e);
  return e;
}

LaneCycleEstimate FitLaneCycle(const LaneCycle& cycle, const Lane& lane,
                               const GpFactor& factor,
                               const LaneCycleFitOptions& options,
                               std::uint64_t run_seed) {
  std::vector<ChainOutput> chains;
  if (PrecheckLaneCycle(cycle, options) == FitStatus::kOk)
    for (int c = 0; c < options.sampler.chains; ++c)
      chains.push_back(
          RunLaneCycleChain(cycle, lane, factor, options, run_seed, c));
  return SummarizeLaneCycle(cycle, lane, chains, options);
}

}  // namespace d2tsc
