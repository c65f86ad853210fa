// InferSettings: the fitting options of `d2tsc infer`, shared with the batch
// labeller `d2tsc label`, which fits each of its shards as `infer` would:
// the sampler, model, flag and interval-calibration options and their
// checks, and the outputs they name.
#ifndef D2TSC_APPS_INFER_SETTINGS_H_
#define D2TSC_APPS_INFER_SETTINGS_H_

#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "estimation/inference/reward_inference.h"

namespace d2tsc {

struct InferSettings {
  RewardInferenceOptions options;
  // The options' text forms, resolved by Finalize.
  std::string method = "mh";
  std::string model = "newell";
  std::string kernel = "auto";
  bool fixed_kernel = false;
  // Write the outputs even when no lane-cycle was fitted.
  bool allow_empty = false;
  // default, none, or a JSON file of d2tsc validate --fit-intervals.
  std::string interval_calibration = "default";
  std::string ceres_solver = "tiny";

  // --interval-calibration and --allow-empty.
  boost::program_options::options_description OutputOptions();
  // The Sampler, Model and "Flags and validation" groups.
  std::vector<boost::program_options::options_description> FitOptions();
  // Resolves the text forms and defaults that depend on others (--paper's
  // chains, --method both's starts), then runs the validity checks; throws
  // OptionError naming the field.
  void Finalize(const boost::program_options::variables_map& vm);

  // The files every infer run writes (run.json lists them).
  static std::vector<std::string> OutputFiles();
};

}  // namespace d2tsc

#endif  // D2TSC_APPS_INFER_SETTINGS_H_
