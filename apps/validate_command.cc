// d2tsc validate: estimates against SUMO ground truth.
#include <boost/program_options.hpp>
#include <filesystem>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "estimation/io/run_record.h"
#include "estimation/uncertainty/calibration_fit.h"
#include "estimation/validation/validation.h"

namespace po = boost::program_options;

namespace d2tsc {

int ValidateCommand(const std::vector<std::string>& args) {
  ValidationOptions o;
  std::vector<std::string> estimates, truth, labels;
  std::string point = "auto";
  std::string out_dir, fit_intervals;
  po::options_description all(
      "d2tsc validate: join lane-cycle estimates with ground truth and report\n"
      "max-queue and delay errors overall, per lane and per regime, next to a\n"
      "naive counts-as-queue estimator; writes metrics.csv\n\n"
      "usage: d2tsc validate --estimates DIR --truth DIR --out DIR");
  all.add_options()("help,h", "show this help")(
      "estimates", po::value(&estimates)->required(),
      "output directory of d2tsc infer")(
      "truth", po::value(&truth)->required()->composing(),
      "output directory of d2tsc simulate (truth_lane_cycles.csv, counts.csv)")(
      "label", po::value(&labels)->composing(),
      "a label per --estimates directory (for example controller_scale): "
      "metrics are also given per label")(
      "point", po::value(&point)->default_value("auto"),
      "point estimate compared with the truth: mean, median (q50), or auto "
      "(median of the max queue, mean of delays)")(
      "out", po::value(&out_dir)->required(), "output directory (created)")(
      "mape-min-queue", DoubleValue(&o.mape_min_queue_m, 20.0),
      "MAPE of max queue over true queues of at least this, m")(
      "mape-min-delay", DoubleValue(&o.mape_min_delay_veh_s, 60.0),
      "MAPE of delay over true delays of at least this, veh s")(
      "fit-intervals", po::value(&fit_intervals),
      "also fit the interval calibration (the model's error per quantity "
      "and class) on these days and write it to this JSON file, for infer "
      "--interval-calibration; fit it on training days, never on the days "
      "you report (with 3 or more --estimates pairs, each day's errors are "
      "standardised by the fit without that day)")(
      "truth-queue", po::value(&o.truth_queue)->default_value("max_queue_m"),
      "truth column of the max queue: max_queue_m (the contiguous queue) or "
      "max_halted_m (the farthest halted vehicle, the old definition)");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "validate", all, args, &vm,
          [&] {
            if (point == "mean")
              o.point = PointEstimate::kMean;
            else if (point == "median")
              o.point = PointEstimate::kMedian;
            else if (point == "auto")
              o.point = PointEstimate::kMedianQueueMeanDelay;
            else
              throw OptionError("point", "must be mean, median or auto (got '" +
                                             point + "')");
            o.Validate();
          },
          &exit_code))
    return exit_code;
  {
    if (estimates.size() != truth.size())
      throw InputError("--estimates/--truth", 0, "", "",
                       "give one --truth directory per --estimates directory");
    if (!labels.empty() && labels.size() != estimates.size())
      throw InputError("--label", 0, "", "",
                       "give one --label per --estimates directory, or none");
    const std::vector<std::string> effective = EffectiveOptions(vm, {"help"});
    if (!fit_intervals.empty() &&
        o.point != PointEstimate::kMedianQueueMeanDelay)
      throw OptionError("point",
                        "--fit-intervals needs --point auto (the "
                        "points the predictive intervals centre on)");
    RunRecord run("validate", out_dir, effective, {"metrics.csv"});
    std::vector<ValidationRun> runs;
    for (size_t i = 0; i < estimates.size(); ++i) {
      runs.push_back(
          {estimates[i], truth[i], labels.empty() ? std::string() : labels[i]});
      run.AddInput(estimates[i] + "/lane_cycles.csv");
      run.AddInput(truth[i] + "/truth_lane_cycles.csv");
    }
    const ValidationResult r = ValidateEstimates(runs, o);
    WriteMetricsCsv(out_dir + "/metrics.csv",
                    ProvenanceHeader("validate", effective), r);
    if (!fit_intervals.empty()) {
      const IntervalCalibration cal =
          FitIntervalCalibration(r, IntervalCalibrationOptions{});
      cal.WriteJson(fit_intervals, ProvenanceHeader("validate", effective));
      for (const DiscrepancyClass& c : cal.classes())
        std::cerr << "interval calibration: " << c.quantity << " " << c.name
                  << ": n " << c.n << ", floor " << c.floor << ", slope "
                  << c.slope << ", z05 " << c.z[1] << ", z95 " << c.z[7]
                  << "\n";
    }
    run.Finish();
    std::cout << MetricsTable(r);
  }
  return 0;
}

}  // namespace d2tsc
