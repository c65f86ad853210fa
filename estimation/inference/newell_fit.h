// NewellFit: the default fit of the Newell model (model/newell_model.h).
// Lane by lane, cycle after cycle in time order, MH chains sample
// theta = (v_n, v_s, r_0) of one lane-cycle under
//  - the GP likelihood of the cycle's 5-s counts (DESIGN.md §6);
//  - a Gaussian likelihood of the cycle's departures D(T_c) around its
//    split cycle flow (the split is approximate, so it gets a spread);
//  - priors that carry the lane's previous cycle forward: its posterior
//    residual queue at the cycle's end is this cycle's prior on r_0 (with
//    process noise); the prior on v_n is centred on the lane's demand,
//    from its departures where the queue cleared (LaneDemand).
// The carried queue is what lets a queue longer than the camera range be
// estimated: while the range is jammed the counts only bound r_0 from
// below, and conservation (r_0 of the next cycle = A(T_c) - D(T_c)) with
// the observed departures supplies the rest.
//
// Lanes are independent, so they run in parallel; each lane's cycles run in
// order, and every chain's stream derives from (seed, lane, cycle start,
// chain), so results do not depend on the thread count.
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_FIT_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_FIT_H_

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/inference/ceres_fit.h"
#include "estimation/inference/lane_cycle_fit.h"
#include "estimation/inference/newell_ceres_fit.h"
#include "estimation/inference/newell_cycle_density.h"
#include "estimation/inference/newell_options.h"
#include "estimation/inference/newell_quantities.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc {

class FitInputDump;  // fit_input_dump.h

// How FitNewellLane fits each lane-cycle: MH chains, the Ceres MAP alone (a
// fast point estimate), or both (the chains start near the MAP, and
// lane-cycles where the two disagree are flagged).
struct NewellFitMethod {
  bool mh = true;
  bool ceres = false;
  CeresFitOptions ceres_options;
  // MH chains propose from the Laplace approximation at the Ceres MAP
  // (RunLaplaceChain) instead of adapting a random walk; the adaptive
  // chains remain where the MAP has no covariance.
  bool laplace = true;
  // When set, every MH fit's inputs are added to it (thread safe).
  FitInputDump* dump = nullptr;
};

// The lane's arrival rate at each of its lane-cycles `ids` (time order),
// from its own departures: the split cycle flows of cycles that cleared
// (their last count below demand_saturated_share x N_cap), averaged over
// demand_window_s around the cycle, and interpolated in time across
// stretches where every cycle was saturated. It is what a jam's arrivals
// are assumed to be, since the counts there cannot see them.
std::vector<double> LaneDemand(const std::vector<LaneCycle>& cycles,
                               const std::vector<int>& ids, const Lane& lane,
                               const NewellOptions& options);

// The count residuals x^n - xi(theta) of the lane-cycles `ids` of one lane
// at the estimates' posterior means (with the previous estimate's
// departures in each cycle's geometry), for learning the lane's GP kernel.
// Lane-cycles not fitted are left out.
void NewellLaneResiduals(const std::vector<LaneCycle>& cycles,
                         const std::vector<int>& ids, const Lane& lane,
                         const NewellOptions& options,
                         const std::vector<LaneCycleEstimate>& estimates,
                         std::vector<std::vector<double>>* times,
                         std::vector<std::vector<double>>* residuals);

// One lane-cycle's fit given what the previous one passes it, as
// FitNewellLane runs it: the Ceres MAP, MH chains from its Laplace
// approximation and the copula, and while R-hat or ESS fail, the chains run
// on (SamplerOptions::copula_retries). Chains seed from (run_seed, lane,
// cycle start, chain); `chains` receives the last attempt's. Without a GP
// factor the lane-cycle is not fitted.
LaneCycleEstimate FitNewellLaneCycle(
    const LaneCycle& c, const Lane& lane, const NewellLane& newell_lane,
    const GpFactor* factor, const LaneCycleFitOptions& options,
    const NewellOptions& priors, const NewellFitMethod& method, const Box& box,
    const CarriedState& carried, std::uint64_t run_seed,
    std::vector<ChainOutput>* chains);

// Fits the lane-cycles `ids` of one lane (indices into `cycles`, in time
// order) and writes their estimates. A forward pass carries each cycle's
// residual queue into the next. Where the range was jammed at the red's
// start (the counts bound r_0 only from below) the forward residual drifts
// with the arrival rate the priors assume; a backward pass pins it between
// the last and the next cycle whose r_0 the counts saw: the mismatch at the
// next one is spread over the run's arrivals in proportion to their
// posterior variance (the Kalman smoother's allocation), and the unseen
// cycles are fitted again with priors around the smoothed r_0 and v_n.
// `factors[i]` is the GP factor of cycles[i], null where the lane-cycle is not
// fitted.
void FitNewellLane(const std::vector<LaneCycle>& cycles,
                   const std::vector<int>& ids, const Lane& lane,
                   const std::vector<const GpFactor*>& factors,
                   const LaneCycleFitOptions& options,
                   const NewellOptions& priors, const NewellFitMethod& method,
                   std::uint64_t run_seed,
                   std::vector<LaneCycleEstimate>* estimates);

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_FIT_H_
