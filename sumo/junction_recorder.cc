#include "sumo/junction_recorder.h"

#include <libsumo/libsumo.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <unordered_map>

#include "estimation/io/detector_log.h"
#include "estimation/io/estimate_writer.h"
#include "estimation/io/input_error.h"
#include "estimation/io/output_file.h"
#include "sumo/incoming_lanes.h"

namespace d2tsc {

void JunctionRecorderOptions::Validate() const {
  if (sumocfg.empty()) throw OptionError("sumocfg", "must be given");
  if (junction.tls_id.empty())
    throw OptionError("junction.tls_id", "must be given");
  if (!(end_s >= 0)) throw OptionError("end_s", "must be >= 0");
  if (seed < 0) throw OptionError("seed", "must be >= 0");
  if (!(demand_scale > 0))
    throw OptionError("demand_scale", "must be positive");
  queue_truth.Validate();
}

std::string JunctionRecorderSummary::ToString() const {
  std::ostringstream s;
  s << "simulated " << begin_s << "-" << end_s << " s; cycles " << cycles
    << ", lane-cycles " << lane_cycles << ", crossed " << crossed << "; "
    << seconds << " s";
  return s.str();
}

namespace {

void HeaderRow(std::ostream& out, const std::vector<std::string>& names) {
  for (size_t i = 0; i < names.size(); ++i) out << (i ? "," : "") << names[i];
  out << "\n";
}

}  // namespace

JunctionRecorderSummary RecordJunction(const JunctionRecorderOptions& o,
                                       const std::string& out_dir) {
  o.Validate();
  const auto wall0 = std::chrono::steady_clock::now();
  if (!std::filesystem::exists(o.sumocfg))
    throw InputError(o.sumocfg, 0, "", "", "cannot open file");
  PrepareOutputDirectory(out_dir);
  setenv("SUMO_HOME", "/usr/share/sumo", 0);
  std::vector<std::string> args = {"sumo",    "-c",
                                   o.sumocfg, "--no-step-log",
                                   "true",    "--no-warnings",
                                   "true",    "--duration-log.disable",
                                   "true"};
  if (o.end_s > 0) {
    args.push_back("--end");
    args.push_back(FormatNumber(o.end_s));
  }
  if (o.demand_scale != 1.0) {
    args.push_back("--scale");
    args.push_back(FormatNumber(o.demand_scale));
  }
  if (o.seed > 0) {
    args.push_back("--seed");
    args.push_back(std::to_string(o.seed));
  }
  try {
    libsumo::Simulation::start(args);
  } catch (const std::exception& e) {
    throw InputError(
        o.sumocfg, 0, "", "",
        std::string("SUMO refused the configuration: ") + e.what());
  }
  struct Close {
    ~Close() { libsumo::Simulation::close(); }
  } close;
  if (libsumo::Simulation::getDeltaT() != 1.0)
    throw InputError(o.sumocfg, 0, "step-length",
                     FormatNumber(libsumo::Simulation::getDeltaT()),
                     "the recorder needs 1-s steps");
  NetIntersectionOptions jo = o.junction;
  jo.net_path = o.sumocfg;
  const NetIntersection n = DescribeRunningTrafficLight(jo);
  const Intersection& x = n.intersection;
  const int L = static_cast<int>(x.lanes.size());
  const int P = static_cast<int>(x.phases.size());
  const std::string& tls = o.junction.tls_id;

  std::unordered_map<std::string, int> lane_of_sumo;
  for (int l = 0; l < L; ++l) lane_of_sumo[n.layout.lanes[l].sumo_lane] = l;
  std::vector<std::vector<int>> links_of(L);
  {
    const auto links = libsumo::TrafficLight::getControlledLinks(tls);
    for (int k = 0; k < static_cast<int>(links.size()); ++k)
      for (const libsumo::TraCILink& link : links[k]) {
        const auto it = lane_of_sumo.find(link.fromLane);
        if (it != lane_of_sumo.end()) links_of[it->second].push_back(k);
      }
  }
  std::vector<double> ranges;
  for (const Lane& lane : x.lanes) ranges.push_back(lane.detection_range_m);
  IncomingLanes lanes(x, n.layout.lanes, ranges, o.queue_truth);

  {
    OutputFile json(out_dir + "/intersection.json");
    json << IntersectionToJson(x);
    json.Commit();
  }
  RecordingFiles files(out_dir);
  std::ostream &counts = files.counts.stream(), &flows = files.flows.stream(),
               &timing = files.timing.stream(), &truth = files.truth.stream(),
               &truth_int = files.truth_intervals.stream();
  const std::string prov = "# d2tsc " + std::string(D2TSC_VERSION) +
                           " record: " + o.sumocfg + ", traffic light " + tls +
                           ", program " + n.program_id + "\n";
  counts << prov
         << "# count_veh: vehicles whose front is within the lane's "
            "detection range (intersection.json) before the stop line, "
            "sampled every 5 s\n";
  HeaderRow(counts, CountsHeader());
  flows << prov
        << "# flow_veh: vehicles that crossed the lane's stop line in the "
           "interval (whole intervals only)\n";
  HeaderRow(flows, FlowsHeader());
  timing << prov
         << "# one row per cycle of the program as run: greens measured per "
            "phase; each phase's yellow and all-red are its seconds with no "
            "green link, with a yellow one or without\n";
  HeaderRow(timing, TimingHeader(P, /*per_phase_clearance=*/true));
  WriteLaneCycleTruthHeader(truth, prov, o.queue_truth);
  truth_int << prov
            << "# per whole interval, signalized lanes: total delay (veh s), "
               "vehicles served, sum over lanes of the max queue (m)\n"
            << "interval_start_s,total_delay_veh_s,served_veh,sum_max_queue_"
               "m\n";

  JunctionRecorderSummary summary;
  summary.junction = n.summary;
  const double interval = x.flow_interval_s;
  const double begin = libsumo::Simulation::getTime();
  summary.begin_s = begin;
  // Only whole intervals are written: the first starts here.
  const double first_interval = std::ceil(begin / interval) * interval;
  // The cycle being measured: seconds per phase, and of those without a
  // green link, yellow or all-red.
  double cycle_start = -1;
  std::vector<double> length(P, 0.0), yellow(P, 0.0), red(P, 0.0);
  int prev_phase = -1;
  std::vector<bool> was_green(L, false), in_green(L, false);
  std::vector<double> lane_red(L, 0.0);
  const double end = o.end_s > 0 ? o.end_s : INFINITY;
  for (double t = begin;
       t < end && libsumo::Simulation::getMinExpectedNumber() > 0; t += 1) {
    // The signal for [t, t + 1): SUMO switches its lights at the start of
    // the step from t, before the vehicles move, so the state is read once
    // that step has run (read before it, it is the previous second's, and
    // every green was recorded 1 s late, the first cycle 1 s long).
    libsumo::Simulation::step();
    const double now = t + 1;
    const std::string state =
        libsumo::TrafficLight::getRedYellowGreenState(tls);
    const int phase = n.program_phase[libsumo::TrafficLight::getPhase(tls) %
                                      n.program_phase.size()];
    if (phase == 0 && prev_phase != 0) {
      if (cycle_start >= 0) {
        timing << FormatNumber(cycle_start) << ','
               << FormatNumber(t - cycle_start) << ',' << x.phase_orders[0].id;
        for (int p = 0; p < P; ++p)
          timing << ','
                 << FormatNumber(std::max(0.0, length[p] - yellow[p] - red[p]));
        for (int p = 0; p < P; ++p) timing << ',' << FormatNumber(yellow[p]);
        for (int p = 0; p < P; ++p) timing << ',' << FormatNumber(red[p]);
        timing << '\n';
        ++summary.cycles;
      }
      cycle_start = t;
      std::fill(length.begin(), length.end(), 0.0);
      std::fill(yellow.begin(), yellow.end(), 0.0);
      std::fill(red.begin(), red.end(), 0.0);
    }
    prev_phase = phase;
    if (phase >= 0) {
      length[phase] += 1;
      if (!std::any_of(state.begin(), state.end(), IsGreenSignal))
        (std::any_of(state.begin(), state.end(), IsYellowSignal)
             ? yellow
             : red)[phase] += 1;
    }
    // Lane-cycles: a lane's red starts where its own green ends.
    for (int l = 0; l < L; ++l) {
      bool green = false;
      for (int k : links_of[l]) green = green || IsGreenSignal(state[k]);
      if (x.lanes[l].signalized) {
        if (was_green[l] && !green) {
          summary.lane_cycles += lanes.StartLaneCycle(l, t, lane_red[l], truth);
          lane_red[l] = 0;
        }
        if (!was_green[l] && green && lanes.open_start_s(l) >= 0)
          lane_red[l] = t - lanes.open_start_s(l);
      }
      was_green[l] = green;
      in_green[l] = green && lanes.open_start_s(l) >= 0;
    }
    lanes.Observe(now, std::fmod(now, x.count_interval_s) == 0.0, in_green,
                  counts);
    if (std::fmod(now, interval) == 0.0)
      lanes.EndInterval(now - interval, now - interval >= first_interval, flows,
                        truth_int);
    summary.end_s = now;
  }
  files.Commit();
  summary.crossed = lanes.crossed();
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0)
          .count();
  return summary;
}

}  // namespace d2tsc
