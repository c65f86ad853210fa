// RewardInference: the batch labeller. Fits every lane-cycle of a detector
// log with parallel MH chains, summarises queue and delay, and computes the
// reward per flow interval. Work is spread over threads chain by chain; every
// chain's seed depends only on (run seed, lane, cycle start, chain), and each
// result goes to its own slot, so output is identical for any thread count.
#ifndef D2TSC_ESTIMATION_INFERENCE_REWARD_INFERENCE_H_
#define D2TSC_ESTIMATION_INFERENCE_REWARD_INFERENCE_H_

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/ceres_fit.h"
#include "estimation/inference/gp_kernel_fit.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/newell_fit.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/rewards/reward.h"

namespace d2tsc {

// mh: parallel MH chains (credible intervals, diagnostics); ceres: the
// smoothed fit alone, a fast point estimate; both: chains started at the
// Ceres optimum, and lane-cycles where the two disagree flagged.
enum class FitMethod { kMh, kCeres, kBoth };

// newell (default): the Newell model with moving vehicles and residual
// queues carried from cycle to cycle (inference/newell_fit.h); paper: the
// paper's single-cycle model, each lane-cycle on its own.
enum class QueueModelKind { kNewell, kPaper };
const char* QueueModelName(QueueModelKind model);
// "newell" / "paper"; throws OptionError("model") on anything else.
QueueModelKind ParseQueueModel(const std::string& name);

struct RewardInferenceOptions {
  QueueModelKind model = QueueModelKind::kNewell;
  FitMethod method = FitMethod::kMh;
  NewellOptions priors;  // used by the newell model
  // Newell model: learn each lane's GP kernel (gp as the start) from the
  // residuals of a first Ceres pass, then fit with it (gp_kernel_fit.h).
  bool learn_kernel = true;
  GpKernelFitOptions kernel_fit;
  CeresFitOptions ceres;  // used by ceres and both
  LaneCycleFitOptions fit;
  GpKernelOptions gp;
  // How the 5-min rewards add up their lane-cycles' draws (its seed is
  // replaced by the run seed).
  RewardOptions rewards;
  // Run seed; all randomness flows from it.
  std::uint64_t seed = 1;
  // Worker threads; 0 = all hardware threads.
  int threads = 0;
  // Lane-cycles fitted per batch: bounds the memory held by chain draws.
  int batch_lane_cycles = 128;
  // Newell model with MH: where to write every lane-cycle fit's inputs as
  // JSON lines (fit_input_dump.h), for the peer implementation of the
  // sampler; empty for none.
  std::string fit_input_dump;
  void Validate() const;  // throws OptionError naming the field
};

struct RewardInferenceSummary {
  int lane_cycles = 0;
  int fitted = 0;
  std::map<std::string, int> not_fitted;  // by status
  std::map<std::string, int> flagged;     // by flag
  long nonfinite_evaluations = 0;
  // Lane-cycles whose chains ran on because R-hat or ESS failed at first.
  int rerun = 0;
  int gp_patterns = 0;  // distinct timestamp patterns factored
  int intervals = 0;
  double seconds = 0.0;
  std::string ToString() const;
};

// The GP kernel a lane was fitted with.
struct LaneKernel {
  int lane = 0;           // index into Intersection::lanes
  GpKernelFitResult fit;  // fit.kernel is the kernel used
};

struct RewardInferenceResult {
  std::vector<LaneCycleEstimate> estimates;  // parallel to the lane-cycles
  std::vector<LaneKernel> kernels;  // Newell model: lanes with lane-cycles
  std::vector<IntervalReward> rewards;
  RewardInferenceSummary summary;
};

// `progress(done, total)` is called from the calling thread as lane-cycles
// complete (may be empty).
RewardInferenceResult InferRewards(
    const Intersection& intersection, const std::vector<LaneCycle>& cycles,
    const RewardInferenceOptions& options,
    const std::function<void(int, int)>& progress = {});

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_REWARD_INFERENCE_H_
