// JunctionRecorder: one junction of a user's own SUMO scenario, recorded as
// it runs under its own configuration (demand, signal program) through
// libsumo, in process. The junction is described from the running
// simulation (NetIntersection), and every second the recorder reads its
// signal state and incoming lanes; it writes what `d2tsc infer` reads
// (counts.csv, flows.csv, timing.csv, intersection.json) and what `d2tsc
// validate` compares with (truth_lane_cycles.csv, truth_intervals.csv).
// Lane-cycles start where the lane's own green ends, as observed; a timing
// row per cycle of the program, its greens, yellows and all-reds measured
// per phase (timing.csv's per-phase form).
#ifndef D2TSC_SUMO_JUNCTION_RECORDER_H_
#define D2TSC_SUMO_JUNCTION_RECORDER_H_

#include <string>

#include "sumo/net_intersection.h"
#include "sumo/queue_truth.h"

namespace d2tsc {

struct JunctionRecorderOptions {
  std::string sumocfg;  // the user's SUMO configuration (.sumocfg)
  // The junction: traffic light, detection range, program
  // (net_path is ignored: the configuration names the net).
  NetIntersectionOptions junction;
  double end_s = 0.0;  // stop here, s of simulation time (0: the config's end)
  // SUMO's random seed (0: the configuration's), so that one scenario gives
  // many days.
  int seed = 0;
  // SUMO's --scale: the configuration's demand times this.
  double demand_scale = 1.0;
  QueueTruthOptions queue_truth;  // the ground-truth queue definition
  void Validate() const;          // throws OptionError naming the field
};

struct JunctionRecorderSummary {
  NetIntersectionSummary junction;
  double begin_s = 0.0, end_s = 0.0;  // simulated span
  long crossed = 0;                   // vehicles that crossed a stop line
  int cycles = 0;                     // timing rows
  int lane_cycles = 0;                // truth rows
  double seconds = 0.0;               // wall time
  std::string ToString() const;
};

// Runs the scenario and writes into `out_dir`. libsumo holds one simulation
// per process. Throws InputError for a configuration SUMO refuses or a
// traffic light it does not have.
JunctionRecorderSummary RecordJunction(const JunctionRecorderOptions& options,
                                       const std::string& out_dir);

}  // namespace d2tsc

#endif  // D2TSC_SUMO_JUNCTION_RECORDER_H_
