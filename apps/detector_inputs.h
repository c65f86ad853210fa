// DetectorInputs: the command-line options and loading shared by the
// subcommands that read one intersection's coarse detector data (infer,
// calibrate, dataset): intersection.json, the three CSVs, the row checks,
// and an optional per-lane FD file from `d2tsc calibrate`.
#ifndef D2TSC_APPS_DETECTOR_INPUTS_H_
#define D2TSC_APPS_DETECTOR_INPUTS_H_

#include <boost/program_options.hpp>
#include <string>
#include <vector>

#include "estimation/cycles/lane_cycle.h"
#include "estimation/io/detector_log.h"
#include "estimation/io/intersection.h"
#include "estimation/io/reject_log.h"

namespace d2tsc {

struct DetectorInputs {
  std::string intersection, counts, flows, timing;
  std::string fd;                // fd_lanes.json (empty: none)
  double jam_spacing_m = 0.0;    // override every lane (0: none)
  double starting_wave_s = 0.0;  // override every lane (0: none)
  // How interval flows are shared by the cycles they overlap: "time" or
  // "green" (FlowSplit).
  std::string flow_split = "time";
  DetectorLogOptions log;

  // The four input files and --fd, --jam-spacing, --starting-wave-time.
  boost::program_options::options_description InputOptions();
  // --jam-spacing and --starting-wave-time alone.
  boost::program_options::options_description OverrideOptions();
  // The row checks (count capacity factor, max flow, timing tolerance) and
  // --flow-split.
  boost::program_options::options_description CheckOptions();
  // The files given (for run.json).
  std::vector<std::string> Paths() const;
};

// What Load read.
struct LoadedDetectorData {
  Intersection intersection;
  DetectorLog log;
  RejectLog rejects;
  DetectorLogSummary read;
  LaneCycleSummary lane_cycle_summary;
  std::vector<LaneCycle> cycles;
  int fd_lanes = 0;  // lanes whose FD came from --fd
  // "rows read R = kept K + rejected J (gaps G)".
  std::string RowsLine() const;
};

// Reads everything and builds the lane-cycles; throws InputError.
LoadedDetectorData LoadDetectorData(const DetectorInputs& inputs);

}  // namespace d2tsc

#endif  // D2TSC_APPS_DETECTOR_INPUTS_H_
