#include "apps/detector_inputs.h"

#include <sstream>

#include "apps/program_options_util.h"
#include "estimation/io/input_error.h"
#include "fd_calibration/fd_lanes_file.h"

namespace po = boost::program_options;

namespace d2tsc {

po::options_description DetectorInputs::InputOptions() {
  po::options_description io("Input");
  io.add_options()("intersection", po::value(&intersection)->required(),
                   "intersection.json: lanes, phases, phase orders, FD "
                   "defaults")(
      "counts", po::value(&counts)->required(),
      "CSV time_s,lane,count_veh: vehicles in the detection range every 5 s")(
      "flows", po::value(&flows)->required(),
      "CSV interval_start_s,lane,flow_veh: stop-line flow per interval")(
      "timing", po::value(&timing)->required(),
      "CSV cycle_start_s,cycle_s,phase_order,green_1_s..green_P_s,yellow_s,"
      "all_red_s: one row per signal cycle as run")(
      "fd", po::value(&fd)->default_value(""),
      "fd_lanes.json of d2tsc calibrate: per-lane jam spacing, t^S and free "
      "speed (lanes not listed keep intersection.json's)");
  io.add(OverrideOptions());
  return io;
}

po::options_description DetectorInputs::OverrideOptions() {
  po::options_description io("Lane overrides");
  io.add_options()(
      "jam-spacing", DoubleValue(&jam_spacing_m, 0.0),
      "override every lane's jam spacing 1/k_j, m/veh (0 = intersection.json "
      "or --fd)")(
      "starting-wave-time", DoubleValue(&starting_wave_s, 0.0),
      "override every lane's t^S, s (0 = intersection.json or --fd)");
  return io;
}

po::options_description DetectorInputs::CheckOptions() {
  po::options_description checks("Input checks");
  checks.add_options()("count-capacity-factor",
                       DoubleValue(&log.count_capacity_factor, 1.1),
                       "reject counts above this times N_cap = L_dr k_j")(
      "max-flow", DoubleValue(&log.max_flow_veh_per_s, 1.0),
      "reject flows above this rate, veh/s per lane")(
      "timing-tolerance", DoubleValue(&log.timing_tolerance_s, 0.5),
      "tolerance for greens adding up to the cycle and cycle continuity, s")(
      "max-rejected-share", DoubleValue(&log.max_rejected_share, 0.5),
      "stop (exit 65) when a file has a larger share of its rows rejected: "
      "most rows rejected is an export mistake")(
      "flow-split", po::value(&flow_split)->default_value("time"),
      "how an interval's stop-line flow is shared by the cycles it overlaps: "
      "time (by their time inside it, the default) or green (by their green "
      "inside it, where the stop line discharges)");
  return checks;
}

std::string LoadedDetectorData::RowsLine() const {
  std::ostringstream s;
  s << "rows read " << read.counts.read + read.flows.read + read.timing.read
    << " = kept " << read.counts.kept + read.flows.kept + read.timing.kept
    << " + rejected " << rejects.rejected_rows() << " (gaps " << read.gaps
    << ")";
  return s.str();
}

namespace {

// --flow-split's value as the split it names.
FlowSplit FlowSplitNamed(const std::string& name) {
  if (name == "time") return FlowSplit::kTimeShare;
  if (name == "green") return FlowSplit::kGreenShare;
  throw OptionError("flow_split",
                    "must be time or green, not \"" + name + "\"");
}

}  // namespace

LoadedDetectorData LoadDetectorData(const DetectorInputs& in) {
  in.log.Validate();
  const FlowSplit split = FlowSplitNamed(in.flow_split);
  LoadedDetectorData d;
  d.intersection = ReadIntersection(in.intersection);
  if (!in.fd.empty()) d.fd_lanes = ApplyFdLanesJson(in.fd, &d.intersection);
  for (Lane& lane : d.intersection.lanes) {
    if (in.jam_spacing_m > 0) lane.fd.jam_spacing_m = in.jam_spacing_m;
    if (in.starting_wave_s > 0)
      lane.fd.starting_wave_time_s = in.starting_wave_s;
  }
  d.log = ReadDetectorLog(d.intersection, in.counts, in.flows, in.timing,
                          in.log, &d.rejects, &d.read);
  d.cycles = BuildLaneCycles(d.intersection, d.log, in.log.timing_tolerance_s,
                             &d.lane_cycle_summary, split);
  return d;
}

std::vector<std::string> DetectorInputs::Paths() const {
  std::vector<std::string> p = {intersection, counts, flows, timing};
  if (!fd.empty()) p.push_back(fd);
  return p;
}

}  // namespace d2tsc
