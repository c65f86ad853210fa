// d2tsc dataset: offline RL transitions from coarse data and inferred
// rewards.
#include <boost/program_options.hpp>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/input_error.h"
#include "estimation/io/intersection.h"
#include "rl/offline_dataset.h"

namespace po = boost::program_options;

namespace d2tsc {

int DatasetCommand(const std::vector<std::string>& args) {
  OfflineDatasetOptions o;
  DetectorLogOptions log_options;
  std::vector<std::string> data, estimates;
  std::vector<int> days;
  std::string out_dir;
  bool no_ppl = false;
  po::options_description all(
      "d2tsc dataset: build offline RL transitions (s, a, r, s') per 5-min "
      "decision\nfrom days of coarse detector data and the rewards d2tsc "
      "infer inferred for\nthem (never from ground truth); days are kept "
      "apart for held-out evaluation\n\nusage: d2tsc dataset --data DIR "
      "--estimates DIR --day N [--data ... --estimates ... --day ...] --out "
      "DIR");
  all.add_options()("help,h", "show this help")(
      "data", po::value(&data)->required()->composing(),
      "a day's directory: intersection.json, counts.csv, flows.csv, "
      "timing.csv (repeatable)")(
      "estimates", po::value(&estimates)->composing(),
      "d2tsc infer output of that day (its rewards.csv)")(
      "day", po::value(&days)->required()->composing(),
      "that day's number, kept with each transition")(
      "out", po::value(&out_dir)->required(),
      "output directory: transitions.csv, dataset.json")(
      "no-phase-pooling", po::bool_switch(&no_ppl),
      "leave the phase pooling layer out of the state (ablation)")(
      "action-margin", po::value(&o.action.margin)->default_value(1e-3),
      "plans at a bound move inside the open plan set by this")(
      "truth-rewards", po::bool_switch(&o.truth_rewards),
      "the control: rewards from each --data day's truth_lane_cycles.csv "
      "(simulated days), not from infer; --estimates is then not read");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "dataset", all, args, &vm,
          [&] {
            o.features.phase_pooling = !no_ppl;
            o.Validate();
            if (data.size() != days.size() ||
                (!o.truth_rewards && data.size() != estimates.size()))
              throw OptionError(
                  "day", "give one --estimates and one --day per --data");
          },
          &exit_code))
    return exit_code;
  {
    OfflineDataset d;
    OfflineDatasetSummary summary;
    for (size_t i = 0; i < data.size(); ++i) {
      const Intersection x = ReadIntersection(data[i] + "/intersection.json");
      RejectLog rejects;
      DetectorLogSummary read;
      const DetectorLog log = ReadDetectorLog(
          x, data[i] + "/counts.csv", data[i] + "/flows.csv",
          data[i] + "/timing.csv", log_options, &rejects, &read);
      if (rejects.rejected_rows() > 0)
        std::cerr << "d2tsc dataset: " << data[i] << ": "
                  << rejects.rejected_rows()
                  << " rows rejected (see d2tsc infer's rejects.csv)\n";
      AppendDay(x, log,
                o.truth_rewards ? data[i] + "/truth_lane_cycles.csv"
                                : estimates[i] + "/rewards.csv",
                days[i], o, &d, &summary);
    }
    d.ComputeStatistics();
    WriteOfflineDataset(
        out_dir, ProvenanceHeader("dataset", EffectiveOptions(vm, {"help"})),
        d);
    std::cout << "d2tsc dataset: days " << data.size() << "; "
              << summary.ToString() << "; state " << d.state_size
              << " features, action " << d.action_size << "; rewards from "
              << d.reward_source << "; out " << out_dir << "\n";
  }
  return 0;
}

}  // namespace d2tsc
