#include "estimation/reward_inference.h"

#include <atomic>
#include <chrono>
#include <sstream>
#include <thread>

#include "estimation/input_error.h"

namespace d2tsc {

void RewardInferenceOptions::Validate() const {
  fit.Validate();
  gp.Validate();
  if (threads < 0) throw OptionError("threads", "must be >= 0 (0 = all)");
  if (batch_lane_cycles < 1)
    throw OptionError("batch_lane_cycles", "must be at least 1");
}

std::string RewardInferenceSummary::ToString() const {
  std::ostringstream s;
  s << "lane-cycles " << lane_cycles << " = fitted " << fitted;
  for (const auto& [k, v] : not_fitted) s << " + " << k << " " << v;
  s << "; flagged:";
  if (flagged.empty()) s << " none";
  for (const auto& [k, v] : flagged) s << " " << k << " " << v;
  s << "; non-finite likelihoods " << nonfinite_evaluations << "; intervals "
    << intervals << "; GP patterns " << gp_patterns << "; " << seconds << " s";
  return s.str();
}

namespace {

// Runs fn(i) for i in [0, n) on `threads` workers.
template <typename Fn>
void ParallelFor(int n, int threads, Fn fn) {
  std::atomic<int> next{0};
  auto work = [&] {
    for (int i = next++; i < n; i = next++) fn(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

}  // namespace

RewardInferenceResult InferRewards(
    const Intersection& x, const std::vector<LaneCycle>& cycles,
    const RewardInferenceOptions& o,
    const std::function<void(int, int)>& progress) {
  o.Validate();
  const auto t0 = std::chrono::steady_clock::now();
  RewardInferenceResult result;
  const int n = static_cast<int>(cycles.size());
  result.estimates.resize(n);
  const int threads = o.threads > 0
                          ? o.threads
                          : std::max(1u, std::thread::hardware_concurrency());
  // Factor every timestamp pattern up front; workers only read the cache.
  GpFactorCache cache(o.gp);
  std::vector<const GpFactor*> factors(n, nullptr);
  for (int i = 0; i < n; ++i)
    if (PrecheckLaneCycle(cycles[i], o.fit) == FitStatus::kOk)
      factors[i] = &cache.Get(cycles[i].t_s);
  const int chains = o.fit.sampler.chains;
  for (int begin = 0; begin < n; begin += o.batch_lane_cycles) {
    const int end = std::min(n, begin + o.batch_lane_cycles);
    std::vector<std::vector<ChainOutput>> outputs(end - begin);
    for (auto& v : outputs) v.resize(chains);
    ParallelFor((end - begin) * chains, threads, [&](int task) {
      const int i = begin + task / chains, c = task % chains;
      if (factors[i] == nullptr) return;
      outputs[i - begin][c] = RunLaneCycleChain(
          cycles[i], x.lanes[cycles[i].lane], *factors[i], o.fit, o.seed, c);
    });
    ParallelFor(end - begin, threads, [&](int k) {
      const int i = begin + k;
      result.estimates[i] = SummarizeLaneCycle(
          cycles[i], x.lanes[cycles[i].lane], outputs[k], o.fit);
    });
    if (progress) progress(end, n);
  }
  result.rewards = ComputeRewards(cycles, result.estimates);

  RewardInferenceSummary& s = result.summary;
  s.lane_cycles = n;
  for (const LaneCycleEstimate& e : result.estimates) {
    if (e.status == FitStatus::kOk) {
      ++s.fitted;
    } else {
      ++s.not_fitted[FitStatusName(e.status)];
    }
    s.nonfinite_evaluations += e.nonfinite;
    for (int b = 0; b < 8; ++b)
      if (e.flags & (1u << b)) ++s.flagged[FlagNames(1u << b)];
  }
  s.gp_patterns = cache.patterns();
  s.intervals = static_cast<int>(result.rewards.size());
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  return result;
}

}  // namespace d2tsc
