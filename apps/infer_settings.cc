#include "apps/infer_settings.h"

#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"

namespace po = boost::program_options;

namespace d2tsc {

po::options_description InferSettings::OutputOptions() {
  po::options_description io("Outputs");
  io.add_options()(
      "interval-calibration",
      po::value(&interval_calibration)->default_value("default"),
      "predictive intervals with the model's error (the *_p05 ... *_p95 "
      "columns): default (fitted on the simulated training days of "
      "ACCURACY.md, Newell model, one for the sampled estimates and one for "
      "--method ceres), none, or a JSON file from d2tsc validate "
      "--fit-intervals")(
      "allow-empty", po::bool_switch(&allow_empty),
      "write the outputs even when no lane-cycle could be fitted (by "
      "default that is a data error, exit 65)");
  return io;
}

std::vector<po::options_description> InferSettings::FitOptions() {
  po::options_description sampler("Sampler");
  sampler.add_options()(
      "chains", po::value(&options.fit.sampler.chains)->default_value(4),
      "MH chains per lane-cycle (paper mode: 1)")(
      "iterations",
      po::value(&options.fit.sampler.iterations)->default_value(1000),
      "iterations per chain, warm-up included (paper: 1000)")(
      "warmup-fraction", DoubleValue(&options.fit.sampler.warmup_fraction, 0.5),
      "share of iterations spent adapting the random walk, discarded")(
      "laplace-inflation",
      DoubleValue(&options.fit.sampler.laplace_inflation, 1.2),
      "newell model: scale of the independence proposal relative to the "
      "Laplace covariance at the Ceres MAP")(
      "laplace-independence",
      DefaultedValue(&options.fit.sampler.laplace_independence_probability),
      "newell model: share of independence proposals from the Laplace "
      "Gaussian")(
      "copula", DefaultedValue(&options.fit.sampler.copula),
      "newell model: chains whose proposal is a Gaussian copula learned from "
      "the pooled warm-up (false: the Laplace proposal throughout)")(
      "copula-rounds", DefaultedValue(&options.fit.sampler.copula_rounds),
      "warm-up rounds of the copula sampler (the first from the Laplace "
      "proposal)")(
      "copula-warmup-fraction",
      DefaultedValue(&options.fit.sampler.copula_warmup_fraction),
      "share of iterations the copula sampler's warm-up rounds take")(
      "copula-independence",
      DefaultedValue(&options.fit.sampler.copula_independence_probability),
      "share of kept iterations proposing from the copula")(
      "copula-rerun-independence",
      DefaultedValue(
          &options.fit.sampler.copula_rerun_independence_probability),
      "the same share in the attempts that run failed chains on")(
      "copula-inflation",
      DefaultedValue(&options.fit.sampler.copula_proposal.inflation),
      "scale of the copula's normal scores (> 1 widens the proposal)")(
      "copula-tail",
      DefaultedValue(&options.fit.sampler.copula_proposal.tail_slope_factor),
      "factor on the copula's outer slopes beyond its outer knots (>= 1)")(
      "copula-outer-score",
      DefaultedValue(&options.fit.sampler.copula_proposal.outer_score),
      "normal score of the copula's outermost knots")(
      "copula-wide-share",
      DefaultedValue(&options.fit.sampler.copula_proposal.wide_share),
      "share of the copula's defensive wide component")(
      "copula-wide-factor",
      DefaultedValue(&options.fit.sampler.copula_proposal.wide_factor),
      "widening of the copula's defensive component")(
      "copula-retries", DefaultedValue(&options.fit.sampler.copula_retries),
      "times a lane-cycle whose R-hat or ESS fails runs its chains on")(
      "copula-retry-factor",
      DefaultedValue(&options.fit.sampler.copula_retry_factor),
      "kept draws of each retry, relative to the attempt before")(
      "copula-early-kept",
      DefaultedValue(&options.fit.sampler.copula_early_kept),
      "kept iterations per chain after which a first attempt whose R-hat and "
      "ESS pass stops (0 = all of them)")(
      "copula-knots",
      DefaultedValue(&options.fit.sampler.copula_proposal.knots),
      "knots of the copula's marginal maps (3-41)")(
      "paper", po::bool_switch(&options.fit.sampler.paper),
      "reproduce the paper's sampler: uniform independent proposals, one "
      "chain, 1000 iterations, first 75% of accepted samples discarded, mean")(
      "seed", po::value(&options.seed)->default_value(1),
      "run seed; every chain's stream derives from (seed, lane, cycle, chain)")(
      "threads", po::value(&options.threads)->default_value(0),
      "worker threads (0 = all cores); results do not depend on it");
  po::options_description model_group("Model");
  model_group.add_options()(
      "model", po::value(&model)->default_value("newell"),
      "newell: moving vehicles in the counts, residual queues carried from "
      "cycle to cycle, departures tied to the flows (the default); paper: "
      "the paper's single-cycle model")(
      "gp-kernel", po::value(&kernel)->default_value("auto"),
      "smooth part of the GP kernel: se (squared exponential, the paper's), "
      "exp (exponential), or auto (exp for the newell model, se for paper)")(
      "realised-delay", DefaultedValue(&options.priors.correct_to_counts),
      "newell model: queue and delay of the arrivals the counts show (the "
      "fitted rate corrected by the smooth part of the count residual); "
      "false: of the fitted rate alone")(
      "residual-zero-scale",
      DefaultedValue(&options.priors.residual_zero_scale_veh),
      "newell model: scale of the half-normal prior of a cleared cycle's "
      "residual queue r_0, veh")(
      "r0-stretch", DefaultedValue(&options.priors.r0_stretch_slope),
      "newell model: the chains move along r_0 in a coordinate that widens "
      "[0, --r0-stretch-knee) by 1 / this (1: r_0 itself), so that they "
      "cross between a narrow cleared spike and the carried queue")(
      "r0-stretch-knee", DefaultedValue(&options.priors.r0_stretch_knee_veh),
      "newell model: r_0 below which --r0-stretch widens, veh")(
      "shear-to-departures",
      DefaultedValue(&options.priors.shear_to_departures),
      "newell model: on cycles whose MAP clears, the chains move along v_n + "
      "r_0 / T_c (the departures' rate) instead of v_n")(
      "shear-min-flow-sds", DefaultedValue(&options.priors.shear_min_flow_sds),
      "newell model: --shear-to-departures only where the cycle flow is at "
      "least this many of its sds (--flow-sd, --flow-sd-share)")(
      "flow-sd", DefaultedValue(&options.priors.flow_sd_veh),
      "newell model: spread of the model's departures around the split "
      "cycle flow, veh (with --flow-sd-share)")(
      "flow-sd-share", DefaultedValue(&options.priors.flow_sd_share),
      "newell model: the same spread's share of the cycle flow")(
      "demand-log-sd", DefaultedValue(&options.priors.demand_log_sd),
      "newell model: the v_n prior's log-sd beyond the arrivals' Poisson "
      "spread (the demand's own error and the cycles' variation around "
      "it)")(
      "saturation-mean", DefaultedValue(&options.priors.saturation_mean_veh_s),
      "newell model: mean of the normal prior of the saturation flow v_s, "
      "veh/s (HCM's base 1900 pc/h per lane is 0.53)")(
      "saturation-sd", DefaultedValue(&options.priors.saturation_sd_veh_s),
      "newell model: sd of the same prior, veh/s")(
      "demand-saturated-share",
      DefaultedValue(&options.priors.demand_saturated_share),
      "newell model: cycles whose last count reaches this share of the "
      "range's capacity are left out of the lane's demand")(
      "jam-lane-correlation",
      DefaultedValue(&options.rewards.jam_lane_correlation),
      "5-min rewards: correlation of the errors of different lanes' jams in "
      "one interval (0 independent, 1 comonotone)")(
      "residual-noise", DefaultedValue(&options.priors.residual_noise_veh),
      "newell model: process noise added to the carried residual queue, "
      "veh")(
      "gp-fixed", po::bool_switch(&fixed_kernel),
      "newell model: fit with the --gp-* kernel as given instead of learning "
      "each lane's h_0, eta and lambda from its residuals (they start from "
      "the --gp-* values)")("gp-h0", DoubleValue(&options.gp.h0, 0.5),
                            "GP kernel variance h_0, veh^2")(
      "gp-eta", DoubleValue(&options.gp.eta, 1.0),
      "GP white-noise sd eta, veh")(
      "gp-length-scale", DoubleValue(&options.gp.length_scale_s, 10.0),
      "GP length scale lambda, s (paper's 2 sampling intervals = 10 s)")(
      "v-n-max", DoubleValue(&options.fit.bounds.v_n_max_veh_s, 0.6),
      "upper bound of the arrival rate v_n, veh/s")(
      "v-s-min", DoubleValue(&options.fit.bounds.v_s_min_veh_s, 0.1),
      "lower bound of the saturation flow v_s, veh/s")(
      "v-s-max", DoubleValue(&options.fit.bounds.v_s_max_veh_s, 1.0),
      "upper bound of the saturation flow v_s, veh/s")(
      "method", po::value(&method)->default_value("mh"),
      "mh: MH chains with intervals and diagnostics; ceres: the smoothed Ceres "
      "fit alone (fast point estimate); both: chains started at the Ceres "
      "optimum, disagreements flagged")(
      "smoothing-width", DoubleValue(&options.ceres.smoothing_width, 0.1),
      "Ceres fit: width of the smooth min/max/clamp, veh or s")(
      "ceres-solver", po::value(&ceres_solver)->default_value("tiny"),
      "Ceres fit: tiny (ceres::TinySolver, bounds by a sin transform, fast) "
      "or full (ceres::Solve with box bounds)")(
      "ceres-starts", po::value(&options.ceres.starts)->default_value(1),
      "Ceres fit: starting points (1-3, light to heavy demand; the lowest cost "
      "wins, which measured less accurate than the light start alone; "
      "--method both defaults to 3)")(
      "min-samples", po::value(&options.fit.min_samples)->default_value(6),
      "lane-cycles with fewer 5-s samples are not fitted");
  po::options_description checks("Flags and validation");
  checks.add_options()("rhat-threshold",
                       DoubleValue(&options.fit.rhat_threshold, 1.01),
                       "flag lane-cycles whose largest R-hat exceeds this")(
      "min-ess", DoubleValue(&options.fit.min_ess, 400.0),
      "flag lane-cycles whose smallest bulk/tail ESS is below this, draws")(
      "nearly-cleared-veh", DoubleValue(&options.fit.nearly_cleared_veh, 12.0),
      "flag nearly_cleared an oversaturated lane-cycle whose median end "
      "residual is under this, veh (an interval calibration class rests on "
      "it: change it and refit)")(
      "reward-draws", po::value(&options.fit.reward_draws)->default_value(200),
      "thinned delay draws per lane-cycle behind the reward intervals");
  return {sampler, model_group, checks};
}

void InferSettings::Finalize(const po::variables_map& vm) {
  options.model = ParseQueueModel(model);
  if (kernel == "auto")
    kernel = options.model == QueueModelKind::kNewell ? "exp" : "se";
  if (kernel == "se")
    options.gp.shape = GpKernelShape::kSquaredExponential;
  else if (kernel == "exp")
    options.gp.shape = GpKernelShape::kExponential;
  else
    throw OptionError("gp-kernel",
                      "must be auto, se or exp (got '" + kernel + "')");
  options.learn_kernel =
      options.model == QueueModelKind::kNewell && !fixed_kernel;
  if (options.fit.sampler.paper) {
    if (vm["chains"].defaulted()) options.fit.sampler.chains = 1;
    if (vm["iterations"].defaulted()) options.fit.sampler.iterations = 1000;
  }
  if (method == "mh")
    options.method = FitMethod::kMh;
  else if (method == "ceres")
    options.method = FitMethod::kCeres;
  else if (method == "both")
    options.method = FitMethod::kBoth;
  else
    throw OptionError("method",
                      "must be mh, ceres or both (got '" + method + "')");
  options.ceres.solver = ParseCeresSolver(ceres_solver);
  // Chains start at, and are compared with, the best optimum.
  if (options.method == FitMethod::kBoth && vm["ceres-starts"].defaulted())
    options.ceres.starts = 3;
  options.Validate();
}

std::vector<std::string> InferSettings::OutputFiles() {
  return {"lane_cycles.csv", "rewards.csv", "performance.csv", "gp_kernels.csv",
          "rejects.csv"};
}

}  // namespace d2tsc
