// d2tsc synth: writes a model-generated day for demos and tests.
#include <boost/program_options.hpp>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "estimation/validation/synthetic_data.h"

namespace po = boost::program_options;

namespace d2tsc {

int SynthCommand(const std::vector<std::string>& args) {
  SyntheticDayOptions o;
  std::string out_dir, model = "newell";
  po::options_description all(
      "d2tsc synth: write a model-generated 4-arm, 17-lane intersection day:\n"
      "intersection.json, counts.csv, flows.csv, timing.csv and the model "
      "truth\n"
      "truth_lane_cycles.csv\n\nusage: d2tsc synth --out DIR [options]");
  all.add_options()("help,h", "show this help")(
      "out", po::value(&out_dir)->required(), "output directory (created)")(
      "hours", DoubleValue(&o.hours, 24.0), "length of the day, h")(
      "start", DoubleValue(&o.start_s, 0.0), "first second of the data, s")(
      "seed", po::value(&o.seed)->default_value(1), "seed of all randomness")(
      "demand-scale", DoubleValue(&o.demand_scale, 1.0),
      "multiplies every lane's arrival rate")(
      "model", po::value(&model)->default_value("newell"),
      "newell (the default estimator's model) or paper (the paper's)")(
      "poisson-arrivals", po::bool_switch(&o.poisson_arrivals),
      "each cycle's arrivals a Poisson count around its rate, as the "
      "estimator's prior has them (default: a rate with a 15% spread)")(
      "gp-h0", DoubleValue(&o.noise.h0, 0.5),
      "variance of the smooth part of the count noise, veh^2")(
      "gp-eta", DoubleValue(&o.noise.eta, 1.0),
      "sd of the white part of the count noise, veh")(
      "gp-length-scale", DoubleValue(&o.noise.length_scale_s, 10.0),
      "length scale of the smooth part, s");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "synth", all, args, &vm,
          [&] {
            if (model != "newell" && model != "paper")
              throw OptionError(
                  "model", "must be newell or paper (got '" + model + "')");
            o.newell = model == "newell";
            o.Validate();
          },
          &exit_code))
    return exit_code;
  PrepareOutputDirectory(out_dir);
  const SyntheticDaySummary s =
      WriteSyntheticDay(FourArmIntersection(), o, out_dir);
  std::cout << "d2tsc synth: " << s.cycles << " cycles, " << s.lane_cycles
            << " lane-cycles, " << s.count_rows << " count rows, "
            << s.flow_rows << " flow rows -> " << out_dir << "\n";
  if (o.newell)
    std::cout << "d2tsc synth: the count noise moves no vehicle and the "
                 "truth is the delay of the generating rate: fit with infer "
                 "--realised-delay false\n";
  return 0;
}

}  // namespace d2tsc
