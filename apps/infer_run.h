// InferRun: one intersection-day fitted and labelled as `d2tsc infer` does
// it, from its input files to its complete outputs directory (run.json
// last). `d2tsc infer` runs one; `d2tsc label` runs one per shard.
#ifndef D2TSC_APPS_INFER_RUN_H_
#define D2TSC_APPS_INFER_RUN_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "apps/detector_inputs.h"
#include "apps/infer_settings.h"
#include "estimation/inference/reward_inference.h"

namespace d2tsc {

struct InferRunSummary {
  DetectorLogSummary read;
  RewardInferenceSummary fit;
  // The counts run.json records under "summary" (rows_read, rows_kept,
  // rows_rejected, lane_cycles, fitted, ...), as a finished run's are read
  // back (RecordedRun::summary).
  std::map<std::string, double> recorded;
  int fallback_intervals = 0;  // flow splits by time share
  std::string rows_line;       // "rows read R = kept K + rejected J (gaps G)"
  double span_s = 0.0;         // first cycle's start to last cycle's end
};

// The input files a run reads (run.json digests them): the detector inputs
// and a calibration file given by name.
std::vector<std::string> InferInputs(const InferSettings& settings,
                                     const DetectorInputs& inputs);

// Fits `inputs` with `settings` and writes the outputs into `out_dir`.
// `effective` are the run's options as "--name value" (run.json records
// them); the outputs' provenance header records them without --threads, so
// the files do not depend on the thread count. Throws InputError,
// OptionError or OutputError; a run that throws leaves no run.json.
InferRunSummary RunInfer(const InferSettings& settings,
                         const DetectorInputs& inputs,
                         const std::string& out_dir,
                         const std::vector<std::string>& effective,
                         const std::function<void(int, int)>& progress = {});

}  // namespace d2tsc

#endif  // D2TSC_APPS_INFER_RUN_H_
