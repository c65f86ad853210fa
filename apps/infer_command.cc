// d2tsc infer: the batch labeller of one intersection-day.
#include <boost/program_options.hpp>
#include <iostream>

#include "apps/commands.h"
#include "apps/detector_inputs.h"
#include "apps/infer_run.h"
#include "apps/infer_settings.h"
#include "apps/program_options_util.h"
#include "apps/progress_bar.h"

namespace po = boost::program_options;

namespace d2tsc {

int InferCommand(const std::vector<std::string>& args) {
  InferSettings settings;
  DetectorInputs in;
  std::string out_dir;
  po::options_description io = in.InputOptions();
  io.add_options()(
      "out", po::value(&out_dir)->required(),
      "output directory (created): lane_cycles.csv, rewards.csv, "
      "performance.csv (HCM measures), rejects.csv, gp_kernels.csv (newell "
      "model), and run.json last, when all are "
      "complete; a rerun replaces an earlier run's files")(
      "dump-fit-inputs", po::value(&settings.options.fit_input_dump),
      "write what every lane-cycle's MH fit was given (counts, GP factor, "
      "priors, box, Laplace approximation) to this file as JSON lines, for "
      "experiments/numpy_peer.py (newell model)");
  po::options_description all(
      "d2tsc infer: fit every lane-cycle and label "
      "rewards\n\nusage: d2tsc infer --intersection F "
      "--counts F --flows F --timing F --out DIR "
      "[options]");
  all.add_options()("help,h", "show this help");
  all.add(io).add(settings.OutputOptions());
  for (const po::options_description& g : settings.FitOptions()) all.add(g);
  all.add(in.CheckOptions());

  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "infer", all, args, &vm,
          [&] {
            settings.Finalize(vm);
            in.log.Validate();
          },
          &exit_code))
    return exit_code;

  ProgressBar bar("infer", "lane-cycles");
  const InferRunSummary s =
      RunInfer(settings, in, out_dir, EffectiveOptions(vm, {"help"}),
               [&](int done, int total) { bar.Update(done, total); });
  bar.Finish();
  std::cerr << s.read.ToString();
  if (!in.fd.empty() && settings.options.model == QueueModelKind::kNewell)
    std::cerr << "d2tsc infer: warning: --fd " << in.fd
              << " holds d2tsc calibrate's FD, fitted under the paper's "
                 "model; on held-out SUMO days it made the default (newell) "
                 "model's 5-min delays worse (MAPE 3.5% -> 21.9%, "
                 "experiments/fd_calibration.sh, ACCURACY.md): use it with "
                 "--model paper\n";
  // infer holds its whole input; a long export is better cut into days.
  constexpr double kDay = 86400.0;
  if (s.span_s > 2 * kDay)
    std::cerr << "d2tsc infer: the input spans " << s.span_s / kDay
              << " days: d2tsc split cuts it into day shards as a stream, "
                 "and d2tsc label labels them in parallel, resumably, with "
                 "the memory of one day (README, \"Labelling many days\")\n";
  std::cout << "d2tsc infer: " << s.rows_line << "; " << s.fit.ToString()
            << "; flow splits by time share " << s.fallback_intervals
            << "; out " << out_dir << "\n";
  return 0;
}

}  // namespace d2tsc
