// NewellOptions: the Newell model's priors, likelihood spreads and chain
// coordinates (newell_fit.h fits with them), and CarriedState, what one
// lane-cycle's posterior passes to the next.
#ifndef D2TSC_ESTIMATION_INFERENCE_NEWELL_OPTIONS_H_
#define D2TSC_ESTIMATION_INFERENCE_NEWELL_OPTIONS_H_

namespace d2tsc {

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

}  // namespace d2tsc

#endif  // D2TSC_ESTIMATION_INFERENCE_NEWELL_OPTIONS_H_
