// Training steps per second of each offline learner at the paper's sizes
// (2 hidden layers of 256, batch 256) on a dataset shaped like the 17-lane
// intersection's (39 state features, 5 action entries), one thread.
#include <benchmark/benchmark.h>

#include <random>

#include "rl/offline_learner.h"

namespace d2tsc {
namespace {

OfflineDataset RandomDataset(int n) {
  OfflineDataset d;
  d.state_size = 39;
  d.action_size = 5;
  for (int j = 0; j < d.state_size; ++j) d.state_names.push_back("s");
  for (int j = 0; j < d.action_size; ++j) d.action_names.push_back("a");
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<float> u(0.05f, 1.0f);
  for (int i = 0; i < n; ++i) {
    d.day.push_back(0);
    d.decision_s.push_back(i);
    for (int j = 0; j < d.state_size; ++j) {
      d.state.push_back(u(rng));
      d.next_state.push_back(u(rng));
    }
    float y[4], sum = 0;
    for (float& v : y) sum += (v = u(rng));
    d.action.push_back(u(rng) * 0.9f);
    for (float v : y) d.action.push_back(v / sum);
    d.reward.push_back(-u(rng));
  }
  d.ComputeStatistics();
  return d;
}

// The BLAS decides the step time: the context line shows it is d2tsc
// train's. Set before main, while the context is still open.
const bool kBlasContext =
    (benchmark::AddCustomContext("blas", BlasLibrary()), true);

void BM_TrainStep(benchmark::State& state) {
  static const OfflineDataset d = RandomDataset(20000);

  OfflineLearnerConfig c;
  c.algorithm = static_cast<OfflineAlgorithm>(state.range(0));
  OfflineLearner learner(d, c);
  for (auto _ : state) learner.Step();
  state.SetLabel(OfflineAlgorithmName(c.algorithm));
  state.counters["steps/s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TrainStep)
    ->DenseRange(0, 4)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

// CQL's step against its penalty sample count (--cql-actions): the policy
// and uniform actions per state multiply the critics' rows. After the
// policy's warm-up (8 000 of the default 10 000 steps): a benchmark's few
// hundred steps would otherwise all be warm-up, as BM_TrainStep/3's are.
void BM_CqlStep(benchmark::State& state) {
  static const OfflineDataset d = RandomDataset(20000);
  OfflineLearnerConfig c;
  c.algorithm = OfflineAlgorithm::kCql;
  c.cql.sampled_actions = static_cast<int>(state.range(0));
  c.cql.policy_warmup = 0;
  OfflineLearner learner(d, c);
  for (auto _ : state) learner.Step();
  state.counters["steps/s"] =
      benchmark::Counter(state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_CqlStep)
    ->Arg(1)
    ->Arg(2)
    ->Arg(4)
    ->Arg(10)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0)
    ->UseRealTime();

}  // namespace
}  // namespace d2tsc
