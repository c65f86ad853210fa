#include "apps/infer_run.h"

#include "apps/commands.h"
#include "estimation/engineering/performance_measures.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/run_record.h"
#include "estimation/uncertainty/predictive_intervals.h"

namespace d2tsc {

std::vector<std::string> InferInputs(const InferSettings& settings,
                                     const DetectorInputs& inputs) {
  std::vector<std::string> paths = inputs.Paths();
  if (settings.interval_calibration != "none" &&
      settings.interval_calibration != "default")
    paths.push_back(settings.interval_calibration);
  return paths;
}

InferRunSummary RunInfer(const InferSettings& settings,
                         const DetectorInputs& inputs,
                         const std::string& out_dir,
                         const std::vector<std::string>& effective,
                         const std::function<void(int, int)>& progress) {
  const RewardInferenceOptions& o = settings.options;
  const std::string header = ProvenanceHeader(
      "infer", WithoutOptions(effective, ResultNeutralOptions()));
  // An unusable --out stops the run before the fit, and a rerun first
  // removes the earlier run's results.
  RunRecord run("infer", out_dir, effective, InferSettings::OutputFiles());
  for (const std::string& p : InferInputs(settings, inputs)) run.AddInput(p);
  const LoadedDetectorData d = LoadDetectorData(inputs);
  const Intersection& x = d.intersection;
  const std::vector<LaneCycle>& cycles = d.cycles;
  const std::string& calibration_name = settings.interval_calibration;
  // The built-in calibrations were fitted on the Newell model's errors,
  // sampled or Ceres'.
  const IntervalCalibration calibration =
      calibration_name == "none" ? IntervalCalibration::None()
      : calibration_name == "default"
          ? IntervalCalibration::DefaultFor(o.model == QueueModelKind::kNewell,
                                            o.method != FitMethod::kCeres)
          : IntervalCalibration::ReadJson(calibration_name);
  RewardInferenceResult r = InferRewards(x, cycles, o, progress);
  AttachPredictiveIntervals(calibration, &r.estimates, &r.rewards);
  // The rejects first: they explain a run that then stops for want of
  // fitted lane-cycles.
  d.rejects.WriteCsv(out_dir + "/rejects.csv", header);
  if (r.summary.fitted == 0 && !settings.allow_empty)
    throw InputError(inputs.counts, 0, "", "",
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
  InferRunSummary s;
  const DetectorLogSummary& read = d.read;
  s.recorded = {
      {"rows_read", read.counts.read + read.flows.read + read.timing.read},
      {"rows_kept", read.counts.kept + read.flows.kept + read.timing.kept},
      {"rows_rejected", d.rejects.rejected_rows()},
      {"lane_cycles", r.summary.lane_cycles},
      {"fitted", r.summary.fitted},
      {"rerun", r.summary.rerun},
      {"nonfinite_evaluations",
       static_cast<double>(r.summary.nonfinite_evaluations)},
      {"intervals", r.summary.intervals}};
  for (const auto& [key, value] : s.recorded) run.AddSummary(key, value);
  run.Finish();

  s.read = d.read;
  s.fit = r.summary;
  s.fallback_intervals = d.lane_cycle_summary.fallback_intervals;
  s.rows_line = d.RowsLine();
  if (!d.log.cycles.empty())
    s.span_s = d.log.cycles.back().end_s() - d.log.cycles.front().start_s;
  return s;
}

}  // namespace d2tsc
