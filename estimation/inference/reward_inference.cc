#include "estimation/inference/reward_inference.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>
#include <thread>

#include "estimation/inference/ceres_fit.h"
#include "estimation/inference/fit_input_dump.h"
#include "estimation/inference/parallel_for.h"
#include "estimation/io/input_error.h"
#include "estimation/model/shockwave.h"

namespace d2tsc {

const char* QueueModelName(QueueModelKind model) {
  return model == QueueModelKind::kNewell ? "newell" : "paper";
}

QueueModelKind ParseQueueModel(const std::string& name) {
  if (name == "newell") return QueueModelKind::kNewell;
  if (name == "paper") return QueueModelKind::kPaper;
  throw OptionError("model", "must be newell or paper (got '" + name + "')");
}

void RewardInferenceOptions::Validate() const {
  fit.Validate();
  kernel_fit.Validate();
  priors.Validate();
  if (model == QueueModelKind::kNewell && fit.sampler.paper)
    throw OptionError("paper", "the paper's sampler needs --model paper");
  gp.Validate();
  if (threads < 0) throw OptionError("threads", "must be >= 0 (0 = all)");
  ceres.Validate();
  rewards.Validate();
  if (batch_lane_cycles < 1)
    throw OptionError("batch_lane_cycles", "must be at least 1");
  if (!fit_input_dump.empty() &&
      (model != QueueModelKind::kNewell || method == FitMethod::kCeres))
    throw OptionError("fit_input_dump",
                      "dumps the MH fits of the newell model: needs --model "
                      "newell and --method mh or both");
}

std::string RewardInferenceSummary::ToString() const {
  std::ostringstream s;
  s << "lane-cycles " << lane_cycles << " = fitted " << fitted;
  for (const auto& [k, v] : not_fitted) s << " + " << k << " " << v;
  s << "; flagged:";
  if (flagged.empty()) s << " none";
  for (const auto& [k, v] : flagged) s << " " << k << " " << v;
  s << "; chains run on after failed diagnostics " << rerun
    << "; non-finite likelihoods " << nonfinite_evaluations << "; intervals "
    << intervals << "; GP patterns " << gp_patterns << "; " << seconds << " s";
  return s.str();
}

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
  if (o.model == QueueModelKind::kNewell) {
    // Lanes in parallel, each lane's cycles in order (the residual queue is
    // carried forward). BuildLaneCycles emits each lane's cycles in time
    // order, lane after lane.
    std::vector<std::vector<int>> lanes(x.lanes.size());
    for (int i = 0; i < n; ++i) lanes[cycles[i].lane].push_back(i);
    NewellFitMethod method;
    method.mh = o.method != FitMethod::kCeres;
    method.ceres = o.method != FitMethod::kMh;
    method.ceres_options = o.ceres;
    std::vector<GpKernelFitResult> kernels(x.lanes.size());
    if (o.learn_kernel) {
      // First pass: the Ceres MAP under the start kernel; its residuals
      // give each lane's kernel.
      NewellFitMethod first = method;
      first.mh = false;
      first.ceres = true;
      ParallelFor(static_cast<int>(lanes.size()), threads, [&](int l) {
        if (lanes[l].empty()) return;
        FitNewellLane(cycles, lanes[l], x.lanes[l], factors, o.fit, o.priors,
                      first, o.seed, &result.estimates);
        std::vector<std::vector<double>> times, residuals;
        NewellLaneResiduals(cycles, lanes[l], x.lanes[l], o.priors,
                            result.estimates, &times, &residuals);
        kernels[l] = FitGpKernel(times, residuals, o.gp, o.kernel_fit);
      });
    }
    // Factor each lane's patterns under its kernel before fitting in
    // parallel (the caches are read-only there).
    std::vector<std::unique_ptr<GpFactorCache>> lane_caches(x.lanes.size());
    for (size_t l = 0; l < lanes.size(); ++l) {
      if (lanes[l].empty()) continue;
      if (!o.learn_kernel) kernels[l].kernel = o.gp;
      result.kernels.push_back({static_cast<int>(l), kernels[l]});
      lane_caches[l] = std::make_unique<GpFactorCache>(kernels[l].kernel);
      for (int i : lanes[l])
        if (factors[i] != nullptr)
          factors[i] = &lane_caches[l]->Get(cycles[i].t_s);
    }
    FitInputDump dump;
    if (!o.fit_input_dump.empty() && method.mh) method.dump = &dump;
    ParallelFor(static_cast<int>(lanes.size()), threads, [&](int l) {
      if (lanes[l].empty()) return;
      FitNewellLane(cycles, lanes[l], x.lanes[l], factors, o.fit, o.priors,
                    method, o.seed, &result.estimates);
    });
    if (method.dump) dump.Write(o.fit_input_dump);
    if (progress) progress(n, n);
    for (const auto& c : lane_caches)
      if (c) result.summary.gp_patterns += c->patterns();
  }
  const int chains = o.fit.sampler.chains;
  const bool run_mh =
      o.model == QueueModelKind::kPaper && o.method != FitMethod::kCeres;
  const bool run_ceres = o.method != FitMethod::kMh;
  for (int begin = 0; o.model == QueueModelKind::kPaper && begin < n;
       begin += o.batch_lane_cycles) {
    const int end = std::min(n, begin + o.batch_lane_cycles);
    std::vector<CeresFitResult> optimum(end - begin);
    if (run_ceres)
      ParallelFor(end - begin, threads, [&](int k) {
        const int i = begin + k;
        if (factors[i] == nullptr) return;
        optimum[k] = FitLaneCycleCeres(cycles[i], x.lanes[cycles[i].lane],
                                       *factors[i], o.fit.bounds, o.ceres);
      });
    std::vector<std::vector<ChainOutput>> outputs(end - begin);
    if (run_mh) {
      for (auto& v : outputs) v.resize(chains);
      ParallelFor((end - begin) * chains, threads, [&](int task) {
        const int i = begin + task / chains, c = task % chains;
        if (factors[i] == nullptr) return;
        // `both` starts the chains near the Ceres optimum.
        Point3 center;
        const CeresFitResult& opt = optimum[i - begin];
        if (run_ceres && opt.usable)
          center = Point3(opt.theta.v_n, opt.theta.v_s, opt.theta.xi0);
        outputs[i - begin][c] = RunLaneCycleChain(
            cycles[i], x.lanes[cycles[i].lane], *factors[i], o.fit, o.seed, c,
            run_ceres && opt.usable ? &center : nullptr);
      });
    }
    ParallelFor(end - begin, threads, [&](int k) {
      const int i = begin + k;
      const Lane& lane = x.lanes[cycles[i].lane];
      LaneCycleEstimate& e = result.estimates[i];
      e = run_mh ? SummarizeLaneCycle(cycles[i], lane, outputs[k], o.fit)
                 : CeresPointEstimate(
                       cycles[i], lane, optimum[k], o.fit,
                       [&](const Point3& x) {
                         const QueueDelay qd = ShockwaveQueueDelay(
                             {x[0], x[1], x[2]}, cycles[i].red_s,
                             cycles[i].cycle_s(), lane);
                         return DrawQuantities{qd.max_queue_m, qd.delay_veh_s,
                                               0.0, 0.0, qd.oversaturated};
                       },
                       false);
      if (run_ceres && e.status == FitStatus::kOk)
        AttachCeresFit(optimum[k], &e);
    });
    if (progress) progress(end, n);
  }
  RewardOptions reward_options = o.rewards;
  reward_options.seed = o.seed;
  result.rewards = ComputeRewards(cycles, result.estimates, reward_options);

  RewardInferenceSummary& s = result.summary;
  s.lane_cycles = n;
  for (const LaneCycleEstimate& e : result.estimates) {
    if (e.status == FitStatus::kOk) {
      ++s.fitted;
    } else {
      ++s.not_fitted[FitStatusName(e.status)];
    }
    s.nonfinite_evaluations += e.nonfinite;
    for (int b = 0; b < 11; ++b)
      if (e.flags & (1u << b)) ++s.flagged[FlagNames(1u << b)];
    s.rerun += e.sampler_attempts > 1;
  }
  if (o.model == QueueModelKind::kPaper) s.gp_patterns = cache.patterns();
  s.intervals = static_cast<int>(result.rewards.size());
  s.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
          .count();
  return result;
}

}  // namespace d2tsc
