// Google Benchmark targets of the hot path (DESIGN.md §6): one GP
// likelihood evaluation and one lane-cycle fit (4 chains x 1000 iterations)
// for 24, 30 and 36 samples per cycle.
#include <benchmark/benchmark.h>

#include <memory>
#include <random>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/ceres_fit.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/inference/newell_fit.h"
#include "estimation/inference/test_newell_lane.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/queue_model.h"
#include "estimation/model/test_cycles.h"

namespace d2tsc {
namespace {

// A lane-cycle of n 5-s samples drawn from the model with GP noise.
LaneCycle MakeCycle(int n, const Lane& lane, const GpKernelOptions& gp) {
  LaneCycle c;
  c.green_s = 0.3 * n * 5.0;
  c.red_s = n * 5.0 - c.green_s;
  c.flow_complete = true;
  const Theta truth{0.12, 0.5, 3.0};
  c.cycle_flow_veh = DischargedFlow(truth, c.red_s, c.green_s);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  testing::SampleModelCounts(lane, truth, &c);
  const GpFactor f(c.t_s, gp);
  Eigen::VectorXd z(n);
  for (int i = 0; i < n; ++i) z[i] = normal(rng);
  const Eigen::VectorXd e = f.cholesky() * z;
  for (int i = 0; i < n; ++i) c.count_veh[i] += e[i];
  return c;
}

void BM_Likelihood(benchmark::State& state) {
  const Lane lane;
  const GpKernelOptions gp;
  const LaneCycle c = MakeCycle(static_cast<int>(state.range(0)), lane, gp);
  const GpFactor f(c.t_s, gp);
  const CycleLikelihood like(c, lane, f);
  Point3 x(0.1, 0.5, 3.0);
  for (auto _ : state) {
    x[0] += 1e-9;  // defeat hoisting
    benchmark::DoNotOptimize(like(x));
  }
}
BENCHMARK(BM_Likelihood)->Arg(24)->Arg(30)->Arg(36);

// The GP part alone: one whitened quadratic form.
void BM_GpLogDensity(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<double> t(n);
  for (int i = 0; i < n; ++i) t[i] = 5.0 * i;
  const GpFactor f(t, GpKernelOptions{});
  std::vector<double> r(f.padded_size(), 0.0);
  for (int i = 0; i < n; ++i) r[i] = 0.3;
  for (auto _ : state) {
    r[0] += 1e-9;
    benchmark::DoNotOptimize(f.LogDensity(r.data()));
  }
}
BENCHMARK(BM_GpLogDensity)->Arg(24)->Arg(30)->Arg(36);

// The queuing model alone: xi_t(theta) at n times.
void BM_QueueModel(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<double> t(n), out(n);
  for (int i = 0; i < n; ++i) t[i] = 2.5 + 5.0 * i;
  const CycleGeometry g{0.7 * n * 5.0, 0.3 * n * 5.0, 10.0, 20.0, 25.0};
  Theta th{0.12, 0.5, 3.0};
  for (auto _ : state) {
    th.v_n += 1e-12;
    QueueModel(g, th).Evaluate(t.data(), n, out.data());
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_QueueModel)->Arg(24)->Arg(30)->Arg(36);

void BM_LaneCycleFit(benchmark::State& state) {
  const Lane lane;
  const GpKernelOptions gp;
  const LaneCycle c = MakeCycle(static_cast<int>(state.range(0)), lane, gp);
  const GpFactor f(c.t_s, gp);
  LaneCycleFitOptions o;  // 4 chains x 1000 iterations
  std::uint64_t seed = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(FitLaneCycle(c, lane, f, o, seed++));
}
BENCHMARK(BM_LaneCycleFit)
    ->Arg(24)
    ->Arg(30)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

// The chains alone, without summaries and diagnostics.
void BM_LaneCycleChains(benchmark::State& state) {
  const Lane lane;
  const GpKernelOptions gp;
  const LaneCycle c = MakeCycle(static_cast<int>(state.range(0)), lane, gp);
  const GpFactor f(c.t_s, gp);
  LaneCycleFitOptions o;
  std::uint64_t seed = 1;
  for (auto _ : state)
    for (int k = 0; k < o.sampler.chains; ++k)
      benchmark::DoNotOptimize(RunLaneCycleChain(c, lane, f, o, seed++, k));
}
BENCHMARK(BM_LaneCycleChains)
    ->Arg(24)
    ->Arg(30)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

// The summaries and diagnostics alone, of 32 fixed sets of chains (their
// cost depends on how well the chains mix, through the ESS lags).
void BM_SummarizeLaneCycle(benchmark::State& state) {
  const Lane lane;
  const GpKernelOptions gp;
  const LaneCycle c = MakeCycle(static_cast<int>(state.range(0)), lane, gp);
  const GpFactor f(c.t_s, gp);
  const LaneCycleFitOptions o;
  std::vector<std::vector<ChainOutput>> sets(32);
  for (size_t s = 0; s < sets.size(); ++s)
    for (int k = 0; k < o.sampler.chains; ++k)
      sets[s].push_back(RunLaneCycleChain(c, lane, f, o, s + 1, k));
  size_t s = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        SummarizeLaneCycle(c, lane, sets[s++ % sets.size()], o));
}
BENCHMARK(BM_SummarizeLaneCycle)
    ->Arg(24)
    ->Arg(30)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

// One quantity's summary from its runs (SummarizeRuns), as the copula
// chains leave them: 4 chains of range(0) draws that move 65% of the time
// (a rerun repeats the state). range(1): 1 with the diagnostics (R-hat,
// bulk and tail ESS: theta and the delay), 0 quantiles only (max queue,
// end residual), 2 the moments alone (departures).
void BM_SummarizeRuns(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0)), m = 4;
  std::mt19937_64 rng(1);
  std::normal_distribution<double> z;
  std::uniform_real_distribution<double> u;
  std::vector<double> draws(static_cast<size_t>(m) * n);
  for (int c = 0; c < m; ++c) {
    double x = 30.0 + 5.0 * z(rng);
    for (int i = 0; i < n; ++i) {
      if (u(rng) < 0.65) x = 30.0 + 5.0 * z(rng);
      draws[static_cast<size_t>(c) * n + i] = x;
    }
  }
  const DrawRuns runs =
      DrawRuns::Find(m, n, [&](int k) { return draws[k] == draws[k - 1]; });
  std::vector<double> value(runs.runs());
  for (int r = 0; r < runs.runs(); ++r) value[r] = draws[runs.first[r]];
  for (auto _ : state) {
    if (state.range(1) == 2) {
      benchmark::DoNotOptimize(SummarizeRunMoments(runs, value.data()));
    } else {
      benchmark::DoNotOptimize(
          SummarizeRuns(runs, value.data(), state.range(1) == 1));
    }
  }
}
BENCHMARK(BM_SummarizeRuns)
    ->ArgsProduct({{384, 700}, {1, 0, 2}})
    ->Unit(benchmark::kMicrosecond);

// The smoothed Ceres fit of the same cycle, default options (the tiny
// solver from one start).
void BM_CeresFit(benchmark::State& state) {
  const Lane lane;
  const GpKernelOptions gp;
  const LaneCycle c = MakeCycle(static_cast<int>(state.range(0)), lane, gp);
  const GpFactor f(c.t_s, gp);
  const CeresFitOptions o;
  for (auto _ : state)
    benchmark::DoNotOptimize(
        FitLaneCycleCeres(c, lane, f, ParameterBounds{}, o));
}
BENCHMARK(BM_CeresFit)
    ->Arg(24)
    ->Arg(30)
    ->Arg(36)
    ->Unit(benchmark::kMillisecond);

// The Newell lane's day, its cycles' quantity functions and 64 draws.
struct QuantitiesCase {
  testing::NewellLaneDay day;
  std::vector<Point3> draws = std::vector<Point3>(64);
  std::vector<NewellQuantities> q;
  QuantitiesCase() {
    const NewellLane nl = NewellLaneOf(day.lane, 3.0);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> v_n(0.02, 0.3), v_s(0.35, 0.55),
        r0(0.0, 8.0);
    for (Point3& x : draws) x = Point3(v_n(rng), v_s(rng), r0(rng));
    for (const LaneCycle& c : day.cycles)
      q.emplace_back(nl, NewellCycle{c.red_s, c.green_s, c.prev_green_s, NAN},
                     &c, day.factor.get());
  }
};

// The queue, delay (with the realised-arrival correction) and residual of
// one draw: what the summaries compute for every distinct draw. 64 draws
// per cycle of the Newell lane's day, reported per draw.
void BM_NewellQuantities(benchmark::State& state) {
  const QuantitiesCase k;
  double sum = 0.0;
  for (auto _ : state)
    for (const NewellQuantities& f : k.q)
      for (const Point3& x : k.draws) sum += f(x).delay_veh_s;
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * k.q.size() * k.draws.size());
}
BENCHMARK(BM_NewellQuantities);

// The same per draw, the draws of a cycle in one batch, one per SIMD lane
// (what the summaries call).
void BM_NewellQuantitiesBatch(benchmark::State& state) {
  const QuantitiesCase k;
  std::vector<DrawQuantities> out(k.draws.size());
  double sum = 0.0;
  for (auto _ : state)
    for (const NewellQuantities& f : k.q) {
      f.Batch(k.draws.data(), static_cast<int>(k.draws.size()), out.data());
      sum += out[0].delay_veh_s;
    }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * k.q.size() * k.draws.size());
}
BENCHMARK(BM_NewellQuantitiesBatch);

// The Newell lane-cycle log posterior per theta: one at a time (Arg 0, the
// random-walk steps) or 128 in one batch (Arg 1, the copula's and uniform
// proposals drawn ahead).
void BM_NewellDensity(benchmark::State& state) {
  const testing::NewellLaneDay day;
  const NewellOptions priors;
  const Box box = NewellBox(day.lane, ParameterBounds{}, priors);
  CarriedState carried;
  carried.valid = true;
  carried.zero_share = 0.6;
  carried.residual_mean_veh = 3.0;
  carried.residual_sd_veh = 1.5;
  carried.departures_veh = 16.0;
  carried.demand_veh_s = 0.12;
  const NewellCycleDensity target(day.cycles[20], day.lane, *day.factor, priors,
                                  box, carried);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> v_n(0.02, 0.3), v_s(0.35, 0.55),
      r0(0.0, 8.0);
  const int n = 128;
  std::vector<double> a(n), b(n), c(n), out(n);
  for (int i = 0; i < n; ++i) {
    a[i] = v_n(rng);
    b[i] = v_s(rng);
    c[i] = r0(rng);
  }
  double sum = 0.0;
  for (auto _ : state) {
    if (state.range(0) == 1) {
      target.EvaluateBatch(a.data(), b.data(), c.data(), n, out.data());
      sum += out[0];
    } else {
      for (int i = 0; i < n; ++i) sum += target(Point3(a[i], b[i], c[i]));
    }
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_NewellDensity)->Arg(0)->Arg(1);

// The default fit of one lane's cycles (Ceres MAP, copula chains 4 x 1000
// with a rerun where the diagnostics fail, summaries, backward pass):
// reported per lane-cycle. Arg 3: the same without the rerun; 1: the
// Laplace chains alone (the default before the copula sampler); 0: the
// adaptive random walk.
void BM_NewellLaneFit(benchmark::State& state) {
  const testing::NewellLaneDay day;
  const std::vector<const GpFactor*> factors(day.cycles.size(),
                                             day.factor.get());
  NewellFitMethod method;
  method.laplace = state.range(0) != 0;
  LaneCycleFitOptions options;
  options.sampler.copula = state.range(0) >= 2;
  if (state.range(0) == 3) options.sampler.copula_retries = 0;
  std::vector<LaneCycleEstimate> e(day.cycles.size());
  double ess = 0.0, pass = 0.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    FitNewellLane(day.cycles, day.ids, day.lane, factors, options,
                  NewellOptions{}, method, seed++, &e);
    for (const LaneCycleEstimate& x : e) {
      ess += x.ess_min;
      pass +=
          x.rhat_max <= options.rhat_threshold && x.ess_min >= options.min_ess;
    }
  }
  const double fits = static_cast<double>(state.iterations()) * e.size();
  state.SetItemsProcessed(static_cast<int64_t>(fits));
  // Smallest bulk/tail ESS over (v_n, v_s, r_0, delay), per lane-cycle, and
  // the share of lane-cycles passing R-hat <= 1.01 and ESS >= 400.
  state.counters["ess_min"] = ess / fits;
  state.counters["pass"] = pass / fits;
}
BENCHMARK(BM_NewellLaneFit)
    ->Arg(2)
    ->Arg(3)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace d2tsc
