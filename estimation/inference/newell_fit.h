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
#include "estimation/inference/newell_density_batch.h"
#include "estimation/inference/newell_quantities_batch.h"
#include "estimation/io/intersection.h"
#include "estimation/model/gp_likelihood.h"
#include "estimation/model/newell_model.h"

namespace d2tsc {

class FitInputDump;  // fit_input_dump.h

struct NewellOptions {
  // Queue and delay of the arrivals that happened rather than of the fitted
  // rate alone: the smooth part of the count residual (GP posterior mean)
  // corrects the model's vertical queue where the range is not jammed.
  bool correct_to_counts = true;
  // Halt time of the queue definition (model/newell_model.h), s.
  double halt_time_s = 3.0;
  // Spread of the model's departures around the split cycle flow:
  // sd = sqrt(flow_sd_veh^2 + (flow_sd_share x flow)^2).
  double flow_sd_veh = 1.0;
  double flow_sd_share = 0.1;
  // Prior on v_n: log-normal with the lane's demand at the cycle (see
  // LaneDemand) as its mean, and log-sd sqrt(demand_log_sd^2 + 1 / (demand
  // T_c)): the demand's own error and the Poisson spread of the arrivals.
  double demand_log_sd = 0.3;
  // The demand is the mean departure rate of the lane's cycles within this
  // window of the cycle (triangular weights), s.
  double demand_window_s = 900.0;
  // Cycles whose last count (at the green's end) reaches this share of
  // N_cap may not have discharged their arrivals: left out of the demand.
  // (0.9 with --flow-split green measured better in jams on the SUMO days
  // and worse on model-generated ones: ACCURACY.md.)
  double demand_saturated_share = 0.5;
  // Weight of a uniform component of the v_n prior over the box, so that
  // no arrival rate is ruled out by the priors alone.
  double arrival_uniform_weight = 0.02;
  // Prior on v_s: normal, veh/s (HCM's base saturation flow is 1900 pc/h
  // per lane, 0.53 veh/s; prevailing values are lower).
  double saturation_mean_veh_s = 0.45;
  double saturation_sd_veh_s = 0.15;
  // Process noise added to the carried residual queue: sd = sqrt(
  // carried_sd^2 + residual_noise_veh^2 + (residual_noise_share x mean)^2).
  double residual_noise_veh = 1.0;
  double residual_noise_share = 0.1;
  // Scale of the half-normal spike at r_0 = 0 (a cleared queue), veh. A
  // cleared queue is 0; the counts cannot tell 0 from half a vehicle, so
  // the spike's mean (0.8 x the scale) stays in every cleared cycle's
  // posterior: at 0.5 it added about 15 veh s of delay to each (training
  // days and model-generated days alike). Narrower spikes need the
  // stretch below for the chains to follow them (ACCURACY.md, "A narrower
  // cleared-queue spike").
  double residual_zero_scale_veh = 0.07;
  // The copula chains move along r_0 in a coordinate that widens [0,
  // r0_stretch_knee_veh) by 1 / r0_stretch_slope (r0_stretch.h), so they
  // cross between a narrow cleared spike and the carried mode (1: r_0
  // itself).
  double r0_stretch_slope = 0.25;
  double r0_stretch_knee_veh = 0.25;
  // On a cycle whose Ceres MAP clears, the copula chains move along v_n +
  // r_0 / T_c (the rate of its departures D(T_c) = v_n T_c + r_0, which the
  // split flow pins) instead of v_n: a queue left by the previous cycle
  // (r_0's carried mode beside its cleared spike) then comes with fewer
  // arrivals at the same v_n + r_0 / T_c, so the proposals cross between
  // the two on a line, not a diagonal. Only where the cycle flow is at
  // least shear_min_flow_sds of its sd: with a vehicle or two the
  // departures pin nothing and v_n sits at its bound of 0 (BENCHMARKS.md,
  // "Chains along the departures").
  bool shear_to_departures = true;
  double shear_min_flow_sds = 2.0;
  // Backward pass: log-sd of the smoothed v_n prior, and the share of a
  // cycle's arrivals taken as their sd where the fit has no posterior sd
  // (the Ceres point estimate).
  double smoothed_arrival_log_sd = 0.2;
  double smoothed_arrival_share = 0.3;
  // Without a storage length the box of r_0 reaches this queue length, m.
  double default_storage_m = 1000.0;
  void Validate() const;  // throws OptionError naming the field
};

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

// What one lane-cycle's posterior passes to the next.
struct CarriedState {
  bool valid = false;
  double end_s = 0.0;            // the cycle's end (the next one's start)
  double zero_share = 0.5;       // P(the queue cleared)
  double residual_mean_veh = 0;  // of the residual where it did not clear
  double residual_sd_veh = 0;
  double departures_veh = 0.0;  // posterior mean D(T_c)
  // The lane's demand at this cycle, veh/s (LaneDemand); not carried, but
  // given to each cycle with the carried state.
  double demand_veh_s = 0.0;
  // Set by the backward pass over a queue the range could not see: the
  // priors of r_0 and v_n are then normals around the smoothed values
  // instead of the forward ones.
  bool smoothed = false;
  double smoothed_r0_veh = 0.0, smoothed_r0_sd_veh = 1.0;
  double smoothed_v_n = 0.0;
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

// Box of theta for the Newell model on this lane.
Box NewellBox(const Lane& lane, const ParameterBounds& bounds,
              const NewellOptions& priors);

// The unnormalised log posterior of one lane-cycle. Holds scratch space: one
// instance per thread.
class NewellCycleDensity : public LogDensity {
 public:
  NewellCycleDensity(const LaneCycle& cycle, const Lane& lane,
                     const GpFactor& factor, const NewellOptions& priors,
                     const Box& box, const CarriedState& carried);
  double operator()(const Point3& x) const override;
  // The same density in SIMD lanes (newell_density_batch.h), to rounding.
  void EvaluateBatch(const double* x0, const double* x1, const double* x2,
                     int count, double* out) const override;
  // The priors: the forward ones, or around the smoothed values where the
  // carried state is smoothed.
  double LogPrior(const Point3& x) const;
  // Gaussian stand-ins of the priors (and the departures' target), for the
  // Ceres MAP.
  NewellMapPrior MapPrior() const;

  // A weighted normal density's log, constants folded in.
  struct Gauss {
    double log_c = -INFINITY, mean = 0.0, inv_2var = 0.0;
    static Gauss Of(double log_weight, double mean, double sd);
    double operator()(double x) const {
      return log_c - (x - mean) * (x - mean) * inv_2var;
    }
  };
  // The prior's mixture components (an absent one has log_c -infinity).
  struct PriorTerms {
    Gauss log_arrival;  // of log v_n
    double arrival_uniform = -INFINITY;
    Gauss saturation;
    Gauss spike, residual;  // r_0: cleared, carried
    double residual_uniform = -INFINITY;
  };
  // What the density is made of, for FitInputDump.
  const PriorTerms& prior_terms() const { return prior_; }
  double flow_veh() const { return flow_veh_; }
  double flow_sd_veh() const { return flow_sd_veh_; }

 private:
  const GpFactor& factor_;
  NewellLane lane_;
  NewellCycle cycle_;
  NewellOptions priors_;
  Box box_;
  CarriedState carried_;
  double flow_veh_ = 0.0, flow_sd_veh_ = 1.0, flow_log_sd_ = 0.0;
  double demand_veh_s_ = 0.0, demand_log_sd_ = 1.0;
  double residual_sd_ = 1.0;
  void PreparePrior();
  void PrepareBatch();
  PriorTerms prior_;
  PaddedSamples samples_;
  NewellDensityConstants batch_;
};

// The model's cycle geometry: the lane-cycle's timing and what the previous
// cycle's posterior says it discharged.
NewellCycle ToNewellCycle(const LaneCycle& cycle, const CarriedState& carried);

// Queue and delay of one draw of theta. With counts (a GP factor), the
// delay is that of the realised arrivals: where the model's count is of
// vehicles that entered the range (not the jam cap), the smooth part of the
// residual g = S (x^n - xi) at sample time t is a surplus or deficit of
// vehicles that reach the stop line at t + L/u, so the vertical queue
// there is max(0, V(t + L/u) + g(t)) until the queue clears. (The same
// correction of the max queue, by g(T_r - L/u) vehicles at the green's
// start, measured worse on the training days: 16.9% against 15.1% MAPE.)
// Holds scratch space: one instance per thread.
class NewellQuantities {
 public:
  NewellQuantities(const NewellLane& lane, const NewellCycle& cycle,
                   const LaneCycle* counts, const GpFactor* factor);
  DrawQuantities operator()(const Point3& x) const;
  // The same for x[0..count), in SIMD lanes (newell_quantities_batch.h),
  // to rounding.
  void Batch(const Point3* x, int count, DrawQuantities* out) const;

 private:
  NewellLane lane_;
  NewellCycle cycle_;
  const GpFactor* factor_;
  NewellQuantityConstants batch_;
  Eigen::VectorXd t_, y_, dt_;
  mutable Eigen::VectorXd r_, g_, term_;  // g_: padded to the factor's blocks
};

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
