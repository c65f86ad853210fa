// LaneCycleFit: fits theta = (v_n, v_s, xi_0) of one lane-cycle by
// Metropolis-Hastings under the GP likelihood with a uniform prior on a box,
// then propagates every draw through the shockwave geometry to the max queue
// and the delay, and summarises draws and convergence (DESIGN.md §6-9).
// Chains and summary are separate steps so that a batch runner can spread the
// chains of one lane-cycle over threads.
#ifndef D2TSC_ESTIMATION_INFERENCE_LANE_CYCLE_FIT_H_
#define D2TSC_ESTIMATION_INFERENCE_LANE_CYCLE_FIT_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/mcmc_diagnostics.h"
#include "estimation/inference/mh_sampler.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/queue_model.h"
#include "estimation/uncertainty/interval_calibration.h"

namespace d2tsc {

// Uniform prior box of theta; xi_0 runs over [0, N_cap] of the lane.
struct ParameterBounds {
  double v_n_max_veh_s = 0.6;  // arrival rate upper bound (2160 veh/h)
  double v_s_min_veh_s = 0.1;  // saturation flow lower bound (360 veh/h)
  double v_s_max_veh_s = 1.0;  // saturation flow upper bound (3600 veh/h)
  void Validate() const;
};

struct LaneCycleFitOptions {
  SamplerOptions sampler;
  ParameterBounds bounds;
  // Lane-cycles with fewer count samples are not fitted (status
  // too_few_samples).
  int min_samples = 6;
  // Flag when the largest R-hat of (v_n, v_s, xi_0, delay) exceeds this
  // (Stan's 1.01).
  double rhat_threshold = 1.01;
  // Flag when the smallest bulk or tail ESS is below this (Stan: 100 per
  // chain).
  double min_ess = 400.0;
  // Posterior delay draws kept per lane-cycle for interval reward intervals.
  int reward_draws = 200;
  // Flag at_storage when the median max queue is within this of the lane's
  // storage length, m (the ground truth's lane-end margin).
  double storage_margin_m = 20.0;
  // Flag nearly_cleared when the estimate calls the cycle oversaturated but
  // the median queue left at its end is under this many vehicles. The
  // interval calibration's classes rest on it: change it and refit.
  double nearly_cleared_veh = 12.0;
  void Validate() const;  // throws OptionError naming the field
};

enum class FitStatus { kOk, kTooFewSamples, kIncompleteFlow, kInitFailed };
const char* FitStatusName(FitStatus status);

// Flags on a lane-cycle estimate (bit mask).
enum LaneCycleFlag : unsigned {
  kFlagOversaturated = 1u << 0,  // most draws: queue not cleared by cycle end
  kFlagBeyondRange = 1u << 1,    // median max queue beyond the detection range
  kFlagRhat = 1u << 2,           // R-hat above the threshold
  kFlagLowEss = 1u << 3,         // bulk or tail ESS below the threshold
  kFlagCountGap = 1u << 4,       // a gap in the 5-s counts inside the cycle
  kFlagFlowFallback = 1u << 5,   // cycle flow split by time shares
  kFlagNonFinite = 1u << 6,      // some likelihood evaluations were NaN
  kFlagFewAccepted = 1u << 7,    // paper mode: under 4 accepted samples kept
  kFlagMethodsDisagree = 1u << 8,    // MH mean and Ceres optimum > 1 sd apart
  kFlagCeresFailed = 1u << 9,        // Ceres found no usable solution
  kFlagProposalFallback = 1u << 10,  // no copula proposal could be fitted
  // Median max queue within storage_margin_m of the lane's storage: the
  // queue fills the link (spillback); what lies past it the counts cannot
  // see, so queue and delay are lower bounds.
  kFlagAtStorage = 1u << 11,
  // Median max queue at least twice the detection range: the counts saw
  // its front only; its length rests on conservation with the departures.
  kFlagLongQueue = 1u << 12,
  // Oversaturated, but the median queue left at the cycle's end is under
  // nearly_cleared_veh: past the range such a cycle has often cleared in
  // truth, and its delay errs far less than a jam's.
  kFlagNearlyCleared = 1u << 13,
};
std::string FlagNames(unsigned flags);
// The bit mask of FlagNames' text (names separated by ';'); names it does
// not know are ignored.
unsigned FlagsFromNames(const std::string& names);

struct LaneCycleEstimate {
  FitStatus status = FitStatus::kOk;
  PosteriorSummary v_n, v_s, xi0, max_queue_m, delay_veh_s;
  // Diagnostics of v_n, v_s, xi_0 and delay, in that order.
  ConvergenceDiagnostics diagnostics[4];
  double rhat_max = 0.0;
  double ess_min = 0.0;  // smallest of bulk and tail ESS over the four
  double acceptance = 0.0;
  // Times the chains were run: 1, or more where the diagnostics failed and
  // the chains ran on (SamplerOptions::copula_retries).
  int sampler_attempts = 1;
  // Only theta's failed diagnostics are filled in (SummarizeChains'
  // `provisional`): an attempt the chains run on from.
  bool provisional = false;
  long nonfinite = 0;
  double oversaturated_share = 0.0;
  double beyond_range_share = 0.0;
  int draws = 0;
  // Newell model: the residual queue left at the cycle's end (the next
  // cycle's r_0), and the share of draws in which the queue cleared.
  PosteriorSummary end_residual_veh;
  // D(T_c), the model's cycle flow: its mean and sd (the sampled fits
  // leave its quantiles NaN; the next cycle takes the mean alone).
  PosteriorSummary departures_veh;
  double cleared_share = 1.0;
  unsigned flags = 0;
  // Predictive quantiles with the model's error (estimation/uncertainty),
  // beside the posterior summaries; invalid without a calibration.
  PredictiveQuantiles max_queue_predictive, delay_predictive;
  std::vector<double> delay_draws;  // reward_draws thinned draws
  // The smoothed Ceres fit, when the method ran it.
  bool has_ceres = false;
  Theta ceres_theta;
  double ceres_cost = 0.0;
  std::string ceres_termination;
  int ceres_iterations = 0;
};

// A lane-cycle's sample times and counts with a 0/1 mask, zero-padded to
// the GP factor's padded size so that the model and residual loops run on
// whole vector registers, and a residual buffer of that size.
struct PaddedSamples {
  PaddedSamples(const LaneCycle& cycle, const GpFactor& factor);
  // r <- mask (y - r): the residual of model counts written into r, zero
  // in the padding.
  void Residual(double* r) const;
  std::vector<double> t, y, mask;
  mutable std::vector<double> residual;
};

// The GP log-likelihood of a lane-cycle's counts as a function of theta
// (-infinity where v_n >= v_s). Holds scratch space: one instance per thread.
class CycleLikelihood : public LogDensity {
 public:
  CycleLikelihood(const LaneCycle& cycle, const Lane& lane,
                  const GpFactor& factor);
  double operator()(const Point3& x) const override;
  const CycleGeometry& geometry() const { return geometry_; }

 private:
  const GpFactor& factor_;
  CycleGeometry geometry_;
  PaddedSamples samples_;
};

Box ThetaBox(const Lane& lane, const ParameterBounds& bounds);

// Seed of one chain: a pure function of the run seed, lane, cycle start and
// chain number.
std::uint64_t ChainSeed(std::uint64_t run_seed, int lane, double start_s,
                        int chain);

// Status before fitting (ok when the lane-cycle can be fitted).
FitStatus PrecheckLaneCycle(const LaneCycle& cycle,
                            const LaneCycleFitOptions& options);

// The flags an estimate's queue length earns: oversaturated (given), and
// from the median max queue beyond_range, long_queue and at_storage, and
// nearly_cleared from the median end residual (NaN where the model carries
// none). One rule for the sampled and the Ceres estimates, so that both
// get the same interval calibration classes.
unsigned QueueFlags(const Lane& lane, const LaneCycleFitOptions& options,
                    bool oversaturated, double max_queue_m,
                    double end_residual_veh);

// With `center`, the chain starts near it (a Gaussian jitter of 5% of the
// box width, from the chain's own stream) instead of uniformly in the box.
ChainOutput RunLaneCycleChain(const LaneCycle& cycle, const Lane& lane,
                              const GpFactor& factor,
                              const LaneCycleFitOptions& options,
                              std::uint64_t run_seed, int chain,
                              const Point3* center = nullptr);

LaneCycleEstimate SummarizeLaneCycle(const LaneCycle& cycle, const Lane& lane,
                                     const std::vector<ChainOutput>& chains,
                                     const LaneCycleFitOptions& options);

// What a queuing model derives from one draw of theta.
struct DrawQuantities {
  double max_queue_m = 0.0;
  double delay_veh_s = 0.0;
  double end_residual_veh = 0.0;  // queue left at the cycle's end, veh
  double departures_veh = 0.0;    // vehicles discharged in the cycle
  bool oversaturated = false;
};
using DrawQuantityFn = std::function<DrawQuantities(const Point3&)>;
// The quantities of many draws: out[i] of x[i], i < count (a model that
// computes them in SIMD lanes, NewellQuantities::Batch).
using DrawQuantityBatchFn =
    std::function<void(const Point3* x, int count, DrawQuantities* out)>;

// Posterior summaries and diagnostics of every kept draw of MH chains (not
// the paper's sampler), with queue and delay from `quantities`: the model
// runs once per run of repeated states. `carries_residual`: the model
// gives a residual queue and departures worth summarising (the Newell
// model's; the paper's gives none).
LaneCycleEstimate SummarizeChains(const LaneCycle& cycle, const Lane& lane,
                                  const std::vector<ChainOutput>& chains,
                                  const LaneCycleFitOptions& options,
                                  const DrawQuantityFn& quantities,
                                  bool carries_residual);
// The same, the quantities of all distinct draws computed in one batch.
// `provisional`: a caller that will run the chains on when the diagnostics
// fail needs only to know that they do. If theta's own diagnostics (r_0,
// v_n, v_s, in that order) fail, the estimate returned carries the flags of
// the first that fails and nothing after it is computed (`e.provisional`
// set); otherwise it is the full one.
LaneCycleEstimate SummarizeChains(const LaneCycle& cycle, const Lane& lane,
                                  const std::vector<ChainOutput>& chains,
                                  const LaneCycleFitOptions& options,
                                  const DrawQuantityBatchFn& quantities,
                                  bool carries_residual,
                                  bool provisional = false);

// Precheck, all chains in turn, and summary.
LaneCycleEstimate FitLaneCycle(const LaneCycle& cycle, const Lane& lane,
                               const GpFactor& factor,
                               const LaneCycleFitOptions& options,
                               std::uint64_t run_seed);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_LANE_CYCLE_FIT_H_
