// d2tsc infer: the batch labeller.
#include <boost/program_options.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/commands.h"
#include "apps/detector_inputs.h"
#include "apps/program_options_util.h"
#include "apps/progress_bar.h"
#include "estimation/cycles/lane_cycle.h"
#include "estimation/engineering/performance_measures.h"
#include "estimation/inference/reward_inference.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "estimation/io/run_record.h"
#include "estimation/uncertainty/predictive_intervals.h"

namespace po = boost::program_options;

namespace d2tsc {

int InferCommand(const std::vector<std::string>& args) {
  RewardInferenceOptions o;
  DetectorInputs in;
  std::string out_dir;
  std::string method = "mh";
  std::string model_name = "newell";
  std::string kernel = "auto";
  bool fixed_kernel = false;
  bool allow_empty = false;
  std::string interval_calibration = "default";
  std::string ceres_solver = "tiny";
  po::options_description io = in.InputOptions();
  io.add_options()(
      "out", po::value(&out_dir)->required(),
      "output directory (created): lane_cycles.csv, rewards.csv, "
      "performance.csv (HCM measures), rejects.csv, gp_kernels.csv (newell "
      "model), and run.json last, when all are "
      "complete; a rerun replaces an earlier run's files")(
      "interval-calibration",
      po::value(&interval_calibration)->default_value("default"),
      "predictive intervals with the model's error (the *_p05 ... *_p95 "
      "columns): default (fitted on the simulated training days of "
      "ACCURACY.md, Newell model), none, or a JSON file from d2tsc validate "
      "--fit-intervals")(
      "allow-empty", po::bool_switch(&allow_empty),
      "write the outputs even when no lane-cycle could be fitted (by "
      "default that is a data error, exit 65)");
  po::options_description sampler("Sampler");
  sampler.add_options()("chains",
                        po::value(&o.fit.sampler.chains)->default_value(4),
                        "MH chains per lane-cycle (paper mode: 1)")(
      "iterations", po::value(&o.fit.sampler.iterations)->default_value(1000),
      "iterations per chain, warm-up included (paper: 1000)")(
      "warmup-fraction",
      DoubleValue(&o.fit.sampler.warmup_fraction, 0.5),
      "share of iterations spent adapting the random walk, discarded")(
      "laplace-inflation",
      DoubleValue(&o.fit.sampler.laplace_inflation, 1.2),
      "newell model: scale of the independence proposal relative to the "
      "Laplace covariance at the Ceres MAP")(
      "laplace-independence",
      DefaultedValue(&o.fit.sampler.laplace_independence_probability),
      "newell model: share of independence proposals from the Laplace "
      "Gaussian")(
      "copula", DefaultedValue(&o.fit.sampler.copula),
      "newell model: chains whose proposal is a Gaussian copula learned from "
      "the pooled warm-up (false: the Laplace proposal throughout)")(
      "copula-rounds", DefaultedValue(&o.fit.sampler.copula_rounds),
      "warm-up rounds of the copula sampler (the first from the Laplace "
      "proposal)")(
      "copula-warmup-fraction",
      DefaultedValue(&o.fit.sampler.copula_warmup_fraction),
      "share of iterations the copula sampler's warm-up rounds take")(
      "copula-independence",
      DefaultedValue(&o.fit.sampler.copula_independence_probability),
      "share of kept iterations proposing from the copula")(
      "copula-inflation",
      DefaultedValue(&o.fit.sampler.copula_proposal.inflation),
      "scale of the copula's normal scores (> 1 widens the proposal)")(
      "copula-tail",
      DefaultedValue(&o.fit.sampler.copula_proposal.tail_slope_factor),
      "factor on the copula's outer slopes beyond its outer knots (>= 1)")(
      "copula-outer-score",
      DefaultedValue(&o.fit.sampler.copula_proposal.outer_score),
      "normal score of the copula's outermost knots")(
      "copula-wide-share",
      DefaultedValue(&o.fit.sampler.copula_proposal.wide_share),
      "share of the copula's defensive wide component")(
      "copula-wide-factor",
      DefaultedValue(&o.fit.sampler.copula_proposal.wide_factor),
      "widening of the copula's defensive component")(
      "copula-retries", DefaultedValue(&o.fit.sampler.copula_retries),
      "times a lane-cycle whose R-hat or ESS fails runs its chains on")(
      "copula-retry-factor", DefaultedValue(&o.fit.sampler.copula_retry_factor),
      "kept draws of each retry, relative to the attempt before")(
      "copula-knots", DefaultedValue(&o.fit.sampler.copula_proposal.knots),
      "knots of the copula's marginal maps (3-41)")(
      "paper", po::bool_switch(&o.fit.sampler.paper),
      "reproduce the paper's sampler: uniform independent proposals, one "
      "chain, 1000 iterations, first 75% of accepted samples discarded, mean")(
      "seed", po::value(&o.seed)->default_value(1),
      "run seed; every chain's stream derives from (seed, lane, cycle, chain)")(
      "threads", po::value(&o.threads)->default_value(0),
      "worker threads (0 = all cores); results do not depend on it");
  po::options_description model("Model");
  model.add_options()(
      "model", po::value(&model_name)->default_value("newell"),
      "newell: moving vehicles in the counts, residual queues carried from "
      "cycle to cycle, departures tied to the flows (the default); paper: "
      "the paper's single-cycle model")(
      "gp-kernel", po::value(&kernel)->default_value("auto"),
      "smooth part of the GP kernel: se (squared exponential, the paper's), "
      "exp (exponential), or auto (exp for the newell model, se for paper)")(
      "realised-delay", DefaultedValue(&o.priors.correct_to_counts),
      "newell model: queue and delay of the arrivals the counts show (the "
      "fitted rate corrected by the smooth part of the count residual); "
      "false: of the fitted rate alone")(
      "residual-zero-scale",
      DefaultedValue(&o.priors.residual_zero_scale_veh),
      "newell model: scale of the half-normal prior of a cleared cycle's "
      "residual queue r_0, veh")(
      "gp-fixed", po::bool_switch(&fixed_kernel),
      "newell model: fit with the --gp-* kernel as given instead of learning "
      "each lane's h_0, eta and lambda from its residuals (they start from "
      "the --gp-* values)")("gp-h0", DoubleValue(&o.gp.h0, 0.5),
                            "GP kernel variance h_0, veh^2")(
      "gp-eta", DoubleValue(&o.gp.eta, 1.0),
      "GP white-noise sd eta, veh")(
      "gp-length-scale", DoubleValue(&o.gp.length_scale_s, 10.0),
      "GP length scale lambda, s (paper's 2 sampling intervals = 10 s)")(
      "v-n-max", DoubleValue(&o.fit.bounds.v_n_max_veh_s, 0.6),
      "upper bound of the arrival rate v_n, veh/s")(
      "v-s-min", DoubleValue(&o.fit.bounds.v_s_min_veh_s, 0.1),
      "lower bound of the saturation flow v_s, veh/s")(
      "v-s-max", DoubleValue(&o.fit.bounds.v_s_max_veh_s, 1.0),
      "upper bound of the saturation flow v_s, veh/s")(
      "method", po::value(&method)->default_value("mh"),
      "mh: MH chains with intervals and diagnostics; ceres: the smoothed Ceres "
      "fit alone (fast point estimate); both: chains started at the Ceres "
      "optimum, disagreements flagged")(
      "smoothing-width",
      DoubleValue(&o.ceres.smoothing_width, 0.1),
      "Ceres fit: width of the smooth min/max/clamp, veh or s")(
      "ceres-solver", po::value(&ceres_solver)->default_value("tiny"),
      "Ceres fit: tiny (ceres::TinySolver, bounds by a sin transform, fast) "
      "or full (ceres::Solve with box bounds)")(
      "ceres-starts", po::value(&o.ceres.starts)->default_value(1),
      "Ceres fit: starting points (1-3, light to heavy demand; the lowest cost "
      "wins, which measured less accurate than the light start alone; "
      "--method both defaults to 3)")(
      "min-samples", po::value(&o.fit.min_samples)->default_value(6),
      "lane-cycles with fewer 5-s samples are not fitted");
  po::options_description checks("Flags and validation");
  checks.add_options()("rhat-threshold",
                       DoubleValue(&o.fit.rhat_threshold, 1.01),
                       "flag lane-cycles whose largest R-hat exceeds this")(
      "min-ess", DoubleValue(&o.fit.min_ess, 400.0),
      "flag lane-cycles whose smallest bulk/tail ESS is below this, draws")(
      "reward-draws", po::value(&o.fit.reward_draws)->default_value(200),
      "thinned delay draws per lane-cycle behind the reward intervals");
  po::options_description all(
      "d2tsc infer: fit every lane-cycle and label "
      "rewards\n\nusage: d2tsc infer --intersection F "
      "--counts F --flows F --timing F --out DIR "
      "[options]");
  all.add_options()("help,h", "show this help");
  all.add(io).add(sampler).add(model).add(checks).add(in.CheckOptions());

  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "infer", all, args, &vm,
          [&] {
            o.model = ParseQueueModel(model_name);
            if (kernel == "auto")
              kernel = o.model == QueueModelKind::kNewell ? "exp" : "se";
            if (kernel == "se")
              o.gp.shape = GpKernelShape::kSquaredExponential;
            else if (kernel == "exp")
              o.gp.shape = GpKernelShape::kExponential;
            else
              throw OptionError("gp-kernel", "must be auto, se or exp (got '" +
                                                 kernel + "')");
            o.learn_kernel =
                o.model == QueueModelKind::kNewell && !fixed_kernel;
            if (o.fit.sampler.paper) {
              if (vm["chains"].defaulted()) o.fit.sampler.chains = 1;
              if (vm["iterations"].defaulted()) o.fit.sampler.iterations = 1000;
            }
            if (method == "mh")
              o.method = FitMethod::kMh;
            else if (method == "ceres")
              o.method = FitMethod::kCeres;
            else if (method == "both")
              o.method = FitMethod::kBoth;
            else
              throw OptionError(
                  "method", "must be mh, ceres or both (got '" + method + "')");
            o.ceres.solver = ParseCeresSolver(ceres_solver);
            // Chains start at, and are compared with, the best optimum.
            if (o.method == FitMethod::kBoth && vm["ceres-starts"].defaulted())
              o.ceres.starts = 3;
            o.Validate();
            in.log.Validate();
          },
          &exit_code))
    return exit_code;

  {
    const std::vector<std::string> effective = EffectiveOptions(vm, {"help"});
    const std::string header = ProvenanceHeader("infer", effective);
    // An unusable --out stops the run before the fit, and a rerun first
    // removes the earlier run's results.
    RunRecord run(
        "infer", out_dir, effective,
        {"lane_cycles.csv", "rewards.csv", "gp_kernels.csv", "rejects.csv"});
    for (const std::string& p : in.Paths()) run.AddInput(p);
    const LoadedDetectorData d = LoadDetectorData(in);
    const Intersection& x = d.intersection;
    const std::vector<LaneCycle>& cycles = d.cycles;
    ProgressBar bar("infer", "lane-cycles");
    // The default calibration was fitted on the Newell model's errors.
    const IntervalCalibration calibration =
        interval_calibration == "none" || (interval_calibration == "default" &&
                                           o.model != QueueModelKind::kNewell)
            ? IntervalCalibration::None()
        : interval_calibration == "default"
            ? IntervalCalibration::Default()
            : IntervalCalibration::ReadJson(interval_calibration);
    if (interval_calibration != "none" && interval_calibration != "default")
      run.AddInput(interval_calibration);
    RewardInferenceResult r = InferRewards(
        x, cycles, o, [&](int done, int total) { bar.Update(done, total); });
    bar.Finish();
    AttachPredictiveIntervals(calibration, &r.estimates, &r.rewards);
    // The rejects first: they explain a run that then stops for want of
    // fitted lane-cycles.
    d.rejects.WriteCsv(out_dir + "/rejects.csv", header);
    if (r.summary.fitted == 0 && !allow_empty)
      throw InputError(in.counts, 0, "", "",
                       "no lane-cycle could be fitted (" + d.RowsLine() + "; " +
                           r.summary.ToString() + "); see " + out_dir +
                           "/rejects.csv, or pass --allow-empty");
    WriteLaneCyclesCsv(out_dir + "/lane_cycles.csv", header, x, cycles,
                       r.estimates, o.model == QueueModelKind::kNewell);
    WriteRewardsCsv(out_dir + "/rewards.csv", header, r.rewards);
    const PerformanceOptions performance;
    WritePerformanceCsv(out_dir + "/performance.csv", header,
                        ComputePerformance(x, cycles, r.estimates, performance),
                        performance);
    if (!r.kernels.empty())
      WriteGpKernelsCsv(out_dir + "/gp_kernels.csv", header, x, r.kernels);
    run.Finish();
    std::cerr << d.read.ToString();
    std::cout << "d2tsc infer: " << d.RowsLine() << "; " << r.summary.ToString()
              << "; flow splits by time share "
              << d.lane_cycle_summary.fallback_intervals << "; out " << out_dir
              << "\n";
  }
  return 0;
}

}  // namespace d2tsc
