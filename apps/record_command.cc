// d2tsc record: one junction of the user's own SUMO scenario, recorded as
// infer and validate read it.
#include <boost/program_options.hpp>
#include <iostream>

#include "apps/commands.h"
#include "apps/program_options_util.h"
#include "estimation/io/run_record.h"
#include "sumo/junction_recorder.h"

namespace po = boost::program_options;

namespace d2tsc {

int RecordCommand(const std::vector<std::string>& args) {
  JunctionRecorderOptions o;
  std::string out_dir;
  po::options_description all(
      "d2tsc record: run your own SUMO scenario as configured (its demand and "
      "signal\nprogram) through libsumo and record one traffic light's "
      "junction: intersection.json,\ncounts.csv, flows.csv, timing.csv (what "
      "d2tsc infer reads) and truth_lane_cycles.csv,\ntruth_intervals.csv "
      "(what d2tsc validate compares with)\n\n"
      "usage: d2tsc record --sumocfg CFG.sumocfg --tls ID --out DIR "
      "[options]");
  all.add_options()("help,h", "show this help")(
      "sumocfg", po::value(&o.sumocfg)->required(),
      "the SUMO configuration (net, routes, begin/end; 1-s steps)")(
      "tls", po::value(&o.junction.tls_id)->required(),
      "the traffic light whose junction is recorded")(
      "program", po::value(&o.junction.program_id)->default_value(""),
      "its signal program (default: the one the scenario starts with)")(
      "detection-range", DoubleValue(&o.junction.detection_range_m, 150.0),
      "camera range, m (capped at each lane's length)")(
      "end", DoubleValue(&o.end_s, 0.0),
      "stop at this simulation time, s (0: the configuration's end)")(
      "seed", po::value(&o.seed)->default_value(0),
      "SUMO's random seed (0: the configuration's)")(
      "demand-scale", DoubleValue(&o.demand_scale, 1.0),
      "the configuration's demand times this (SUMO's --scale)")(
      "out", po::value(&out_dir)->required(), "output directory (created)");
  po::variables_map vm;
  int exit_code = 0;
  if (!ParseCommandLine(
          "record", all, args, &vm, [&] { o.Validate(); }, &exit_code))
    return exit_code;
  RunRecord run("record", out_dir, EffectiveOptions(vm, {"help"}),
                {"intersection.json", "counts.csv", "flows.csv", "timing.csv",
                 "truth_lane_cycles.csv", "truth_intervals.csv"});
  run.AddInput(o.sumocfg);
  const JunctionRecorderSummary s = RecordJunction(o, out_dir);
  run.AddSummary("cycles", s.cycles);
  run.AddSummary("lane_cycles", s.lane_cycles);
  run.Finish();
  std::cout << "d2tsc record: traffic light " << o.junction.tls_id << ": "
            << s.junction.ToString() << "\n"
            << s.ToString() << "; out " << out_dir << "\n";
  return 0;
}

}  // namespace d2tsc
